#include "genlfd/task_model.hpp"
#include "genlfd/pose.hpp"

#include "genlfd/errors.hpp"
#include "genlfd/hands.hpp"
#include "genlfd/keypoints.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

namespace genlfd {
namespace {

// The original's test-time Lowe ratio is strict; when it finds some object nowhere, one looser
// match (with two agreeing members at least, so single chance matches cannot pass) follows: a
// few-member group loses all its matches to the strict test on a differently lit image.
constexpr double kRetryRatio = 0.75;
constexpr int kRetryMinInliers = 2;

Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Depth at the nearest pixel centre (not bilinear: an object's edge must not blend with the table).
double depth_at(const cv::Mat& depth, const Eigen::Vector2d& px) {
  const int c = static_cast<int>(std::lround(px.x())), r = static_cast<int>(std::lround(px.y()));
  if (c < 0 || r < 0 || c >= depth.cols || r >= depth.rows)
    throw InvalidInput("keypoint at pixel (" + std::to_string(px.x()) + ", " + std::to_string(px.y()) +
                       ") is outside the depth image");
  return depth.type() == CV_32F ? static_cast<double>(depth.at<float>(r, c)) : depth.at<double>(r, c);
}

}  // namespace

std::string to_string(FrameSpec::Kind kind) {
  switch (kind) {
    case FrameSpec::Kind::Known: return "known";
    case FrameSpec::Kind::Group: return "group";
    case FrameSpec::Kind::Hand: return "hand";
  }
  return "known";
}

Eigen::Vector3d FrameSpec::origin(const Eigen::Vector3d& lead) const {
  const Eigen::Vector2d xy = Pose2(lead) * anchor;
  return {xy.x(), xy.y(), oriented ? lead.z() : 0.0};
}

namespace {

// A path beyond the workspace's reach margin: InvalidInput naming its farthest sample and the box.
void refuse_beyond_reach(const Eigen::MatrixXd& values, const Workspace& w) {
  const Eigen::Vector3d margin = w.reach_margin();
  double worst = 0.0;
  Eigen::Index at = -1;
  for (Eigen::Index i = 0; i < values.rows(); ++i) {
    const Eigen::Vector3d p = values.row(i).segment<3>(1).transpose();
    const Eigen::Vector3d out = ((w.lo - margin - p).cwiseMax(p - w.hi - margin)).cwiseMax(0.0);
    if (out.norm() > worst) worst = out.norm(), at = i;
  }
  if (at < 0) return;
  auto fixed = [](double v) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(3);
    s << v;
    return s.str();
  };
  const Eigen::Vector3d p = values.row(at).segment<3>(1).transpose();
  std::string box;
  const char* axes = "xyz";
  for (int k = 0; k < 3; ++k)
    box += std::string(k ? ", " : "") + axes[k] + " " + fixed(w.lo(k)) + ".." + fixed(w.hi(k));
  throw InvalidInput("the path reaches (" + fixed(p.x()) + ", " + fixed(p.y()) + ", " + fixed(p.z()) + ") m at sample " +
                     std::to_string(at) + ", " + fixed(worst) + " m beyond where the demonstrated paths ran (" + box +
                     " m, grown by " + fixed(margin.minCoeff()) + "-" + fixed(margin.maxCoeff()) +
                     " m); the frames are not where the task was taught: are their poses in metres, in the camera's "
                     "world? Refusing the path");
}

}  // namespace

std::string to_string(YawFusion f) { return f == YawFusion::Apart ? "apart" : "with-position"; }


YawFusion yaw_fusion_from_string(const std::string& s) {
  if (s == "apart") return YawFusion::Apart;
  if (s == "with-position") return YawFusion::WithPosition;
  throw InvalidInput("yaw yaw_fusion must be \"apart\" or \"with-position\", got \"" + s + "\"");
}

TaskModel::TaskModel(TaskGMM model, std::vector<FrameSpec> frames, int yaw_order, std::optional<ImageFrameSet> image,
                     std::string name, std::string info_json, std::optional<Workspace> workspace,
                     std::vector<Obstacle> obstacles, YawFusion yaw_fusion, Timing timing,
                     std::optional<Smoothness> smoothness)
    : model_(std::move(model)),
      frames_(std::move(frames)),
      yaw_order_(yaw_order),
      yaw_fusion_(yaw_fusion),
      timing_(timing),
      smoothness_(smoothness),
      image_(std::move(image)),
      name_(std::move(name)),
      info_json_(std::move(info_json)),
      workspace_(std::move(workspace)),
      obstacles_(std::move(obstacles)) {
  if (smoothness_ && !(std::isfinite(smoothness_->noise_sd) && smoothness_->noise_sd >= 0 &&
                       std::isfinite(smoothness_->acceleration_rate) && smoothness_->acceleration_rate > 0))
    throw InvalidInput("TaskModel: the smoothness needs a finite noise_sd >= 0 and a finite acceleration_rate > 0");
  if (yaw_order_ < 0 || yaw_order_ > 12) throw InvalidInput("yaw_order must be 0-12, got " + std::to_string(yaw_order_));
  if (workspace_ && !(workspace_->lo.allFinite() && workspace_->hi.allFinite() &&
                      (workspace_->lo.array() <= workspace_->hi.array()).all()))
    throw InvalidInput("TaskModel: the workspace must be finite with lo <= hi on every axis");
  const TPGMM& m = tpgmm();
  if (!m.fitted()) throw InvalidInput("TaskModel: the model is not fitted");
  if (frames_.empty()) throw InvalidInput("TaskModel: no frames");
  if (m.n_frames() != static_cast<int>(frames_.size()))
    throw InvalidInput("TaskModel: the model has " + std::to_string(m.n_frames()) + " frames but " +
                       std::to_string(frames_.size()) + " frame specifications");
  if (m.layout() != layout(yaw_order_))
    throw InvalidInput("TaskModel: the model's columns are " + m.layout().describe() + ", expected " +
                       layout(yaw_order_).describe());
  std::set<std::string> seen_names;
  bool any_known = false, any_image = false;
  for (const auto& f : frames_) {
    if (!seen_names.insert(f.name).second) throw InvalidInput("TaskModel: frame name '" + f.name + "' appears twice");
    if (!f.anchor.allFinite()) throw InvalidInput("TaskModel: frame '" + f.name + "' has a non-finite anchor");
    (f.kind == FrameSpec::Kind::Known ? any_known : any_image) = true;
  }
  if (any_known && any_image) throw InvalidInput("TaskModel: mixes known frames with image frames");
  for (const auto& o : obstacles_) {
    const std::string who = "TaskModel: obstacle '" + o.frame.name + "'";
    if (!seen_names.insert(o.frame.name).second) throw InvalidInput(who + ": the name appears twice");
    if (o.frame.kind == FrameSpec::Kind::Hand) throw InvalidInput(who + ": a hand is no obstacle");
    if ((o.frame.kind == FrameSpec::Kind::Known) != !image_.has_value())
      throw InvalidInput(who + (image_ ? ": an image model finds obstacles as groups" : ": a known-frame model names its obstacles"));
    const KeepOut& k = o.keep_out;
    if (!k.centre.allFinite() || !std::isfinite(k.radius) || k.radius < 0 || std::isnan(k.top) || !k.side.allFinite())
      throw InvalidInput(who + ": its keep-out needs a finite centre and side, a finite radius >= 0 and a top "
                               "(inf: unknown)");
  }
  if (any_image != image_.has_value())
    throw InvalidInput(any_image ? "TaskModel: image frames need the training images' frames and groups"
                                 : "TaskModel: a known-frame model has no image frames");
  if (!image_) return;
  const auto& im = *image_;
  camera_ = camera_from_json(im.camera_json);
  const int M = im.frames.n_images(), n = im.frames.n_frames();
  if (im.groups.group_of.size() != n || im.poses.n_images() != M || im.poses.n_frames() != n)
    throw InvalidInput("TaskModel: candidate frames, groups and poses describe different frame sets");
  if (im.frames.image_width != camera_->intrinsics().width || im.frames.image_height != camera_->intrinsics().height)
    throw InvalidInput("TaskModel: the training images are not the camera's size");
  for (const auto& f : frames_)
    if (f.kind == FrameSpec::Kind::Group) {
      if (f.group < 0 || f.group >= im.groups.n_groups())
        throw InvalidInput("TaskModel: frame '" + f.name + "' names group " + std::to_string(f.group) + ", there are " +
                           std::to_string(im.groups.n_groups()));
      group_ids_.push_back(f.group);
    }
  if (!group_ids_.empty()) {
    strict_.emplace(im.frames, im.groups, im.poses, group_ids_, im.localiser);
    vision::LocaliserOptions loose = im.localiser;
    loose.ratio = kRetryRatio;
    loose.min_inliers = kRetryMinInliers;
    loose_.emplace(im.frames, im.groups, im.poses, group_ids_, loose);
  }
  for (const auto& o : obstacles_) {
    if (o.frame.group < 0 || o.frame.group >= im.groups.n_groups())
      throw InvalidInput("TaskModel: obstacle '" + o.frame.name + "' names group " + std::to_string(o.frame.group) +
                         ", there are " + std::to_string(im.groups.n_groups()));
    vision::LocaliserOptions loose = im.localiser;
    loose.ratio = kRetryRatio;
    loose.min_inliers = kRetryMinInliers;
    obstacle_strict_.emplace_back(im.frames, im.groups, im.poses, std::vector<int>{o.frame.group}, im.localiser);
    obstacle_loose_.emplace_back(im.frames, im.groups, im.poses, std::vector<int>{o.frame.group}, loose);
  }
}

const TPGMM& TaskModel::tpgmm() const {
  if (const auto* ring = std::get_if<RingTPGMM>(&model_)) return ring->model();
  return std::get<TPGMM>(model_);
}

std::vector<std::string> TaskModel::frame_names() const {
  std::vector<std::string> out;
  for (const auto& f : frames_) out.push_back(f.name);
  return out;
}

const Camera& TaskModel::camera() const {
  if (!camera_) throw InvalidInput("this task model uses known frames; it has no camera");
  return *camera_;
}

std::vector<std::string> TaskModel::columns() const { return layout(yaw_order_).names(); }

DataLayout TaskModel::layout(int yaw_order) {
  if (yaw_order == 0) return DataLayout::planar({"z", "g"});
  return DataLayout({"t", "x", "y", "z", "g", "yaw_cos", "yaw_sin"}, "t", {"x", "y", "yaw_cos", "yaw_sin"});
}

std::vector<Frame> task_parameters(const std::vector<FrameSpec>& specs, int yaw_order, const Eigen::MatrixX3d& lead_poses) {
  if (lead_poses.rows() != static_cast<Eigen::Index>(specs.size()))
    throw InvalidInput("expected " + std::to_string(specs.size()) + " frame poses, got " +
                       std::to_string(lead_poses.rows()));
  if (!lead_poses.allFinite()) throw InvalidInput("frame poses must be finite");
  std::vector<Frame> out;
  for (size_t p = 0; p < specs.size(); ++p) {
    const Eigen::Vector3d lead = lead_poses.row(static_cast<Eigen::Index>(p)).transpose();
    const Eigen::Vector3d o = specs[p].origin(lead);
    if (yaw_order == 0) {
      out.push_back(Frame::planar(o.x(), o.y(), o.z()));
      continue;
    }
    // The yaw (cos, sin) turns with the object even where the position does not.
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    A.topLeftCorner<2, 2>() = rotation(o.z());
    A.bottomRightCorner<2, 2>() = rotation(yaw_order * lead.z());
    out.emplace_back(A, Eigen::Vector4d(o.x(), o.y(), 0.0, 0.0));
  }
  return out;
}

LocatedFrames TaskModel::given(const std::map<std::string, Eigen::Vector3d>& poses) const {
  if (image_) throw InvalidInput("this task model finds its frames in an image; give the new scene's image");
  const auto names = frame_names();
  auto is_obstacle = [&](const std::string& n) {
    return std::any_of(obstacles_.begin(), obstacles_.end(), [&](const Obstacle& o) { return o.frame.name == n; });
  };
  for (const auto& [name, pose] : poses)
    if (std::find(names.begin(), names.end(), name) == names.end() && !is_obstacle(name))
      throw InvalidInput("unknown frame name '" + name + "'; this model's frames are " + joined(names));
  LocatedFrames out{names, Eigen::MatrixX3d(names.size(), 3), std::vector<char>(names.size(), 1),
                    Eigen::MatrixX3d::Constant(static_cast<Eigen::Index>(obstacles_.size()), 3, NAN)};
  for (size_t k = 0; k < obstacles_.size(); ++k) {  // an obstacle not given is not in the scene
    const auto it = poses.find(obstacles_[k].frame.name);
    if (it != poses.end()) out.obstacles.row(static_cast<Eigen::Index>(k)) = it->second.transpose();
  }
  std::vector<std::string> missing;
  for (size_t p = 0; p < names.size(); ++p) {
    const auto it = poses.find(names[p]);
    if (it == poses.end()) {
      missing.push_back(names[p]);
      continue;
    }
    out.poses.row(static_cast<Eigen::Index>(p)) = it->second.transpose();
  }
  if (!missing.empty()) throw FrameNotFound("frame(s) " + joined(missing) + " not given; this model needs " + joined(names));
  return out;
}

LocatedFrames TaskModel::locate(const cv::Mat& image, const cv::Mat& depth) const {
  if (!image_)
    throw InvalidInput("this model uses known frames " + joined(frame_names()) + ": give each pose by name");
  const auto& in = camera_->intrinsics();
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InvalidInput("image must be a non-empty 8-bit grey or BGR image");
  if (image.cols != in.width || image.rows != in.height)
    throw InvalidInput("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                       " px but the camera is " + std::to_string(in.width) + "x" + std::to_string(in.height) + " px");
  if (!depth.empty() && (depth.channels() != 1 || (depth.type() != CV_32F && depth.type() != CV_64F) ||
                         depth.size() != image.size()))
    throw InvalidInput("depth must be a one-channel float image (metres) of the image's size, " +
                       std::to_string(image.cols) + "x" + std::to_string(image.rows) + " px; got " +
                       std::to_string(depth.cols) + "x" + std::to_string(depth.rows) + " px with " +
                       std::to_string(depth.channels()) + " channel(s)");
  LocatedFrames out{frame_names(), Eigen::MatrixX3d::Zero(frames_.size(), 3), std::vector<char>(frames_.size(), 1),
                    Eigen::MatrixX3d::Constant(static_cast<Eigen::Index>(obstacles_.size()), 3, NAN)};
  if (!group_ids_.empty() || !obstacles_.empty()) out = locate_groups(image, depth, std::move(out));
  for (size_t p = 0; p < frames_.size(); ++p) {
    if (frames_[p].kind != FrameSpec::Kind::Hand) continue;
    if (image.channels() != 3) throw InvalidInput("the hand frame needs a colour (BGR) image");
    const auto hand = most_confident(SkinHandDetector(skin_hand_params_for_camera(*camera_)).detect(image));
    if (!hand) throw FrameNotFound("the hand frame: no hand found in the image (the model needs the operator's hand)");
    const Eigen::Vector2d c(hand->centre().x, hand->centre().y);
    const Eigen::Vector3d xyz = camera_->pixel_to_plane(c, camera_->plane_z());
    out.poses.row(static_cast<Eigen::Index>(p)) << xyz.x(), xyz.y(), camera_->keypoint_yaw(c, 0.0, xyz.z());
  }
  return out;
}

LocatedFrames TaskModel::locate_groups(const cv::Mat& image, const cv::Mat& depth, LocatedFrames out) const {
  const auto& im = *image_;
  vision::DetectorOptions det;
  det.detector = im.frames.detector;
  det.max_keypoints = im.max_keypoints;
  const vision::KeypointDetector detector(det);
  vision::Keypoints kps = detector.detect(image);
  const auto world_of = [&](const vision::Keypoints& k) {
    if (!(im.use_depth && !depth.empty())) return vision::keypoint_world_poses(*camera_, k, im.z);
    Eigen::MatrixX3d w(k.size(), 3);
    for (int i = 0; i < k.size(); ++i) {
      const Eigen::Vector2d px = k.pixels.row(i).transpose();
      const Eigen::Vector3d xyz = camera_->pixel_to_world(px, depth_at(depth, px));
      w.row(i) << xyz.x(), xyz.y(), camera_->keypoint_yaw(px, k.angles_deg[i], xyz.z());
    }
    return w;
  };
  Eigen::MatrixX3d world = world_of(kps);
  // A photo larger than the working resolution: the matched members are re-localised at full
  // resolution before the fit (working_resolution.hpp); refine() does nothing otherwise. The
  // keypoints are refined in place, so each localiser refines a copy.
  const auto localise = [&](const vision::Localiser& l) {
    vision::Keypoints mine = kps;
    Eigen::MatrixX3d at = world;
    const Eigen::VectorXi matches = l.match(mine);
    if (detector.refine(image, mine, matches) > 0) at = world_of(mine);
    return l.estimate(matches, at);
  };
  // Obstacles first, each on its own: one that is not in the scene keeps nothing out.
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    for (const auto* localiser : {&obstacle_strict_[k], &obstacle_loose_[k]}) {
      try {
        out.obstacles.row(static_cast<Eigen::Index>(k)) = localise(*localiser).poses.row(0);
        break;
      } catch (const FrameNotFound&) {
      }
    }
  }
  if (!strict_) return out;
  vision::Localisation loc;
  try {
    loc = localise(*strict_);
  } catch (const FrameNotFound&) {
    try {
      loc = localise(*loose_);
    } catch (const FrameNotFound& e) {
      std::vector<std::string> labels;
      for (const auto& f : frames_)
        if (f.kind == FrameSpec::Kind::Group) labels.push_back(f.name);
      throw FrameNotFound(std::string(e.what()) + " [model frames: " + joined(labels) + "]");
    }
  }
  for (size_t p = 0; p < frames_.size(); ++p) {
    if (frames_[p].kind != FrameSpec::Kind::Group) continue;
    const auto k = std::find(loc.groups.begin(), loc.groups.end(), frames_[p].group) - loc.groups.begin();
    out.poses.row(static_cast<Eigen::Index>(p)) = loc.poses.row(k);
    out.seen[p] = loc.seen[static_cast<size_t>(k)];
  }
  return out;
}

int TaskModel::keep_out_obstacles(Eigen::MatrixXd& values, const Eigen::MatrixX3d& poses) const {
  if (poses.rows() == 0) return 0;
  if (poses.rows() != static_cast<Eigen::Index>(obstacles_.size()))
    throw InvalidInput("expected " + std::to_string(obstacles_.size()) + " obstacle poses (NaN rows for one not in the "
                       "scene) or none, got " + std::to_string(poses.rows()));
  std::vector<Eigen::Vector2d> centres(obstacles_.size());
  std::vector<bool> here(obstacles_.size());
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const Eigen::Vector3d lead = poses.row(static_cast<Eigen::Index>(k)).transpose();
    here[k] = lead.allFinite();
    if (here[k]) centres[k] = obstacles_[k].keep_out.world_centre(lead);
  }
  auto enters_another = [&](const Eigen::MatrixXd& v, size_t k) {
    for (size_t m = 0; m < obstacles_.size(); ++m) {
      if (m == k || !here[m]) continue;
      const KeepOut& o = obstacles_[m].keep_out;
      for (Eigen::Index i = 0; i < v.rows(); ++i)
        if (v(i, 3) < o.top + o.radius && (v.row(i).segment<2>(1).transpose() - centres[m]).norm() < o.radius) return true;
    }
    return false;
  };
  // Each obstacle's whole way round (keep_out) unless it runs into another's circle: then only
  // the stretch inside goes onto the arc. Pushed out of one circle, a stretch may still enter
  // another's: a few rounds settle obstacles that stand apart; circles that overlap keep the last
  // word.
  int total = 0;
  for (int round = 0; round < 3; ++round) {
    int moved = 0;
    for (size_t k = 0; k < obstacles_.size(); ++k) {
      if (!here[k]) continue;
      const KeepOut& ko = obstacles_[k].keep_out;
      Eigen::MatrixXd whole = values;
      const int n = round == 0 ? genlfd::keep_out(whole.middleCols(1, 3), centres[k], ko.radius, ko.top, ko.side) : 0;
      if (n && !enters_another(whole, k)) {
        values = std::move(whole);
        moved += n;
      } else {
        moved += genlfd::keep_out(values.middleCols(1, 3), centres[k], ko.radius, ko.top, ko.side, false);
      }
    }
    total += moved;
    if (!moved) break;
  }
  return total;
}

