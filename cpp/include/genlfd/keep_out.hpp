#pragma once
/// @file keep_out.hpp
/// Keep-outs: circles fixed to an object that the demonstrated paths never entered, learnt from
/// the demonstrations and kept by every reproduction (thesis section 5.3 and its future work:
/// an obstacle counts only when it is in the way).
///
/// A TP-GMM regresses a product of per-frame Gaussians, so it cannot say "keep this distance,
/// but only when the object is in the way": fitted to demonstrations that go round an obstacle
/// in some scenes and straight in others, it learns an average detour that is too small where
/// the obstacle stands and needless where it does not. A keep-out says it directly. Its radius
/// is the clearance the demonstrations kept from the object's centre where it was in their way;
/// it is kept only on leave-one-out evidence (judge_keep_out()): held-out reproductions enter it
/// where no demonstration did, and keeping them out costs nothing measurable. A distractor the
/// paths merely never met gives a circle no held-out reproduction enters, and is dropped, unless
/// it stood beside every path while another object was kept (clearance_like()).
///
/// Reproduction takes each stretch of a path that enters a circle round it the way a teacher goes
/// (keep_out(): along the tangent, round the arc, along the tangent on), on the side the
/// demonstrations went round, so a path beside the object is not touched; training straightens
/// the demonstrations' detours (straighten_detour(), retime_reshaped()), so the keep-out alone
/// bends the path.
/// A keep-out is an upright cylinder from the table to the object's top: paths pass over a low
/// object (a card, a flat distractor) without going round it. Where the object's height is not
/// known (photos without depth) it is taken as unbounded.

#include <Eigen/Core>

#include <cmath>
#include <vector>

#include "genlfd/timing.hpp"  // retime_reshaped(), which every keep-out edit is followed by

namespace genlfd {

/// A circle fixed to an object's frame.
struct KeepOut {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< in the object's (lead) frame, metres
  double radius = 0.0;                               ///< metres
  /// World height of the object's top, metres (+inf: unknown). The keep-out acts on path samples
  /// below top + radius, its clearance above the object as well as beside it.
  double top = INFINITY;
  /// The side the demonstrations went round on, as a world direction from the centre (the mean
  /// of their unit directions to their closest approach; zero: no preference, the shorter arc).
  /// A teacher rounds an obstacle on the side the robot can reach past it, which is fixed in the
  /// robot's world, not in the object's frame (measured: on the far side the wrist hit it).
  Eigen::Vector2d side = Eigen::Vector2d::Zero();

