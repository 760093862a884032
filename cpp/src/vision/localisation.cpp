#include "genlfd/localisation.hpp"
#include "genlfd/pose.hpp"

#include "genlfd/errors.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>

namespace genlfd::vision {
namespace {


struct Fit {
  double x = 0, y = 0, theta = 0;
};

// Least-squares rotation and translation taking the offsets o (lead frame) to the scene points q.
Fit kabsch(const std::vector<Eigen::Vector2d>& o, const std::vector<Eigen::Vector2d>& q, const std::vector<int>& use) {
  const Eigen::Vector3d r = fit_rigid(o, q, use);
  Fit f;
  f.x = r.x();
  f.y = r.y();
  f.theta = r.z();
  return f;
}

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

Eigen::MatrixX3d keypoint_world_poses(const genlfd::Camera& camera, const Keypoints& keypoints, double z) {
  const int n = keypoints.size();
  Eigen::MatrixX3d out(n, 3);
  if (n == 0) return out;
  const genlfd::Points3 xyz = camera.pixels_to_plane(keypoints.pixels, z);
  out.leftCols<2>() = xyz.leftCols<2>();
  out.col(2) = camera.keypoint_yaws(keypoints.pixels, keypoints.angles_deg, Eigen::VectorXd::Constant(n, z));
  return out;
}

Localiser::Localiser(const CandidateFrames& frames, const FrameGroups& groups, const PlanarPoses& demo_poses,
                     std::vector<int> group_ids, LocaliserOptions options)
    : groups_(groups), group_ids_(std::move(group_ids)), options_(options) {
  if (!(options_.ratio > 0 && options_.ratio <= 1)) throw InvalidInput("ratio must be in (0, 1]");
  if (options_.max_members_per_group < 0) throw InvalidInput("max_members_per_group must be >= 0");
  if (options_.min_inliers < 1) throw InvalidInput("min_inliers must be >= 1");
  const int M = frames.n_images(), n = frames.n_frames();
  if (M == 0 || groups.group_of.size() != n || demo_poses.n_frames() != n || demo_poses.n_images() != M)
    throw InvalidInput("Localiser: frames, groups and demo_poses describe different frame sets");
  if (group_ids_.empty())
    for (int g = 0; g < groups.n_groups(); ++g) group_ids_.push_back(g);
  for (int g : group_ids_)
    if (g < 0 || g >= groups.n_groups())
      throw InvalidInput("group id " + std::to_string(g) + " out of range (" + std::to_string(groups.n_groups()) +
                         " groups)");

  const int G = static_cast<int>(group_ids_.size());
  expected_xy_min_.resize(G, 2);
  expected_xy_max_.resize(G, 2);
  expected_px_.resize(G, 2);
  for (int k = 0; k < G; ++k) {
    const int g = group_ids_[k];
    const auto& mem = groups.members[g];
    const int limit = options_.max_members_per_group > 0
                          ? std::min<int>(options_.max_members_per_group, static_cast<int>(mem.size()))
                          : static_cast<int>(mem.size());
    for (int i = 0; i < limit; ++i) used_.emplace_back(mem[i], g, i);
    // Where the lead was in the demonstrations (for FrameNotFound), over the images it was seen in.
    const int lead = mem[0];
    const double inf = std::numeric_limits<double>::infinity();
    Eigen::Vector2d lo(inf, inf), hi(-inf, -inf), px = Eigen::Vector2d::Zero();
    int seen = 0;
    for (int m = 0; m < M; ++m) {
      if (!frames.seen(m, lead)) continue;
      const Eigen::Vector2d xy(demo_poses.x(m, lead), demo_poses.y(m, lead));
      lo = lo.cwiseMin(xy);
      hi = hi.cwiseMax(xy);
      px += frames.pixels[m].row(lead).transpose();
      ++seen;
    }
    expected_xy_min_.row(k) = lo.transpose();
    expected_xy_max_.row(k) = hi.transpose();
    expected_px_.row(k) = (px / std::max(seen, 1)).transpose();
  }
  // Per demonstration image, the descriptors of the members seen there (stored_row_: which used
  // member each row is), so that a frame not seen in an image casts no vote from it.
  descriptor_cols_ = frames.descriptors[0].cols;
  descriptor_type_ = frames.descriptors[0].type();
  stored_.resize(M);
  stored_row_.resize(M);
  for (int m = 0; m < M; ++m) {
    for (size_t u = 0; u < used_.size(); ++u)
      if (frames.seen(m, used_[u][0])) stored_row_[m].push_back(static_cast<int>(u));
    stored_[m].create(static_cast<int>(stored_row_[m].size()), frames.descriptors[m].cols, frames.descriptors[m].type());
    for (size_t r = 0; r < stored_row_[m].size(); ++r)
      frames.descriptors[m].row(used_[stored_row_[m][r]][0]).copyTo(stored_[m].row(int(r)));
  }
}

Eigen::VectorXi Localiser::match(const Keypoints& scene) const {
  const int U = static_cast<int>(used_.size());
  Eigen::VectorXi out = Eigen::VectorXi::Constant(U, -1);
  if (scene.size() < 2 || U == 0) return out;
  if (scene.descriptors.cols != descriptor_cols_ || scene.descriptors.type() != descriptor_type_)
    throw InvalidInput("scene keypoints were described with another detector than the demonstrations (" +
                       detector_name(scene.detector) + ")");
  const DescriptorIndex index(scene.descriptors, options_.use_flann, options_.seed);

  // votes[u]: scene keypoint -> (number of demonstration images agreeing, best distance)
  std::vector<std::map<int, std::pair<int, float>>> votes(U);
  for (size_t m = 0; m < stored_.size(); ++m) {
    const auto knn = index.knn(stored_[m], 2);
    for (const auto& mm : knn) {
      if (mm.size() < 2 || !(mm[0].distance < options_.ratio * mm[1].distance)) continue;
      auto& v = votes[stored_row_[m][mm[0].queryIdx]][mm[0].trainIdx];
      v.first += 1;
      v.second = v.first == 1 ? mm[0].distance : std::min(v.second, mm[0].distance);
    }
  }
  for (int u = 0; u < U; ++u) {
    int best = -1, best_votes = 0;
    float best_dist = 0;
    for (const auto& [kp, v] : votes[u])
      if (v.first > best_votes || (v.first == best_votes && v.second < best_dist)) {
        best = kp;
        best_votes = v.first;
        best_dist = v.second;
      }
    out[u] = best;
  }
  return out;
}

Localisation Localiser::localise(const Keypoints& scene, const Eigen::MatrixX3d& scene_world) const {
  if (scene_world.rows() != scene.size())
    throw InvalidInput("scene_world: expected one pose per scene keypoint (" + std::to_string(scene.size()) +
                       " rows), got " + std::to_string(scene_world.rows()));
  return estimate(match(scene), scene_world);
}

Localisation Localiser::estimate(const Eigen::VectorXi& matches, const Eigen::MatrixX3d& scene_world) const {
  if (matches.size() != static_cast<Eigen::Index>(used_.size()))
    throw InvalidInput("matches: expected " + std::to_string(used_.size()) + " entries (one per used member)");
  if (!scene_world.allFinite()) throw InvalidInput("scene_world must be finite");
  const double max_angle = options_.inlier_angle_deg * kPi / 180.0;
  const double max_d = options_.inlier_distance_m;
  const int G = static_cast<int>(group_ids_.size());
  Localisation out;
  out.poses.resize(G, 3);
  size_t u0 = 0;
  for (int k = 0; k < G; ++k) {
    const int g = group_ids_[k];
    // Visible members of this group: stored offset o (lead frame), scene position q and angle.
    std::vector<Eigen::Vector2d> o, q;
    std::vector<double> off_angle, q_angle;
    std::vector<int> member_pos, scene_kp;
    size_t u = u0;
    for (; u < used_.size() && used_[u][1] == g; ++u) {
      const int s = matches[static_cast<Eigen::Index>(u)];
      if (s < 0) continue;
      if (s >= scene_world.rows()) throw InvalidInput("matches: scene keypoint index out of range");
      const int i = used_[u][2];
      o.emplace_back(groups_.offsets[g](i, 0), groups_.offsets[g](i, 1));
      off_angle.push_back(groups_.offsets[g](i, 2));
      const Eigen::Vector2d on_plane(scene_world(s, 0), scene_world(s, 1));
      const double h = groups_.heights_m.size() ? groups_.heights_m[groups_.members[g][i]] : 0.0;
      q.push_back(h != 0 && groups_.parallax.active() ? groups_.parallax.at_height(on_plane, h) : on_plane);
      q_angle.push_back(scene_world(s, 2));
      member_pos.push_back(i);
      scene_kp.push_back(s);
    }
    u0 = u;
    const int lead = groups_.leads[g];
    const int V = static_cast<int>(o.size());

    auto inliers_of = [&](const Fit& f) {
      std::vector<int> in;
      const Eigen::Rotation2Dd R(f.theta);
      for (int i = 0; i < V; ++i) {
        const Eigen::Vector2d r = R * o[i] + Eigen::Vector2d(f.x, f.y) - q[i];
        if (r.norm() <= max_d && std::abs(wrap_angle(q_angle[i] - off_angle[i] - f.theta)) <= max_angle)
          in.push_back(i);
      }
      return in;
    };
    // Hypotheses: every visible member alone (its angle gives the rotation) and every pair (their
    // positions give it). The one most members agree with wins; ties go to the earlier, stronger.
    std::vector<int> best;
    for (int i = 0; i < V; ++i) {
      Fit f;
      f.theta = wrap_angle(q_angle[i] - off_angle[i]);
      const Eigen::Vector2d t = q[i] - Eigen::Rotation2Dd(f.theta) * o[i];
      f.x = t.x();
      f.y = t.y();
      auto in = inliers_of(f);
      if (in.size() > best.size()) best = std::move(in);
      for (int j = i + 1; j < V; ++j) {
        if ((o[i] - o[j]).norm() < 2 * max_d) continue;  // too short a base to fix a rotation
        auto in2 = inliers_of(kabsch(o, q, {i, j}));
        if (in2.size() > best.size()) best = std::move(in2);
      }
    }
    if (static_cast<int>(best.size()) < options_.min_inliers) {
      std::string msg = "object not found: group " + std::to_string(g) + " (lead frame " + std::to_string(lead) +
                        ", " + std::to_string(groups_.members[g].size()) + " frames) ";
      msg += V == 0 ? "has no visible member in the image"
                    : "has only " + std::to_string(V) + " matched members and they disagree";
      msg += " (ratio " + fmt(options_.ratio, 2) + "). In the demonstrations its lead was at world x " +
             fmt(expected_xy_min_(k, 0), 3) + ".." + fmt(expected_xy_max_(k, 0), 3) + " m, y " +
             fmt(expected_xy_min_(k, 1), 3) + ".." + fmt(expected_xy_max_(k, 1), 3) + " m (mean pixel column " +
             fmt(expected_px_(k, 0), 0) + ", row " + fmt(expected_px_(k, 1), 0) +
             "). Is it occluded, out of view or lit differently?";
      throw FrameNotFound(msg);
    }
    Fit f;
    if (best.size() >= 2) {
      f = kabsch(o, q, best);
      auto refined = inliers_of(f);
      if (refined.size() >= 2) {
        best = refined;
        f = kabsch(o, q, best);
      }
    } else {
      const int i = best[0];
      f.theta = wrap_angle(q_angle[i] - off_angle[i]);
      const Eigen::Vector2d t = q[i] - Eigen::Rotation2Dd(f.theta) * o[i];
      f.x = t.x();
      f.y = t.y();
    }
    out.groups.push_back(g);
    out.leads.push_back(lead);
    out.poses.row(k) << f.x, f.y, wrap_angle(f.theta);
    bool seen = false;
    std::vector<int> ids, kps;
    for (int i : best) {
      seen = seen || member_pos[i] == 0;
      ids.push_back(groups_.members[g][member_pos[i]]);
      kps.push_back(scene_kp[i]);
    }
    out.seen.push_back(seen);
    out.inliers.push_back(ids);
    out.scene_keypoints.push_back(kps);
  }
  return out;
}

}  // namespace genlfd::vision
