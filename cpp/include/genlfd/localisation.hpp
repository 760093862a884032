#pragma once
/// @file localisation.hpp
/// Lead frames in a new scene (GENLFD.md 9). The scene's keypoints are matched to the descriptors
/// each group member had in every demonstration image (ratio test, 0.6 as the original used at
/// test time); a member is seen at the scene keypoint most demonstration images agree on. Each
/// group's lead pose is then a rigid fit of the members' stored offsets (in the lead's frame) to
/// the members' scene positions, with consensus over member pairs so that a wrong match cannot
/// drag the fit; with one visible member its position and angle are used. A hidden lead is
/// therefore inferred from any visible member (partial occlusion); a group with no visible member
/// raises FrameNotFound naming the group, its lead and where it was in the demonstrations.
///
/// Matching needs no camera; the fit works in world coordinates, so the caller passes the world
/// poses of the scene keypoints (the camera maps pixels and keypoint angles to the plane). A member
/// with a height (groups.hpp, parallax) is moved from the plane to it before the fit, as in training.

#include "genlfd/camera.hpp"
#include "genlfd/groups.hpp"
#include "genlfd/keypoints.hpp"
#include "genlfd/matching.hpp"

#include <Eigen/Core>

#include <vector>

namespace genlfd::vision {

struct LocaliserOptions {
  double ratio = 0.6;              ///< Lowe ratio per demonstration image
  int max_members_per_group = 20;  ///< strongest members matched per group (0 = all)
  double inlier_distance_m = 0.004;
  double inlier_angle_deg = 15.0;  ///< a member's keypoint angle must agree with the fit this well
  int min_inliers = 1;             ///< members that must agree before a group counts as found
  bool use_flann = true;           ///< approximate (KD-tree) matching for float descriptors
  unsigned seed = 0;               ///< seeds FLANN's randomised trees
};

struct Localisation {
  std::vector<int> groups;   ///< group id of each localised lead
  std::vector<int> leads;    ///< lead frame id
  Eigen::MatrixX3d poses;    ///< (k, 3) lead poses in the world: x, y (metres), theta (radians)
  std::vector<char> seen;    ///< the lead itself was matched and agrees with the fit
  std::vector<std::vector<int>> inliers;  ///< frame ids of the members the fit used
  std::vector<std::vector<int>> scene_keypoints;  ///< their scene keypoint indices
};

/// World poses (n, 3): x, y on the plane at height @p z and yaw, of every keypoint, through
/// @p camera (its keypoint-angle convention).
Eigen::MatrixX3d keypoint_world_poses(const genlfd::Camera& camera, const Keypoints& keypoints, double z);

class Localiser {
public:
  /// @param frames the demonstrations' candidate frames (descriptors per image)
  /// @param groups their groups (offsets to the leads)
  /// @param demo_poses the frames' world poses in the demonstrations, for error messages
  /// @param group_ids groups to localise (empty: all)
  Localiser(const CandidateFrames& frames, const FrameGroups& groups, const PlanarPoses& demo_poses,
            std::vector<int> group_ids = {}, LocaliserOptions options = {});

  /// Scene keypoint of every used member, (n_used), -1 where unmatched; used_members() says which
  /// member each entry is.
  Eigen::VectorXi match(const Keypoints& scene) const;

  /// Lead poses. @param scene_world (n_scene, 3) world x, y, theta of every scene keypoint.
  /// @throws FrameNotFound if a group has no visible member; InvalidInput on shape mismatch.
  Localisation localise(const Keypoints& scene, const Eigen::MatrixX3d& scene_world) const;

  /// Same, mapping the scene keypoints through @p camera onto the plane at height @p z.
  Localisation localise(const Keypoints& scene, const genlfd::Camera& camera, double z) const {
    return localise(scene, keypoint_world_poses(camera, scene, z));
  }

  /// Same from the output of match().
  Localisation estimate(const Eigen::VectorXi& matches, const Eigen::MatrixX3d& scene_world) const;

  const std::vector<int>& group_ids() const { return group_ids_; }
  /// (frame id, group id, index of the member within its group) per used member.
  const std::vector<Eigen::Vector3i>& used_members() const { return used_; }
  const LocaliserOptions& options() const { return options_; }

private:
  FrameGroups groups_;
  std::vector<int> group_ids_;
  std::vector<Eigen::Vector3i> used_;
  std::vector<cv::Mat> stored_;  // per demonstration image, the seen used members' descriptors
  std::vector<std::vector<int>> stored_row_;  // per image, the used member of each stored_ row
  int descriptor_cols_ = 0, descriptor_type_ = 0;
  Eigen::MatrixX2d expected_xy_min_, expected_xy_max_;  // per group, lead world position range
  Eigen::MatrixX2d expected_px_;                         // per group, mean lead pixel
  LocaliserOptions options_;
};

}  // namespace genlfd::vision