TaskPath TaskModel::reproduce(const LocatedFrames& frames) const { return reproduce(frames, tpgmm().time_grid()); }

TaskPath TaskModel::reproduce(const LocatedFrames& frames, const Eigen::RowVectorXd& t) const {
  const Eigen::RowVectorXd& grid = tpgmm().time_grid();
  if (t.size() == 0) throw InvalidInput("no query times");
  if (!t.allFinite()) throw InvalidInput("query times must be finite");
  // Outside the trained range GMR extrapolates the last component's slope without bound (t =
  // 1000 s put the gripper 521 m away): refuse rather than return it.
  const double lo = grid.minCoeff(), hi = grid.maxCoeff(), slack = 1e-9 * std::max(1.0, hi - lo);
  if (t.minCoeff() < lo - slack || t.maxCoeff() > hi + slack)
    throw InvalidInput("query times [" + std::to_string(t.minCoeff()) + ", " + std::to_string(t.maxCoeff()) +
                       "] s leave the trained time range [" + std::to_string(lo) + ", " + std::to_string(hi) + "] s");
  const std::vector<Frame> params = task_parameters(frames.poses);
  // A copy per call: the models keep regression scratch (tpgmm.hpp), and a copy lets several
  // threads reproduce at once.
  Reproduction r = std::visit(
      [&](const auto& m) {
        if constexpr (std::is_same_v<std::decay_t<decltype(m)>, TPGMM>)
          if (yaw_order_ && yaw_fusion_ == YawFusion::Apart && m.options().order == ReproductionOrder::GmrThenProduct)
            // x, y, z, g | yaw cos, sin
            return TPGMM(m).reproduce(params, t, m.options().order, {0, 0, 0, 0, 1, 1});
        return std::decay_t<decltype(m)>(m).reproduce(params, t);
      },
      model_);
  TaskPath out;
  out.columns = {"t", "x", "y", "z", "g"};
  if (yaw_order_) out.columns.push_back("yaw");
  out.values.resize(t.size(), static_cast<Eigen::Index>(out.columns.size()));
  out.values.col(0) = t.transpose();
  out.values.middleCols(1, 4) = r.means.topRows(4).transpose();
  out.values.col(4) = out.values.col(4).cwiseMax(0.0).cwiseMin(1.0);
  const bool ascending = (t.tail(t.size() - 1).array() > t.head(t.size() - 1).array()).all();
  if (smoothness_ && ascending) {
    // x, y, z under their own 3 x 3 blocks of GMR's covariances (the gripper's steps and the yaw
    // are left as regressed: a gripper closes at once).
    const Eigen::Index O = r.means.rows();
    Eigen::MatrixXd xyz_cov(9, t.size());
    for (Eigen::Index i = 0; i < t.size(); ++i)
      xyz_cov.col(i) = Eigen::Map<const Eigen::MatrixXd>(r.covariances.col(i).data(), O, O).topLeftCorner<3, 3>().reshaped();
    out.values.middleCols(1, 3) = smooth_path(r.means.topRows(3), xyz_cov, t.transpose(), *smoothness_).transpose();
  }
  if (yaw_order_)
    for (Eigen::Index i = 0; i < t.size(); ++i) out.values(i, 5) = std::atan2(r.means(5, i), r.means(4, i)) / yaw_order_;
  const Eigen::MatrixXd straight = out.values.middleCols(1, 3);
  const bool kept_out = keep_out_obstacles(out.values, frames.obstacles) > 0;
  if ((kept_out || timing_ == Timing::ConstantSpeed) && t.size() >= 2 && ascending) {
    // The way round in the time the teacher would take (retime_reshaped()), or the whole path at
    // the demonstrations' constant speed (retime_constant_speed()): outputs, the yaw's (cos, sin)
    // and the covariances read at the new times alike.
    const Eigen::Index O = r.covariances.rows(), Y = yaw_order_ ? 2 : 0;
    Eigen::MatrixXd cols(t.size(), 4 + Y + O);
    cols.leftCols(4) = out.values.middleCols(1, 4);
    if (Y) cols.middleCols(4, 2) = r.means.middleRows(4, 2).transpose();
    cols.rightCols(O) = r.covariances.transpose();
    cols = timing_ == Timing::ConstantSpeed ? retime_constant_speed(cols, t.transpose())
                                            : retime_reshaped(straight, cols, t.transpose());
    out.values.middleCols(1, 4) = cols.leftCols(4);
    if (Y)
      for (Eigen::Index i = 0; i < t.size(); ++i) out.values(i, 5) = std::atan2(cols(i, 5), cols(i, 4)) / yaw_order_;
    r.covariances = cols.rightCols(O).transpose();
    // Read between samples on the arc, a sample sits up to the arc's sag inside the circle (d^2 /
    // 8 r: 0.04 mm for 6 mm steps round 13 cm): back onto it, so the learnt distance holds exactly.
    for (size_t k = 0; kept_out && k < obstacles_.size(); ++k) {
      const Eigen::Vector3d lead = frames.obstacles.row(static_cast<Eigen::Index>(k)).transpose();
      if (!lead.allFinite()) continue;
      const KeepOut& ko = obstacles_[k].keep_out;
      const Eigen::Vector2d c = ko.world_centre(lead);
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        const Eigen::Vector2d v = out.values.row(i).segment<2>(1).transpose() - c;
        const double d = v.norm();
        if (out.values(i, 3) < ko.top + ko.radius && d < ko.radius && d > ko.radius - 1e-3 && d > 0)
          out.values.row(i).segment<2>(1) = (c + v * (ko.radius / d)).transpose();
      }
    }
  }
  out.covariances = std::move(r.covariances);
  out.frames = frames;
  if (workspace_) refuse_beyond_reach(out.values, *workspace_);
  return out;
}

