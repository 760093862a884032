#pragma once
/// @file groups.hpp
/// Redundant-frame groups (GENLFD.md 2): frames fixed to one rigid object keep their relative
/// distance and angle across demonstrations. Works on planar world poses (metres, radians), so
/// it needs no camera and no OpenCV.
///
/// Two rules decide whether frames j and p are redundant, from d_m = |b_j,m - b_p,m| and the
/// relative angle r_m = wrap(theta_j,m - theta_p,m) over the M demonstrations:
///  - Tolerance (default): sigma(d) <= max_distance_std (2 mm) and the circular standard
///    deviation sqrt(-2 ln R) of r, R = |mean exp(i r_m)|, <= max_angle_std (3 degrees).
///  - Thesis: with a_m = |r_m|, sigma(d) <= eps mu(d) and sigma(a) <= eps mu(a) (population
///    sigma; "<=" so that a pair with zero spread passes even when its mean is zero), eps swept from
///    eps_start by eps_step to eps_max until at most max_leads groups remain; if more remain at
///    eps_max the max_leads groups whose leads have the highest mean response are kept
///    (`truncated`, frames of dropped groups get group -1).
/// Under both rules groups are the connected components of the redundancy graph, so they form a
/// partition; the lead is the member with the highest mean response. Groups are ordered by their
/// lead's response, highest first.
///
/// Partly seen frames (NaN poses in the images a frame is not seen in, matching.hpp
/// `max_missing`). The frames seen in every image are grouped as above, unaffected by the others,
/// and their groups come first. The partly seen frames are then grouped among themselves under the
/// tolerance rule, over the images both frames of a pair are seen in (two at least); a partly seen
/// group with a member redundant with a complete frame shows an object that already has a group,
/// and is dropped (its frames get group -1). The remaining partly seen groups follow, ordered by
/// their lead's response: objects not seen in every demonstration image, whose lead poses are NaN
/// where no member is seen. Under the thesis rule partly seen frames are dropped.
///
/// Parallax (tolerance rule, `GroupOptions::parallax` set: keypoints mapped onto one plane without
/// depth). A point h above that plane is mapped to c + (b - c) H / (H - h), c being the plane's
/// point under the camera centre and H the centre's height above it. Frames on one rigid object
/// at different heights (a tray's rim and floor) therefore drift apart as the object moves: on
/// the thesis's cubeinbox3OFOF the tray's rim and floor keypoints kept their distances within
/// 0.2 mm among themselves but 2.3-4.5 mm between the two (two groups for one object, and the
/// one chosen was not seen in a new scene). So a pair that fails the distance rule is tested
/// again with the one height of q relative to j (|h| <= H / 2) that makes its distance steadiest:
/// there the tray's pairs fall to 0.04-0.14 mm, all at one height (24 mm), while frames on other
/// objects stay 26-54 mm apart. The fit takes one degree of freedom, so it needs the pair in four
/// images at least. In a group holding such a pair every member's height relative to the lead is
/// fitted (FrameGroups::heights_m); offsets, lead poses and the localiser then place each member
/// at its height. Groups without one keep height 0, as without parallax.

#include <Eigen/Core>

#include "genlfd/pose.hpp"

#include <vector>

