#pragma once
/// @file anchor.hpp
/// Where an orientation-less frame sits on its object (GENLFD.md section 7, "improve": a learnt
/// offset from the frame).
///
/// A keypoint frame lies anywhere on its object. When the object's turn says nothing about the
/// path (a cube grasped from above, a square box entered from above), the path relates to one
/// point of the object, not to the keypoint: world-aligned axes at that point explain the path
/// for any turn, while world-aligned axes at an off-centre keypoint leave an offset that turns
/// with the object. That point is found from the demonstrations alone.

#include <Eigen/Core>

#include <vector>

namespace genlfd {

/// The point c (local coordinates of the frame) for which the path, seen from b_m + R_m c with
/// world-aligned axes, is most alike across demonstrations:
///   c = argmin sum_t w_t sum_m | r_mt - mean_m r_mt |^2 + W M turn^2 |c|^2,
///   r_mt = xi_mt - b_m - R_m c,  W = sum_t w_t,
/// a linear least-squares problem. Times weigh by how rigidly the path is held in the frame there,
/// w_t = 1 / (s_t + floor), s_t the across-demonstration variance of the oriented local
/// coordinates R_m^T (xi_mt - b_m): where the path is fixed to the object (a grasp, a drop) the
/// spread is the localisation noise and those times decide c. Only the frame's turns between
/// demonstrations tell c from the frame's origin; the last term keeps c at the origin unless the
/// turns are well above @p turn (rms), so a frame that hardly turns (an object that keeps its
/// orientation) is not anchored by noise metres away.
///
/// @param paths M matrices (T x 2), the path's x-y at equal times per demonstration, metres
/// @param poses M frame poses (x, y metres, angle rad)
/// @param floor variance added to every s_t, m^2 (default: (1 mm)^2, the keypoints' precision)
/// @param turn  rms turn below which the demonstrations say little about c, rad (default 5 degrees)
/// @return c, metres (exactly zero when the frame never turns)
/// @throws InvalidInput for fewer than 2 demonstrations, mismatched sizes, non-finite values or
///         a floor or turn that is not positive
Eigen::Vector2d orientation_free_anchor(const std::vector<Eigen::MatrixXd>& paths,
                                        const std::vector<Eigen::Vector3d>& poses, double floor = 1e-6,
                                        double turn = 0.0872664626);

}  // namespace genlfd
