#pragma once
/// @file task_model.hpp
/// What `genlfd train` learnt, as a controller uses it: a camera image in, a path out.
///
/// A TaskModel is a fitted TP-GMM (or ring TP-GMM) plus how to find each of its frames in a new
/// scene. Frames come from a simulator or another sensor by name (`known` models), or from the
/// image (`image` models): the lead frames of redundant-frame groups, found again by matching the
/// demonstrations' keypoints (localisation.hpp), and optionally the operator's hand
/// (hands.hpp). The file format (one file, a JSON header and a binary array section) is
/// docs/task-model-format.md; Python's genlfd.TaskModel reads and writes it through this class.
///
/// @code
///   const auto model = genlfd::TaskModel::load("cube.model");
///   const cv::Mat image = genlfd::read_image("scene.png");
///   const genlfd::TaskPath path = model.reproduce(model.locate(image));
///   // path.values: (T, 5) t, x, y, z, g  (or 6 with the gripper yaw), metres and seconds
/// @endcode
///
/// Threads: every const method may be called from several threads at once on one TaskModel
/// (a vision thread locating while a planning thread reproduces): nothing is cached and
/// reproduce() regresses on its own copy of the model. OpenCV's own thread pool may run inside
/// locate(); cv::setNumThreads(1) keeps each call on its caller's thread.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "genlfd/camera.hpp"
#include "genlfd/frame.hpp"
#include "genlfd/groups.hpp"
#include "genlfd/keep_out.hpp"
#include "genlfd/localisation.hpp"
#include "genlfd/matching.hpp"
#include "genlfd/ring_tpgmm.hpp"
#include "genlfd/smoothness.hpp"
#include "genlfd/tpgmm.hpp"

namespace genlfd {

constexpr const char* kTaskModelFormatName = "genlfd-task-model";
/// Version 3: one file (versions 1 and 2 were JSON plus an NPZ sidecar; Python upgrades them).
constexpr int kTaskModelFormatVersion = 3;

/// How one model frame is found in a new scene, and how the model sees it.
struct FrameSpec {
  enum class Kind { Known, Group, Hand };
  std::string name;      ///< known: the scene's name for it ("cube"); image: a label ("g3", "hand")
  Kind kind = Kind::Known;
  /// The path's position is expressed in the frame's rotation. False: an orientation-less frame,
  /// seen with world-aligned axes at its anchor.
  bool oriented = true;
  int group = -1;        ///< Kind::Group: the redundant-frame group whose lead this is
  /// Where the model frame's origin sits in the lead frame, metres (orientation_free_anchor()).
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero();

