#pragma once
/// @file timing.hpp
/// When a path reaches each of its points: the re-timings that reproduction and training apply
/// after the regression has given the path its shape.
///
/// TP-GMR regresses a path at the times it was asked for, and a point of the path is then where
/// the demonstrations were *on average* at that time. Demonstrations that took the same shape at
/// different paces (a teacher who moves at constant speed reaches the grasp later on a longer
/// way) are mixed at equal t, and the regressed path keeps neither's timing. What the
/// demonstrations' own timing law says can be put back afterwards: retime_reshaped() for a path
/// an edit reshaped (a keep-out, a straightened detour), retime_constant_speed() for a model whose
/// demonstrations all moved at constant speed (Timing).

#include <Eigen/Core>

#include <string>

namespace genlfd {

/// How a TaskModel times the path it regresses. AsRegressed: at the regression's times (what
/// files written before this existed do). ConstantSpeed: re-timed so every step covers the same
/// 3-D distance (retime_constant_speed()), as the demonstrations' teacher moved; chosen by
/// training, with the frames judged under it, when the held-out demonstrations say so
/// (genlfd.model_choice.choose_timing).
enum class Timing { AsRegressed, ConstantSpeed };
std::string to_string(Timing timing);                ///< "as-regressed" | "constant-speed"
Timing timing_from_string(const std::string& name);  ///< @throws InvalidInput

/// A path whose x-y a straightening or a keep-out reshaped, timed as its teacher would have
/// timed the new shape.
///
/// straighten_detour() and keep_out() move samples along a new way and keep their times, so the
/// new stretch takes as long as the old one did and the rest of the path stays where it was in
/// time. A teacher moving at constant speed reaches the grasp 2-6 samples earlier in a
/// demonstration with a detour than in the same scene without one: straightened but not
/// re-timed, such demonstrations made TP-GMR mix the approach of some with the grasp of others,
/// and the obstacle model turned more sharply than the obstacle-free model in 9 of 51 scenes with
/// the obstacle beside the path (workcell, seed 1). Kept out but not re-timed, a reproduction
/// runs the longer way round in the samples of the straight stretch, faster than anywhere else,
/// and lags the teacher, who grasps earlier there.
///
/// Each step between samples keeps its share of the path's speed: a step that moved takes time
/// in proportion to its new x-y length over its old one (both edits move x-y only; a step that
/// moved in z alone keeps its share), all moving steps scaled alike so that the path ends when it
/// did; a step that did not move (a hold, as where the gripper closes) keeps its duration. The
/// path is then read at the original times, linearly between its samples. Measured on the
/// workcell's obstacle teacher (20 scenes with the obstacle in the way, against its path in the
/// same scene without the obstacle, at equal t): the grasp 4.2 samples early straightened, 0.3
/// re-timed; x-y 6.0 -> 7.0 mm, z 20.5 -> 16.0 mm (the detour climbs to its carrying height
/// sooner, which no re-timing undoes). Shares by 3-D length: 1.5 samples early, 8.7 mm, 15.8 mm.
/// @param before (T, 3) x, y, z before the edit
/// @param after (T, D), D >= 3: x, y, z after it, then any other columns (gripper, the yaw's
///        cos and sin, covariances), read at the new times alike; no time column
/// @param t (T) ascending sample times; empty: evenly spaced
/// @returns (T, D) @p after re-timed; @p after itself when no step changed its length
/// @throws InvalidInput if the shapes disagree, T < 2, a value is not finite or @p t does not ascend
Eigen::MatrixXd retime_reshaped(const Eigen::Ref<const Eigen::MatrixXd>& before,
                                const Eigen::Ref<const Eigen::MatrixXd>& after,
                                const Eigen::Ref<const Eigen::VectorXd>& t = Eigen::VectorXd());

/// A path read again at its own times so that it moves at constant speed: sample j lies at the
/// fraction (t_j - t_0) / (t_T-1 - t_0) of the path's 3-D length from its start, linearly between
/// the samples, and every other column is read at the same place alike. The shape, the ends and
/// the total time are kept; only where along the path each time falls changes.
///
/// Why: a teacher who moves at constant speed (the original tool densifies every demonstration to
/// 200 samples of equal 3-D length; the workcell's teacher, between its holds) leaves the grasp
/// after a share of the time that grows as the way to the box shortens (thesis cubeinbox3OFOF:
/// sample 48 to 78 of 200). TP-GMR at equal t mixes demonstrations at different points of their
/// way, and its path slows and hurries where they disagree. Re-timed, the reproduction reaches
/// each point of its shape when such a teacher would have. Measured on the thesis tasks, where
/// train chose it (d_total at equal t, x-y): cubeinbox3OFOF demonstration 6 12.8 -> 8.1 mm; every
/// fold in docs/pipeline.md (Timing).
/// @param path (T, D), D >= 3: x, y, z, then any other columns (gripper, covariances); no time
///        column
/// @param t (T) ascending sample times; empty: evenly spaced
/// @returns (T, D) @p path re-timed; @p path itself when it does not move
/// @throws InvalidInput if T < 2, D < 3, the sizes disagree, a value is not finite or @p t does not
///         ascend
Eigen::MatrixXd retime_constant_speed(const Eigen::Ref<const Eigen::MatrixXd>& path,
                                      const Eigen::Ref<const Eigen::VectorXd>& t = Eigen::VectorXd());

}  // namespace genlfd