namespace genlfd::vision {

enum class GroupRule { Tolerance, Thesis };

/// The camera centre seen from the plane the keypoints were mapped onto: the point of the plane
/// under it (x, y, metres) and its height above the plane. height 0: no parallax model (poses from
/// depth, or the thesis rule).
struct Parallax {
  double x = 0, y = 0, height = 0;
  bool active() const { return height > 0; }
  /// Where a point mapped onto the plane at @p xy lies when it is @p h above the plane.
  Eigen::Vector2d at_height(const Eigen::Vector2d& xy, double h) const {
    const Eigen::Vector2d c(x, y);
    return c + (xy - c) * (1.0 - h / height);
  }
};

struct GroupOptions {
  GroupRule rule = GroupRule::Tolerance;
  double max_distance_std_m = 0.002;
  double max_angle_std_deg = 3.0;
  double eps_start = 0.05;
  double eps_step = 0.01;
  double eps_max = 0.20;
  int max_leads = 25;
  Parallax parallax;  ///< tolerance rule: frames of one object at different heights group (header)
};

/// Images a pair must share before its height is fitted (one degree of freedom of the distances).
inline constexpr int kMinParallaxImages = 4;

/// Planar poses of n frames in M demonstrations: origins (x, y) in metres and rotation angles in
/// radians, all (M, n).
struct PlanarPoses {
  Eigen::MatrixXd x, y, theta;
  int n_images() const { return static_cast<int>(x.rows()); }
  int n_frames() const { return static_cast<int>(x.cols()); }
};

struct FrameGroups {
  std::vector<std::vector<int>> members;  ///< per group, frame ids; members[g][0] is the lead
  std::vector<int> leads;                 ///< lead frame id per group
  Eigen::VectorXi group_of;               ///< (n) group of each frame, -1 if dropped
  /// Per group, (k, 3): each member's pose in its lead's frame (dx, dy in metres, dtheta in
  /// radians), the mean over demonstrations (circular mean for the angle). Row 0 (the lead) is 0.
  std::vector<Eigen::MatrixX3d> offsets;
  /// Per group, (k): how far each member's offset strays over the demonstrations (RMS distance to
  /// the mean offset, metres): small for a rigid member.
  std::vector<Eigen::VectorXd> offset_spread_m;
  /// (n) each frame's height above the plane relative to its group's lead, fitted from parallax
  /// (header); 0 for frames of groups that needed none, and for every frame without `parallax`.
  Eigen::VectorXd heights_m;
  Parallax parallax;  ///< the options' parallax, which heights_m refers to
  GroupRule rule = GroupRule::Tolerance;
  double epsilon = 0.0;       ///< thesis rule: the epsilon used; tolerance rule: 0
  bool truncated = false;     ///< thesis rule: more than max_leads groups at eps_max
  int n_groups_found = 0;     ///< groups before truncation

  int n_groups() const { return static_cast<int>(leads.size()); }
};

/// Groups the frames whose poses are @p poses; @p responses (n) are their mean detector responses.
/// @throws InvalidInput on shape mismatch, fewer than 2 demonstrations, infinite poses, a frame
/// seen (finite pose) in fewer than 2 images or only partly NaN in one, or options out of range.
FrameGroups group_frames(const PlanarPoses& poses, const Eigen::VectorXd& responses, const GroupOptions& options = {});

/// @p poses with every frame moved to its height (FrameGroups::heights_m); the poses themselves
/// when no height is set.
PlanarPoses at_heights(const FrameGroups& groups, const PlanarPoses& poses);

/// Pose of frame @p member relative to frame @p lead in each demonstration, (M, 3): (dx, dy, dtheta).
Eigen::MatrixX3d relative_poses(const PlanarPoses& poses, int lead, int member);

using genlfd::wrap_angle;  // pose.hpp

/// Least-squares rigid motion taking points @p from to points @p to (2-D, Kabsch), using the
/// indices @p use (at least 2 for a rotation). @return (x, y, theta): to ~ R(theta) from + (x, y).
Eigen::Vector3d fit_rigid(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                          const std::vector<int>& use);

/// The lead pose of group @p group in every demonstration as the group defines it: the rigid fit
/// of its members' mean offsets (FrameGroups::offsets, lead frame) to their poses there, each at
/// its height (FrameGroups::heights_m), (M, 3).
/// One keypoint's own angle is a few degrees noisy (measured on the simulated cube: +-3.5 degrees
/// against the object's yaw); the fit over all members is not (+-0.2), and it is what the
/// localiser finds in a new image, so training and reproduction see the same frame. A group of
/// one member keeps that member's pose. In an image where only some members are seen the fit uses
/// those (one seen member: its pose and offset); where none is, the row is NaN.
/// @throws InvalidInput if @p group is out of range or the poses do not hold its members
Eigen::MatrixX3d fitted_lead_poses(const FrameGroups& groups, const PlanarPoses& poses, int group);

}  // namespace genlfd::vision
