// genlfd::vision keypoints and cross-image matching -> genlfd._genlfd.vision
#include "genlfd/keypoints.hpp"
#include "genlfd/matching.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "cv_numpy.hpp"

namespace genlfd::bindings {
using namespace genlfd::vision;

void bind_keypoints(py::module_& root) {
  py::module_ m = root.def_submodule("vision", "image task parameters (genlfd::vision)");
  static const DetectorOptions kDetect;
  static const MatchOptions kMatch;
  py::dict match;
  match["ratio"] = kMatch.ratio;
  match["mutual"] = kMatch.mutual;
  match["cycle_check"] = kMatch.cycle_check;
  match["reference"] = kMatch.reference;
  match["max_missing"] = kMatch.max_missing;
  m.attr("MATCH_DEFAULTS") = match;
  py::enum_<Detector>(m, "Detector")
      .value("SIFT", Detector::SIFT)
      .value("ORB", Detector::ORB)
      .value("AKAZE", Detector::AKAZE);
  m.def("detector_from_name", &detector_from_name, py::arg("name"));
  m.def("detector_name", &detector_name, py::arg("detector"));
  // OpenCV parallelises SIFT internally; n <= 0 restores its default (all cores).
  m.def("set_num_threads", [](int n) { cv::setNumThreads(n <= 0 ? -1 : n); }, py::arg("n"));
  m.def("get_num_threads", []() { return cv::getNumThreads(); });

  py::class_<Keypoints>(m, "Keypoints")
      .def(py::init<>())
      .def_readwrite("pixels", &Keypoints::pixels)
      .def_readwrite("angles_deg", &Keypoints::angles_deg)
      .def_readwrite("responses", &Keypoints::responses)
      .def_readwrite("sizes", &Keypoints::sizes)
      .def_property(
          "descriptors", [](const Keypoints& k) { return descriptors_to_numpy(k.descriptors); },
          [](Keypoints& k, const py::array& a) { k.descriptors = descriptors_from_numpy(a); })
      .def_readwrite("detector", &Keypoints::detector)
      .def_readwrite("image_width", &Keypoints::image_width)
      .def_readwrite("image_height", &Keypoints::image_height)
      .def_readwrite("working_width", &Keypoints::working_width)
      .def_readwrite("working_height", &Keypoints::working_height)
      .def("__len__", &Keypoints::size)
      .def("subset", &Keypoints::subset, py::arg("indices"));

  py::class_<KeypointDetector>(m, "KeypointDetector")
      .def(py::init([](const std::string& detector, int max_keypoints, bool refine_angles, double blur_sigma,
                       int max_working_side, int working_side, bool refine_positions) {
             DetectorOptions o;
             o.blur_sigma = blur_sigma;
             o.detector = detector_from_name(detector);
             o.max_keypoints = max_keypoints;
             o.refine_angles = refine_angles;
             o.max_working_side = max_working_side;
             o.working_side = working_side;
             o.refine_positions = refine_positions;
             return KeypointDetector(o);
           }),
           // DetectorOptions' own defaults (keypoints.hpp), written once.
           py::arg("detector") = detector_name(kDetect.detector), py::arg("max_keypoints") = kDetect.max_keypoints,
           py::arg("refine_angles") = kDetect.refine_angles, py::arg("blur_sigma") = kDetect.blur_sigma,
           py::arg("max_working_side") = kDetect.max_working_side, py::arg("working_side") = kDetect.working_side,
           py::arg("refine_positions") = kDetect.refine_positions)
      .def(
          "detect",
          [](const KeypointDetector& d, const py::array& image) {
            const cv::Mat view = image_view(image);
            py::gil_scoped_release release;
            return d.detect(view);
          },
          py::arg("image"))
      .def(
          "refine",
          [](const KeypointDetector& d, const py::array& image, Keypoints& keypoints, const Eigen::VectorXi& indices) {
            const cv::Mat view = image_view(image);
            py::gil_scoped_release release;
            return d.refine(view, keypoints, indices);
          },
          py::arg("image"), py::arg("keypoints"), py::arg("indices"))
      .def(
          "working_resolution",
          [](const KeypointDetector& d, int width, int height) {
            const WorkingResolution w = d.working_resolution(width, height);
            return py::make_tuple(w.width, w.height);
          },
          py::arg("width"), py::arg("height"))
      .def_property_readonly("max_working_side", [](const KeypointDetector& d) { return d.options().max_working_side; })
      .def_property_readonly("working_side", [](const KeypointDetector& d) { return d.options().working_side; })
      .def_property_readonly("refine_positions", [](const KeypointDetector& d) { return d.options().refine_positions; })
      .def_property_readonly("detector", [](const KeypointDetector& d) { return d.options().detector; })
      .def_property_readonly("max_keypoints", [](const KeypointDetector& d) { return d.options().max_keypoints; })
      .def_property_readonly("blur_sigma", [](const KeypointDetector& d) { return d.options().blur_sigma; })
      .def_property_readonly("refine_angles", [](const KeypointDetector& d) { return d.options().refine_angles; });

  py::class_<CandidateFrames>(m, "CandidateFrames")
      .def_readonly("keypoint_index", &CandidateFrames::keypoint_index)
      .def_readonly("pixels", &CandidateFrames::pixels)
      .def_readonly("angles_deg", &CandidateFrames::angles_deg)
      .def_readonly("responses", &CandidateFrames::responses)
      .def_property_readonly("descriptors",
                             [](const CandidateFrames& c) {
                               py::list out;
                               for (const auto& d : c.descriptors) out.append(descriptors_to_numpy(d));
                               return out;
                             })
      .def_readonly("matches_per_image", &CandidateFrames::matches_per_image)
      .def_readonly("keypoints_per_image", &CandidateFrames::keypoints_per_image)
      .def_readonly("reference", &CandidateFrames::reference)
      .def_readonly("detector", &CandidateFrames::detector)
      .def_readonly("image_width", &CandidateFrames::image_width)
      .def_readonly("image_height", &CandidateFrames::image_height)
      .def_property_readonly("n_images", &CandidateFrames::n_images)
      .def_property_readonly("n_frames", &CandidateFrames::n_frames)
      .def("mean_responses", &CandidateFrames::mean_responses)
      .def("complete", &CandidateFrames::complete, py::arg("frame"));

  m.def(
      "find_candidate_frames",
      [](const std::vector<Keypoints>& keypoints, double ratio, bool mutual, bool cycle_check, int reference,
         bool use_flann, unsigned seed, int max_missing) {
        MatchOptions o;
        o.max_missing = max_missing;
        o.use_flann = use_flann;
        o.seed = seed;
        o.ratio = ratio;
        o.mutual = mutual;
        o.cycle_check = cycle_check;
        o.reference = reference;
        py::gil_scoped_release release;
        return find_candidate_frames(keypoints, o);
      },
      // MatchOptions' own defaults (matching.hpp), written once; genlfd.CandidateFrames reads MATCH_DEFAULTS.
      py::arg("keypoints"), py::arg("ratio") = kMatch.ratio, py::arg("mutual") = kMatch.mutual,
      py::arg("cycle_check") = kMatch.cycle_check, py::arg("reference") = kMatch.reference,
      py::arg("use_flann") = kMatch.use_flann, py::arg("seed") = kMatch.seed,
      py::arg("max_missing") = kMatch.max_missing);
  m.def(
      "working_resolution",
      [](int width, int height, int max_side, int target_side) {
        const WorkingResolution w = working_resolution(width, height, max_side, target_side);
        return py::make_tuple(w.width, w.height);
      },
      py::arg("width"), py::arg("height"), py::arg("max_side") = kMaxWorkingSide,
      py::arg("target_side") = kWorkingSide);
  m.def(
      "refine_candidate_frames",
      [](const CandidateFrames& frames, std::vector<Keypoints>& keypoints, const std::vector<py::array>& images,
         const KeypointDetector& detector) {
        std::vector<cv::Mat> views;
        for (size_t m = 0; m < images.size(); ++m) views.push_back(image_view(images[m], "image " + std::to_string(m)));
        CandidateFrames out = frames;
        int moved = 0;
        {
          py::gil_scoped_release release;
          moved = refine_candidate_frames(out, keypoints, views, detector);
        }
        return py::make_tuple(out, moved);
      },
      py::arg("frames"), py::arg("keypoints"), py::arg("images"), py::arg("detector"));
  m.def(
      "ratio_matches",
      [](const py::array& q, const py::array& t, double ratio) {
        return ratio_matches(descriptors_from_numpy(q), descriptors_from_numpy(t), ratio);
      },
      py::arg("query"), py::arg("train"), py::arg("ratio"));
}

}  // namespace genlfd::bindings
