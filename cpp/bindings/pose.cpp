// genlfd::Pose2 -> genlfd._genlfd.Pose2 (re-exported as genlfd.Pose2).
#include <pybind11/eigen.h>
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "genlfd/pose.hpp"

namespace genlfd::bindings {

void bind_pose(py::module_& m) {
  py::class_<Pose2>(m, "Pose2", "A rigid motion of the work plane (x, y metres, theta radians); a * b composes.")
      .def(py::init<double, double, double>(), py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("theta") = 0.0)
      .def_property_readonly("x", &Pose2::x)
      .def_property_readonly("y", &Pose2::y)
      .def_property_readonly("theta", &Pose2::theta)
      .def_property_readonly("translation", &Pose2::translation)
      .def_property_readonly("rotation", &Pose2::rotation)
      .def("vector", &Pose2::vector, "(x, y, theta) with theta in (-pi, pi].")
      .def("inverse", &Pose2::inverse)
      .def("transform", &Pose2::transform, py::arg("points"), "Points (n, 2) given in this frame, in the world.")
      .def(py::self * py::self)
      .def("__mul__", [](const Pose2& a, const Eigen::Vector2d& p) { return Eigen::Vector2d(a * p); }, py::arg("point"))
      .def("__repr__", [](const Pose2& p) {
        return "Pose2(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.theta()) + ")";
      });
  m.def("wrap_angle", &wrap_angle, py::arg("angle"), "The angle in (-pi, pi].");
}

}  // namespace genlfd::bindings