  /// The centre in the world for a lead pose (x, y metres, angle rad).
  Eigen::Vector2d world_centre(const Eigen::Vector3d& lead) const;
};

/// The least x-y distance to @p centre of the samples of a path (T, 3: x, y, z) below @p top;
/// +inf when no sample is below it (the path passes over the object).
/// @throws InvalidInput for an empty or non-finite path
double closest_approach(const Eigen::Ref<const Eigen::MatrixXd>& xyz, const Eigen::Vector2d& centre,
                        double top = INFINITY);

/// Takes every stretch of @p xyz (T, 3: x, y, z; x, y edited in place) that runs inside the
/// circle (@p centre, @p radius) below top + radius round the circle the way a teacher goes round
/// an obstacle: from where the path sets off towards it (the longest stretch about it whose
/// chord the circle blocks and that runs along that chord, as straighten_detour() finds a
/// detour) along the tangent to the circle, round the arc, and along the tangent to where it goes
/// on. The samples go onto that way in order, each as far along it as it was along the stretch
/// (by x-y path length), so a lift or a pause stays together; z is kept. Round the side @p side
/// points to when that way is at most 1.5 times the other (zero: the shorter). A stretch that
/// holds the path's first or last sample, or that enters or leaves from above, is left alone:
/// there the frames put the path (a target beside the object), not the keep-out.
/// @param whole_way false: only the samples from the one before the stretch to the one after go
///        round (the arc between them), for a path that must not leave a neighbouring circle
/// @returns the number of samples moved
/// @throws InvalidInput for a negative or non-finite radius
int keep_out(Eigen::Ref<Eigen::MatrixXd> xyz, const Eigen::Vector2d& centre, double radius, double top = INFINITY,
             const Eigen::Vector2d& side = Eigen::Vector2d::Zero(), bool whole_way = true);

/// Replaces the detour a demonstration made round a keep-out by the straight line it went round
/// instead of, so the model fitted to it learns the path without the obstacle and the keep-out
/// alone bends it where the obstacle stands: fitted to the detours themselves, the model makes an
/// average detour in every scene, also where the obstacle is beside the path (measured on the
/// workcell's obstacle task: 1.19 times the obstacle-free teacher's path length where none is in
/// the way, against 1.06 for a model taught without obstacles).
///
/// The detour is found about the path's closest approach to @p centre (among its samples below
/// @p top): the stretch about it within twice @p radius, grown to the longest stretch whose chord
/// the circle blocks and whose samples run along that chord (each within the radius of its ends,
/// as seen along it: a leg back the way it came is no part of it). Its samples are moved onto the
/// chord, each as far along it as it was along the stretch (by x-y path length), so a part of the
/// stretch that does not move in x-y (a lift, a descent, a pause) stays where it was; z and the
/// ends are kept. The path is left as it is where the chord of the stretch within twice the
/// radius stays outside @p radius: the keep-out would not bend it back, so the detour is not the
/// keep-out's (a path that went round something else, or only passed by).
/// @returns the number of samples moved
/// @throws InvalidInput for an empty or non-finite path, or a negative or non-finite radius
int straighten_detour(Eigen::Ref<Eigen::MatrixXd> xyz, const Eigen::Vector2d& centre, double radius,
                      double top = INFINITY);

/// The leave-one-out case for one candidate object.
struct KeepOutEvidence {
  double radius = 0.0;  ///< the closest any demonstration came to the object's centre
  /// The keep-out's radius: the mean closest approach of the demonstrations the object was in the
  /// way of (radius when none was).
  double clearance = 0.0;
  /// KeepOut::side from the demonstrations the object was in the way of; zero (the shorter way)
  /// when that predicts the held-out reproductions better (error_with is then the shorter way's).
  Eigen::Vector2d side = Eigen::Vector2d::Zero();
  /// Per demonstration: its own closest approach, and its held-out reproduction's (NaN where the
  /// object was not seen).
  std::vector<double> demo_approach, held_out_approach;
  /// Per demonstration: d_total of the held-out reproduction without and with the keep-out (whose
  /// radius comes from the other demonstrations only).
  std::vector<double> error_without, error_with;
  double mean_without = 0.0, mean_with = 0.0;
  double standard_error = 0.0;  ///< of the held-out errors without the keep-out, over the folds
  /// Demonstrations whose held-out reproduction entered the circle: the object was in their way.
  std::vector<char> in_the_way;
  double extent = 0.0;  ///< as given: how far the object's keypoints reach from its centre
  double top = INFINITY;  ///< as given: the object's top (world z)
  /// The lowest height a demonstration the object was in the way of went round it at (z of its
  /// sample nearest the centre below top); NaN when it was in no demonstration's way.
  double pass_height = NAN;
  /// An obstacle: its clearance exceeds its extent, it stood in the way of two held-out
  /// reproductions at least (they entered the
  /// circle no demonstration entered), and the keep-out does not make the held-out paths
  /// measurably worse (mean_with at most standard_error above mean_without).
  bool kept = false;
};

/// Judges one candidate object by leave-one-out validation.
/// @param demos (T_m, 3: x, y, z) each demonstration's path
/// @param held_out (T_m, 3) each demonstration's reproduction by a model fitted without it
/// @param centres the object's centre in each demonstration's scene (world x, y); NaN where it
/// was not seen (a partly seen frame, matching.hpp): that demonstration is left out of the
/// judgement (its approaches and errors are NaN, it is not in the way); fewer than three scenes
/// with the object are no evidence
/// @param top the object's top (world z)
/// @param extent how far the object's keypoints reach from its centre: a clearance no larger is
/// no detour round it, so the object is not kept
/// @throws InvalidInput if the counts or lengths disagree or fewer than 3 demonstrations are given
KeepOutEvidence judge_keep_out(const std::vector<Eigen::MatrixXd>& demos, const std::vector<Eigen::MatrixXd>& held_out,
                               const std::vector<Eigen::Vector2d>& centres, double top = INFINITY,
                               double extent = 0.0);

/// The keep-out radius for an object no held-out reproduction met, learnt from an obstacle that
/// was kept (@p obstacle, judged on the same demonstrations); 0 when it is not kept out like it.
///
/// Leave-one-out evidence exists only for an object that stood in the way of some demonstrations;
/// one that stood beside every path is no evidence either way, and without a keep-out a new
/// scene with it in the way sends the path through it (the workcell's two-obstacles task, seed 1,
/// five demonstrations: the second block beside all five, then 29 of 32 collisions). What the
/// teacher showed about the kept obstacle says what to do: it went round at a clearance from
/// that object's keypoints' reach, at the height it carried at. So a candidate is kept out like
/// it, with the same clearance beyond its own keypoints' reach (`obstacle.clearance -
/// obstacle.extent + candidate.extent`), when
/// - @p obstacle is kept, and the candidate was dropped for want of evidence only: in the way of
///   fewer than two held-out reproductions, and keeping them out did not make them measurably
///   worse (a candidate dropped on evidence stays dropped);
/// - the candidate was judged at all (seen in three scenes or more, no demonstration over it);
/// - no demonstration came nearer to it than that radius, so the keep-out would change none of
///   them (the teacher never showed a path nearer, which would say it is no obstacle);
/// - its top stands above obstacle.pass_height, so a path going round at that height would meet
///   it (a flat card, which paths pass over, is not kept).
double clearance_like(const KeepOutEvidence& candidate, const KeepOutEvidence& obstacle);

}  // namespace genlfd