TaskPath TaskModel::reproduce(const cv::Mat& image, const cv::Mat& depth) const {
  return reproduce(locate(image, depth));
}

cv::Mat read_image(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InvalidInput("image " + path + " does not exist or cannot be read");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string data = ss.str();
  if (data.empty()) throw InvalidInput("image " + path + " is empty");
  const cv::Mat buf(1, static_cast<int>(data.size()), CV_8U, const_cast<char*>(data.data()));
  cv::Mat image = cv::imdecode(buf, cv::IMREAD_COLOR);
  if (image.empty()) throw InvalidInput("image " + path + " is not an image file OpenCV can decode (PNG, JPEG, ...)");
  return image;
}

cv::Mat read_depth(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InvalidInput("depth " + path + " does not exist or cannot be read");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string data = ss.str();
  // .npy (numpy's format, as genlfd teach writes depth): magic, version, header length, a dict.
  const auto bad = [&](const std::string& why) {
    return InvalidInput("depth " + path + ": " + why + "; expected a .npy float32/float64 (H, W) array of metres");
  };
  if (data.size() < 10 || data.compare(0, 6, "\x93NUMPY") != 0) throw bad("not a .npy file");
  const int major = static_cast<unsigned char>(data[6]);
  std::size_t len = 0, start = 0;
  if (major == 1) {
    len = static_cast<unsigned char>(data[8]) | static_cast<std::size_t>(static_cast<unsigned char>(data[9])) << 8;
    start = 10;
  } else if ((major == 2 || major == 3) && data.size() >= 12) {
    for (int i = 0; i < 4; ++i) len |= static_cast<std::size_t>(static_cast<unsigned char>(data[8 + i])) << (8 * i);
    start = 12;
  } else {
    throw bad("unknown .npy version " + std::to_string(major));
  }
  if (start + len > data.size()) throw bad("truncated header");
  const std::string header = data.substr(start, len);
  const auto value = [&](const std::string& key) {
    const auto k = header.find("'" + key + "'");
    if (k == std::string::npos) throw bad("header has no " + key);
    return header.substr(header.find(':', k) + 1);
  };
  const std::string descr = value("descr");
  const auto q1 = descr.find('\''), q2 = q1 == std::string::npos ? q1 : descr.find('\'', q1 + 1);
  const std::string dtype = q2 == std::string::npos ? "" : descr.substr(q1 + 1, q2 - q1 - 1);
  const bool f4 = dtype == "<f4", f8 = dtype == "<f8";
  if (!f4 && !f8) throw bad("dtype is " + (dtype.empty() ? std::string("unreadable") : dtype));
  const std::string order = value("fortran_order");
  if (order.compare(order.find_first_not_of(' '), 5, "False") != 0) throw bad("Fortran order");
  const std::string shape = value("shape");
  long long h = -1, w = -1;
  if (std::sscanf(shape.c_str(), " (%lld, %lld)", &h, &w) != 2 || h <= 0 || w <= 0) throw bad("shape is not (H, W)");
  const std::size_t bytes = static_cast<std::size_t>(h * w) * (f4 ? 4 : 8);
  if (data.size() - start - len != bytes) throw bad("data size does not match the shape");
  cv::Mat out(static_cast<int>(h), static_cast<int>(w), f4 ? CV_32F : CV_64F);
  std::memcpy(out.data, data.data() + start + len, bytes);
  return out;
}

}  // namespace genlfd
