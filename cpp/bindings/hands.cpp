// Hand detection: type conversion only (genlfd/hands.hpp). Python face: genlfd.hands.
#include "genlfd/hands.hpp"

#include <array>
#include <pybind11/stl.h>

#include "common.hpp"
#include "cv_numpy.hpp"

namespace genlfd::bindings {

void bind_hands(py::module_& m) {
  py::class_<HandDetection>(m, "HandDetection", "A detected hand: box (x, y, w, h) in 0-based pixels.")
      .def_property_readonly("box", [](const HandDetection& d) {
        return py::make_tuple(d.box.x, d.box.y, d.box.width, d.box.height);
      })
      .def_property_readonly("centre", [](const HandDetection& d) {
        const cv::Point2d c = d.centre();
        return py::make_tuple(c.x, c.y);
      })
      .def_property_readonly("centroid", [](const HandDetection& d) { return py::make_tuple(d.centroid.x, d.centroid.y); })
      .def_readonly("confidence", &HandDetection::confidence)
      .def_readonly("area", &HandDetection::area)
      .def_readonly("axis_angle_deg", &HandDetection::axis_angle_deg)
      .def("__repr__", [](const HandDetection& d) {
        return "HandDetection(box=(" + std::to_string(d.box.x) + ", " + std::to_string(d.box.y) + ", " +
               std::to_string(d.box.width) + ", " + std::to_string(d.box.height) +
               "), confidence=" + std::to_string(d.confidence) + ")";
      });

  py::class_<SkinHandParams>(m, "SkinHandParams", "Thresholds of SkinHandDetector (see genlfd/hands.hpp).")
      .def(py::init<>())
      .def_readwrite("grey_world", &SkinHandParams::grey_world)
      .def_property(
          "table_bgr", [](const SkinHandParams& p) { return py::make_tuple(p.table_bgr[0], p.table_bgr[1], p.table_bgr[2]); },
          [](SkinHandParams& p, const std::array<double, 3>& v) { p.table_bgr = cv::Scalar(v[0], v[1], v[2]); })
      .def_readwrite("y_min", &SkinHandParams::y_min)
      .def_readwrite("cr_min", &SkinHandParams::cr_min)
      .def_readwrite("cr_max", &SkinHandParams::cr_max)
      .def_readwrite("cb_min", &SkinHandParams::cb_min)
      .def_readwrite("cb_max", &SkinHandParams::cb_max)
      .def_readwrite("open_kernel", &SkinHandParams::open_kernel)
      .def_readwrite("close_kernel", &SkinHandParams::close_kernel)
      .def_readwrite("min_area", &SkinHandParams::min_area)
      .def_readwrite("min_defect_depth", &SkinHandParams::min_defect_depth)
      .def_readwrite("max_working_pixels", &SkinHandParams::max_working_pixels);

  py::class_<SkinHandDetector>(m, "SkinHandDetector", "Skin-colour hand detector without learned weights.")
      .def(py::init<const SkinHandParams&>(), py::arg_v("params", SkinHandParams(), "SkinHandParams()"))
      .def_property_readonly("params", &SkinHandDetector::params)
      .def(
          "detect",
          [](const SkinHandDetector& d, const py::array& image) {
            const cv::Mat view = bgr_image_view(image);
            py::gil_scoped_release release;
            return d.detect(view);
          },
          py::arg("image"))
      .def(
          "skin_mask",
          [](const SkinHandDetector& d, const py::array& image) {
            cv::Mat mask;
            {
              const cv::Mat view = bgr_image_view(image);
              py::gil_scoped_release release;
              mask = d.skin_mask(view);
            }
            return to_numpy_u8(mask);
          },
          py::arg("image"));
}

}  // namespace genlfd::bindings
