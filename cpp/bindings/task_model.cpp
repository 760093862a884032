// genlfd::TaskModel -> genlfd._genlfd.vision.TaskModel (genlfd.TaskModel wraps it), and the
// restore functions the version 1-2 reader (genlfd upgrade) rebuilds candidate frames and groups
// with from the arrays of an NPZ sidecar.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "cv_numpy.hpp"
#include "genlfd/errors.hpp"
#include "genlfd/groups.hpp"
#include "genlfd/hands.hpp"
#include "genlfd/matching.hpp"
#include "genlfd/task_model.hpp"

namespace genlfd::bindings {
using namespace genlfd::vision;

namespace {

cv::Mat depth_view(const py::object& depth, py::array_t<double, py::array::c_style | py::array::forcecast>& keep) {
  if (depth.is_none()) return cv::Mat();
  keep = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(depth);
  if (!keep || keep.ndim() != 2) throw InvalidInput("depth must be a (H, W) float array of metres");
  return cv::Mat(static_cast<int>(keep.shape(0)), static_cast<int>(keep.shape(1)), CV_64F,
                 const_cast<double*>(keep.data()));
}

py::array_t<std::uint8_t> image_to_numpy(const cv::Mat& m) {
  py::array_t<std::uint8_t> out({m.rows, m.cols, m.channels()});
  for (int r = 0; r < m.rows; ++r)
    std::memcpy(out.mutable_data(r, 0, 0), m.ptr<std::uint8_t>(r), static_cast<size_t>(m.cols) * m.channels());
  return out;
}

FrameSpec::Kind kind_from(const std::string& s) {
  if (s == "known") return FrameSpec::Kind::Known;
  if (s == "group") return FrameSpec::Kind::Group;
  if (s == "hand") return FrameSpec::Kind::Hand;
  throw InvalidInput("frame kind must be 'known', 'group' or 'hand', got '" + s + "'");
}

}  // namespace

void bind_task_model(py::module_& root) {
  py::module_ m = root.attr("vision");
  py::class_<LocaliserOptions>(m, "LocaliserOptions", "Settings of the localiser (genlfd/localisation.hpp).")
      .def(py::init<>())
      .def_readwrite("ratio", &LocaliserOptions::ratio)
      .def_readwrite("max_members_per_group", &LocaliserOptions::max_members_per_group)
      .def_readwrite("inlier_distance_m", &LocaliserOptions::inlier_distance_m)
      .def_readwrite("inlier_angle_deg", &LocaliserOptions::inlier_angle_deg)
      .def_readwrite("min_inliers", &LocaliserOptions::min_inliers)
      .def_readwrite("use_flann", &LocaliserOptions::use_flann)
      .def_readwrite("seed", &LocaliserOptions::seed);

  py::class_<FrameSpec>(m, "FrameSpec", "How one model frame is found in a new scene (genlfd/task_model.hpp).")
      .def(py::init([](std::string name, const std::string& kind, bool oriented, int group, Eigen::Vector2d anchor) {
             FrameSpec f;
             f.name = std::move(name);
             f.kind = kind_from(kind);
             f.oriented = oriented;
             f.group = group;
             f.anchor = anchor;
             return f;
           }),
           py::arg("name"), py::arg("kind"), py::arg("oriented") = true, py::arg("group") = -1,
           py::arg("anchor") = Eigen::Vector2d::Zero())
      .def_readonly("name", &FrameSpec::name)
      .def_property_readonly("kind", [](const FrameSpec& f) { return to_string(f.kind); })
      .def_readonly("oriented", &FrameSpec::oriented)
      .def_readonly("group", &FrameSpec::group)
      .def_readonly("anchor", &FrameSpec::anchor)
      .def("origin", &FrameSpec::origin, py::arg("lead"));

  py::class_<ImageFrameSet>(m, "ImageFrameSet", "The training images' candidate frames and groups.")
      .def(py::init([](CandidateFrames frames, FrameGroups groups, PlanarPoses poses, std::string camera_json, double z,
                       int max_keypoints, bool use_depth, LocaliserOptions localiser) {
             return ImageFrameSet{std::move(frames), std::move(groups), std::move(poses), std::move(camera_json),
                                  z, max_keypoints, use_depth, localiser};
           }),
           py::arg("frames"), py::arg("groups"), py::arg("poses"), py::arg("camera_json"), py::arg("z"),
           py::arg("max_keypoints"), py::arg("use_depth"), py::arg_v("localiser", LocaliserOptions(), "LocaliserOptions()"))
      .def_readonly("frames", &ImageFrameSet::frames)
      .def_readonly("groups", &ImageFrameSet::groups)
      .def_readonly("poses", &ImageFrameSet::poses)
      .def_readonly("camera_json", &ImageFrameSet::camera_json)
      .def_readonly("z", &ImageFrameSet::z)
      .def_readonly("max_keypoints", &ImageFrameSet::max_keypoints)
      .def_readonly("use_depth", &ImageFrameSet::use_depth)
      .def_readonly("localiser", &ImageFrameSet::localiser);

  py::class_<Obstacle>(m, "Obstacle", "An object the paths keep out of (genlfd::Obstacle).")
      .def(py::init([](FrameSpec frame, KeepOut keep_out) { return Obstacle{std::move(frame), keep_out}; }),
           py::arg("frame"), py::arg("keep_out"))
      .def_readonly("frame", &Obstacle::frame)
      .def_readonly("keep_out", &Obstacle::keep_out);

  py::class_<LocatedFrames>(m, "LocatedFrames", "The model's frames in one scene (lead poses x, y, angle).")
      .def(py::init([](std::vector<std::string> names, Eigen::MatrixX3d poses, std::vector<bool> seen,
                       std::optional<Eigen::MatrixX3d> obstacles) {
             if (static_cast<Eigen::Index>(names.size()) != poses.rows() || seen.size() != names.size())
               throw InvalidInput("LocatedFrames: names, poses and seen disagree on the number of frames");
             return LocatedFrames{std::move(names), std::move(poses), std::vector<char>(seen.begin(), seen.end()),
                                  obstacles ? *obstacles : Eigen::MatrixX3d(0, 3)};
           }),
           py::arg("names"), py::arg("poses"), py::arg("seen"), py::arg("obstacles") = py::none())
      .def_readonly("names", &LocatedFrames::names)
      .def_readonly("poses", &LocatedFrames::poses)
      .def_readonly("obstacles", &LocatedFrames::obstacles)
      .def_property_readonly("seen",
                             [](const LocatedFrames& f) { return std::vector<bool>(f.seen.begin(), f.seen.end()); });

  py::class_<TaskPath>(m, "TaskPath", "A reproduced path: values (T, columns) and output covariances.")
      .def_readonly("columns", &TaskPath::columns)
      .def_readonly("values", &TaskPath::values)
      .def_readonly("covariances", &TaskPath::covariances)
      .def_readonly("frames", &TaskPath::frames);

  py::class_<Workspace>(m, "Workspace", "Where the demonstrated paths ran (genlfd::Workspace).")
      .def(py::init([](Eigen::Vector3d lo, Eigen::Vector3d hi) { return Workspace{lo, hi}; }), py::arg("lo"),
           py::arg("hi"))
      .def_readonly("lo", &Workspace::lo)
      .def_readonly("hi", &Workspace::hi)
      .def("reach_margin", &Workspace::reach_margin);

  py::class_<TaskModel>(m, "TaskModel", "C++ task model; use genlfd.TaskModel.")
      .def(py::init([](const py::object& model, std::vector<FrameSpec> frames, int yaw_order,
                       std::optional<ImageFrameSet> image, std::string name, std::string info_json,
                       std::optional<Workspace> workspace, std::vector<Obstacle> obstacles,
                       const std::string& yaw_fusion, const std::string& timing,
                       std::optional<Smoothness> smoothness) {
             TaskGMM gmm = py::isinstance<RingTPGMM>(model) ? TaskGMM(model.cast<RingTPGMM>())
                                                             : TaskGMM(model.cast<TPGMM>());
             return TaskModel(std::move(gmm), std::move(frames), yaw_order, std::move(image), std::move(name),
                              std::move(info_json), std::move(workspace), std::move(obstacles),
                              yaw_fusion_from_string(yaw_fusion), timing_from_string(timing), smoothness);
           }),
           py::arg("model"), py::arg("frames"), py::arg("yaw_order"), py::arg("image"), py::arg("name") = "",
           py::arg("info_json") = "{}", py::arg("workspace") = py::none(),
           py::arg("obstacles") = std::vector<Obstacle>{}, py::arg("yaw_fusion") = "apart",
           py::arg("timing") = "as-regressed", py::arg("smoothness") = py::none())
      .def_property_readonly("yaw_fusion", [](const TaskModel& t) { return to_string(t.yaw_fusion()); })
      .def_property_readonly("timing", [](const TaskModel& t) { return to_string(t.timing()); })
      .def_property_readonly("smoothness", &TaskModel::smoothness)
      .def_property_readonly("workspace", &TaskModel::workspace)
      .def_property_readonly("obstacles", &TaskModel::obstacles)
      .def_static("load", &TaskModel::load, py::arg("path"))
      .def_static(
          "from_bytes", [](const py::bytes& b, const std::string& source) { return TaskModel::from_bytes(b, source); },
          py::arg("data"), py::arg("source") = "task model")
      .def("save", &TaskModel::save, py::arg("path"))
      .def("to_bytes", [](const TaskModel& t) { return py::bytes(t.to_bytes()); })
      .def(
          "locate",
          [](const TaskModel& t, const py::array& image, const py::object& depth) {
            const cv::Mat view = image_view(image);
            py::array_t<double, py::array::c_style | py::array::forcecast> keep;
            const cv::Mat d = depth_view(depth, keep);
            py::gil_scoped_release release;
            return t.locate(view, d);
          },
          py::arg("image"), py::arg("depth") = py::none())
      .def("given", &TaskModel::given, py::arg("poses"))
      .def(
          "reproduce",
          [](const TaskModel& t, const LocatedFrames& f, const std::optional<Eigen::RowVectorXd>& times) {
            py::gil_scoped_release release;
            return times ? t.reproduce(f, *times) : t.reproduce(f);
          },
          py::arg("frames"), py::arg("t") = py::none())
      .def(
          "reproduce_image",
          [](const TaskModel& t, const py::array& image, const py::object& depth) {
            const cv::Mat view = image_view(image);
            py::array_t<double, py::array::c_style | py::array::forcecast> keep;
            const cv::Mat d = depth_view(depth, keep);
            py::gil_scoped_release release;
            return t.reproduce(view, d);
          },
          py::arg("image"), py::arg("depth") = py::none())
      .def("task_parameters", &TaskModel::task_parameters, py::arg("lead_poses"))
      .def_static("layout", &TaskModel::layout, py::arg("yaw_order"))
      .def_property_readonly("model",
                             [](const TaskModel& t) -> py::object {
                               if (t.ring()) return py::cast(std::get<RingTPGMM>(t.model()));
                               return py::cast(std::get<TPGMM>(t.model()));
                             })
      .def_property_readonly("frames", &TaskModel::frames)
      .def_property_readonly("frame_names", &TaskModel::frame_names)
      .def_property_readonly("yaw_order", &TaskModel::yaw_order)
      .def_property_readonly("ring", &TaskModel::ring)
      .def_property_readonly("image", &TaskModel::image)
      .def_property_readonly("name", &TaskModel::name)
      .def_property_readonly("info_json", &TaskModel::info_json)
      .def_property_readonly("columns", &TaskModel::columns);
  m.def("task_parameters", &genlfd::task_parameters, py::arg("specs"), py::arg("yaw_order"), py::arg("lead_poses"));
  m.attr("TASK_MODEL_FORMAT") = kTaskModelFormatName;
  m.attr("TASK_MODEL_VERSION") = kTaskModelFormatVersion;

  m.def("read_image", [](const std::string& path) { return image_to_numpy(genlfd::read_image(path)); },
        py::arg("path"), "An image file as (H, W, 3) uint8 BGR, decoded by the core's OpenCV.");
  m.def(
      "read_depth",
      [](const std::string& path) {
        cv::Mat d = genlfd::read_depth(path);
        if (d.type() == CV_32F) d.convertTo(d, CV_64F);
        py::array_t<double> out({d.rows, d.cols});
        std::memcpy(out.mutable_data(), d.ptr<double>(), sizeof(double) * d.total());
        return out;
      },
      py::arg("path"), "A depth image (.npy, metres) as (H, W) float64, read by the core.");
  m.def(
      "skin_hand_params_for_camera",
      [](const Camera& camera, double hand_area_m2, double gap_depth_m, double open_m, double close_m,
         SkinHandParams colour) {
        return skin_hand_params_for_camera(camera, HandSizes{hand_area_m2, gap_depth_m, open_m, close_m}, colour);
      },
      py::arg("camera"), py::arg("hand_area_m2") = HandSizes().hand_area_m2,
      py::arg("gap_depth_m") = HandSizes().gap_depth_m, py::arg("open_m") = HandSizes().open_m,
      py::arg("close_m") = HandSizes().close_m, py::arg_v("colour", SkinHandParams(), "SkinHandParams()"));
  m.def(
      "restore_candidate_frames",
      [](Eigen::MatrixXi keypoint_index, std::vector<Eigen::MatrixX2d> pixels, Eigen::MatrixXd angles_deg,
         Eigen::MatrixXd responses, const std::vector<py::array>& descriptors, std::vector<int> matches_per_image,
         std::vector<int> keypoints_per_image, int reference, const std::string& detector, int width, int height) {
        const auto M = keypoint_index.rows(), n = keypoint_index.cols();
        if (static_cast<Eigen::Index>(pixels.size()) != M || static_cast<Eigen::Index>(descriptors.size()) != M ||
            angles_deg.rows() != M || angles_deg.cols() != n || responses.rows() != M || responses.cols() != n)
          throw InvalidInput("restore_candidate_frames: arrays disagree on the number of images or frames");
        CandidateFrames f;
        f.keypoint_index = std::move(keypoint_index);
        for (Eigen::Index i = 0; i < M; ++i) {
          if (pixels[i].rows() != n) throw InvalidInput("restore_candidate_frames: pixels of image " + std::to_string(i) + " are not (n, 2)");
          cv::Mat d = descriptors_from_numpy(descriptors[i]);
          if (d.rows != n) throw InvalidInput("restore_candidate_frames: descriptors of image " + std::to_string(i) + " are not (n, D)");
          f.descriptors.push_back(d);
        }
        f.pixels = std::move(pixels);
        f.angles_deg = std::move(angles_deg);
        f.responses = std::move(responses);
        f.matches_per_image = std::move(matches_per_image);
        f.keypoints_per_image = std::move(keypoints_per_image);
        f.reference = reference;
        f.detector = detector_from_name(detector);
        f.image_width = width;
        f.image_height = height;
        return f;
      },
      py::arg("keypoint_index"), py::arg("pixels"), py::arg("angles_deg"), py::arg("responses"), py::arg("descriptors"),
      py::arg("matches_per_image"), py::arg("keypoints_per_image"), py::arg("reference"), py::arg("detector"),
      py::arg("width"), py::arg("height"));
  m.def(
      "restore_frame_groups",
      [](std::vector<std::vector<int>> members, std::vector<int> leads, Eigen::VectorXi group_of,
         std::vector<Eigen::MatrixX3d> offsets, std::vector<Eigen::VectorXd> offset_spread_m, const std::string& rule,
         double epsilon, bool truncated, int n_groups_found) {
        const auto G = leads.size();
        if (members.size() != G || offsets.size() != G || offset_spread_m.size() != G)
          throw InvalidInput("restore_frame_groups: members, leads, offsets and spreads disagree on the number of groups");
        for (size_t g = 0; g < G; ++g) {
          const auto k = static_cast<Eigen::Index>(members[g].size());
          if (k == 0 || members[g][0] != leads[g] || offsets[g].rows() != k || offset_spread_m[g].size() != k)
            throw InvalidInput("restore_frame_groups: group " + std::to_string(g) + " is inconsistent");
          for (int f : members[g])
            if (f < 0 || f >= group_of.size() || group_of[f] != static_cast<int>(g))
              throw InvalidInput("restore_frame_groups: group " + std::to_string(g) + " names frame " + std::to_string(f) +
                                 " that group_of does not put in it");
        }
        FrameGroups out;
        out.members = std::move(members);
        out.leads = std::move(leads);
        out.group_of = std::move(group_of);
        out.offsets = std::move(offsets);
        out.offset_spread_m = std::move(offset_spread_m);
        if (rule == "tolerance")
          out.rule = GroupRule::Tolerance;
        else if (rule == "thesis")
          out.rule = GroupRule::Thesis;
        else
          throw InvalidInput("restore_frame_groups: rule must be \"tolerance\" or \"thesis\", got \"" + rule + "\"");
        out.epsilon = epsilon;
        out.truncated = truncated;
        out.n_groups_found = n_groups_found;
        return out;
      },
      py::arg("members"), py::arg("leads"), py::arg("group_of"), py::arg("offsets"), py::arg("offset_spread_m"),
      py::arg("rule"), py::arg("epsilon"), py::arg("truncated"), py::arg("n_groups_found"));
}

}  // namespace genlfd::bindings