  /// The model frame's (x, y, angle) for a lead pose (x, y metres, angle rad): the anchor
  /// composed with the lead, and the lead's angle, or 0 for an orientation-less frame.
  Eigen::Vector3d origin(const Eigen::Vector3d& lead) const;
};
std::string to_string(FrameSpec::Kind kind);  ///< "known" | "group" | "hand"

/// An object the paths keep out of (keep_out.hpp): found in a new scene like a model frame, but
/// not one of the TP-GMM's frames, so it shapes the path only where it stands in the way.
/// train() finds obstacles among the candidate frames the path does not depend on.
struct Obstacle {
  FrameSpec frame;   ///< how it is found: a group (image models) or a name (known models); anchor unused
  KeepOut keep_out;  ///< its circle, centred in the lead frame
};

/// What finds the image frames again: the training images' candidate frames and groups.
struct ImageFrameSet {
  vision::CandidateFrames frames;
  vision::FrameGroups groups;
  vision::PlanarPoses poses;  ///< the frames' world poses in each training image
  /// The camera as genlfd.Camera.to_dict() writes it ("pinhole" or "downward-ideal"): kept
  /// verbatim so a model round-trips exactly.
  std::string camera_json;
  double z = 0.0;             ///< height of the plane keypoints are placed on without depth
  int max_keypoints = 0;      ///< detector setting used in training
  bool use_depth = false;     ///< training keypoints were placed at their measured depth
  vision::LocaliserOptions localiser;
};

/// The model's frames in one scene, in model order.
struct LocatedFrames {
  std::vector<std::string> names;
  Eigen::MatrixX3d poses;  ///< (P, 3) lead poses: x, y (metres), angle (radians)
  std::vector<char> seen;  ///< found directly; false: inferred through the lead's group
  /// (K, 3) lead poses of the model's obstacles, a NaN row where one is not in the scene (it then
  /// keeps nothing out); no rows: none looked for.
  Eigen::MatrixX3d obstacles;
};

/// A reproduced path.
struct TaskPath {
  std::vector<std::string> columns;  ///< "t", "x", "y", "z", "g" [, "yaw"]
  /// (T, columns): seconds, metres, g clipped to [0, 1], yaw in (-pi/n, pi/n] radians for a
  /// model of yaw order n (the yaw is known modulo 2 pi / n).
  Eigen::MatrixXd values;
  /// (O*O, T): the TP-GMR covariance of the model's outputs (x, y, z, g [, yaw_cos, yaw_sin])
  /// at each step, column-major O x O blocks.
  Eigen::MatrixXd covariances;
  LocatedFrames frames;  ///< the frames it was regressed for
};

/// The core frames (task parameters) of one scene for lead poses (P, 3), one per spec: position
/// axes rotated by the lead (oriented) or world-aligned at the anchor (orientation-less); with
/// yaw_order n > 0 also the yaw's (cos, sin) axes, rotated by n times the lead's angle (a grasp
/// turns with its object even where the position does not).
/// @throws InvalidInput if the counts disagree or a pose is not finite
std::vector<Frame> task_parameters(const std::vector<FrameSpec>& specs, int yaw_order, const Eigen::MatrixX3d& lead_poses);

using TaskGMM = std::variant<TPGMM, RingTPGMM>;

/// The box the demonstrated paths filled (world x, y, z metres). A reproduced path may leave it,
/// as new scenes move the objects, but only by the margin of reach_margin(): beyond, the frames
/// given or found are not where the task was taught (frames in millimetres, a wrong camera, a
/// keypoint matched across the room), and a path there is refused rather than handed to a robot.
struct Workspace {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  /// Per axis: the larger of 0.25 m and the box's own extent (a path may reach as far again).
  Eigen::Vector3d reach_margin() const { return ((hi - lo).array().max(0.25)).matrix(); }
};

/// How a model that learnt the gripper's yaw fuses it over its frames. Apart (what training
/// writes): the yaw's (cos, sin) and the position (x, y, z, g) are fused over the frames each on
/// its own (TPGMM::reproduce with blocks), so a yaw the frames disagree on in a new scene does
/// not pull the position through the components' correlations. The yaw is the output the frames
/// disagree on most: each turns it by n times its own angle (n = 4 for a cube), so objects
/// turned unlike any taught make their frames' yaws part widely. Fused with the position
/// (WithPosition, GENLFD.md section 4's one product), such a cube put the grasp 9 cm off it in
/// the workcell's obstacle task, and the path ran 1.46 times the obstacle-free model's length
/// with nothing in the way (seed 1, scene 61). Every choice of training is judged without the
/// yaw, so Apart also reproduces the positions as they were judged. The position's own outputs
/// stay in one product: apart, they lose what each frame's correlations tell (the held-out
/// error of pick-and-place's two frames rose 23 -> 41 mm). WithPosition is how files written
/// before this existed reproduce, and how a model reproduced in the product-then-GMR order fuses
/// (TPGMM::reproduce). No effect on a model without a yaw.
enum class YawFusion { Apart, WithPosition };
std::string to_string(YawFusion f);                      ///< "apart" | "with-position"
YawFusion yaw_fusion_from_string(const std::string& s);  ///< @throws InvalidInput

class TaskModel {
public:
  /// @param model fitted on columns t, x, y, z, g (+ yaw_cos, yaw_sin when yaw_order > 0), one
  ///        frame per spec
  /// @param image required when the specs are group or hand frames, absent for known frames
  /// @param info_json the training summary, a JSON object kept in the file
  /// @throws InvalidInput when the parts disagree (frame counts, groups out of range, layout)
  /// @param workspace where the demonstrated paths ran; reproduce() refuses paths far beyond it
  ///        (none: no such check, as in files written before it existed)
  /// @param obstacles objects every reproduction keeps out of (none in files written before them)
  /// @param yaw_fusion how the yaw is fused over the frames (no effect without a yaw)
  /// @param timing how reproduce() times the regressed path (timing.hpp)
  /// @param smoothness how smoothly the demonstrations moved; reproduce() regresses the path
  ///        under it (smooth_path()); none: GMR's per-step means, as files before it reproduce
  TaskModel(TaskGMM model, std::vector<FrameSpec> frames, int yaw_order, std::optional<ImageFrameSet> image,
            std::string name = "", std::string info_json = "{}", std::optional<Workspace> workspace = std::nullopt,
            std::vector<Obstacle> obstacles = {}, YawFusion yaw_fusion = YawFusion::Apart,
            Timing timing = Timing::AsRegressed, std::optional<Smoothness> smoothness = std::nullopt);

  /// @throws ModelFormatError naming the file and what is wrong (missing, truncated, edited,
  ///         newer version, inconsistent parts); InvalidInput for a folder or a FIFO
  static TaskModel load(const std::string& path);
  static TaskModel from_bytes(const std::string& bytes, const std::string& source = "task model");
  /// Replaces @p path by one rename (write_file_atomically). @throws InvalidInput
  void save(const std::string& path) const;
  std::string to_bytes() const;

  /// The frames in an image (8-bit BGR or grey, the camera's size) and, for a model trained
  /// with depth, its depth image (CV_32F or CV_64F, metres along the optical axis; empty: the
  /// keypoints are placed on the plane at z()).
  /// @throws FrameNotFound naming the object; InvalidInput for a known-frame model or a bad image
  LocatedFrames locate(const cv::Mat& image, const cv::Mat& depth = cv::Mat()) const;
  /// Known frames by name: (x, y, angle) each. @throws FrameNotFound (one missing), InvalidInput
  ///         (an unknown name, or an image model)
  LocatedFrames given(const std::map<std::string, Eigen::Vector3d>& poses) const;

  /// The TP-GMR path on the training time grid, or at times @p t (inside the trained range), made
  /// the most probable under the demonstrations' smoothness (smooth_path(), x-y-z; not for times
  /// that do not ascend), kept
  /// out of every obstacle found (keep_out(): a stretch entering a circle taken round it) and then
  /// re-timed so the way round takes the time it takes at the path's speed (retime_reshaped()),
  /// or, for a model timed at constant speed, so the whole path moves at constant speed
  /// (retime_constant_speed(); it then also times the way round). Times that do not ascend are
  /// not re-timed.
  /// @throws InvalidInput for times outside the trained range, a wrong number of frames, or a
  ///         path beyond the workspace's reach margin (naming the sample and the box)
  TaskPath reproduce(const LocatedFrames& frames) const;
  TaskPath reproduce(const LocatedFrames& frames, const Eigen::RowVectorXd& t) const;
  /// locate() then reproduce().
  TaskPath reproduce(const cv::Mat& image, const cv::Mat& depth = cv::Mat()) const;

  /// genlfd::task_parameters() of this model's frames.
  std::vector<Frame> task_parameters(const Eigen::MatrixX3d& lead_poses) const {
    return genlfd::task_parameters(frames_, yaw_order_, lead_poses);
  }

  const TaskGMM& model() const { return model_; }
  bool ring() const { return std::holds_alternative<RingTPGMM>(model_); }
  const TPGMM& tpgmm() const;  ///< the reproduction TP-GMM (a ring model's inner one)
  const std::vector<FrameSpec>& frames() const { return frames_; }
  std::vector<std::string> frame_names() const;
  int yaw_order() const { return yaw_order_; }
  YawFusion yaw_fusion() const { return yaw_fusion_; }
  Timing timing() const { return timing_; }
  const std::optional<Smoothness>& smoothness() const { return smoothness_; }
  bool image_frames() const { return image_.has_value(); }
  const std::optional<ImageFrameSet>& image() const { return image_; }
  const Camera& camera() const;  ///< @throws InvalidInput for a known-frame model
  const std::string& name() const { return name_; }
  const std::string& info_json() const { return info_json_; }
  const std::optional<Workspace>& workspace() const { return workspace_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  std::vector<std::string> columns() const;  ///< the model's data columns

  /// Layout of the model's data for a yaw order: (t, x, y, z, g), yaw (cos, sin) spatial too.
  static DataLayout layout(int yaw_order);

private:
  LocatedFrames locate_groups(const cv::Mat& image, const cv::Mat& depth, LocatedFrames out) const;
  /// @returns the number of samples moved
  int keep_out_obstacles(Eigen::MatrixXd& values, const Eigen::MatrixX3d& poses) const;

  TaskGMM model_;
  std::vector<FrameSpec> frames_;
  int yaw_order_ = 0;
  YawFusion yaw_fusion_ = YawFusion::Apart;
  Timing timing_ = Timing::AsRegressed;
  std::optional<Smoothness> smoothness_;
  std::optional<ImageFrameSet> image_;
  std::string name_;
  std::string info_json_;
  std::optional<Workspace> workspace_;
  std::vector<Obstacle> obstacles_;
  std::optional<Camera> camera_;
  std::vector<int> group_ids_;  // relevant groups in model order
  // Strict (the original's test-time ratio) and loose (retry) localisers; built once, const.
  std::optional<vision::Localiser> strict_, loose_;
  std::vector<vision::Localiser> obstacle_strict_, obstacle_loose_;  // one each per group obstacle
};

/// The camera of a genlfd.Camera.to_dict() JSON text. @throws ModelFormatError naming the field
Camera camera_from_json(const std::string& text, const std::string& source = "camera");

/// Reads an image file through OpenCV's decoder (BGR, 8-bit), so C++ and Python decode alike.
/// @throws InvalidInput naming the file if it is missing or not an image
cv::Mat read_image(const std::string& path);
/// Reads a depth image: a .npy of float32/float64 (H, W) metres, or a 16-bit PNG in millimetres.
/// @throws InvalidInput naming the file
cv::Mat read_depth(const std::string& path);

}  // namespace genlfd
