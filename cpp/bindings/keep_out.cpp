// Keep-outs (genlfd/keep_out.hpp) as the submodule genlfd._genlfd.keep_out.
#include "genlfd/keep_out.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>

#include "common.hpp"

namespace genlfd::bindings {

void bind_keep_out(py::module_& m) {
  py::module_ s = m.def_submodule("keep_out", "Circles fixed to an object that paths keep out of (keep_out.hpp)");
  py::class_<KeepOut>(s, "KeepOut")
      .def(py::init([](const Eigen::Vector2d& centre, double radius, double top, const Eigen::Vector2d& side) {
             return KeepOut{centre, radius, top, side};
           }),
           py::arg("centre"), py::arg("radius"), py::arg("top") = INFINITY, py::arg("side") = Eigen::Vector2d::Zero())
      .def_readonly("side", &KeepOut::side)
      .def_readonly("centre", &KeepOut::centre)
      .def_readonly("radius", &KeepOut::radius)
      .def_readonly("top", &KeepOut::top)
      .def("world_centre", &KeepOut::world_centre, py::arg("lead"));
  py::class_<KeepOutEvidence>(s, "KeepOutEvidence")
      .def_readonly("radius", &KeepOutEvidence::radius)
      .def_readonly("clearance", &KeepOutEvidence::clearance)
      .def_readonly("side", &KeepOutEvidence::side)
      .def_readonly("demo_approach", &KeepOutEvidence::demo_approach)
      .def_readonly("held_out_approach", &KeepOutEvidence::held_out_approach)
      .def_readonly("error_without", &KeepOutEvidence::error_without)
      .def_readonly("error_with", &KeepOutEvidence::error_with)
      .def_readonly("mean_without", &KeepOutEvidence::mean_without)
      .def_readonly("mean_with", &KeepOutEvidence::mean_with)
      .def_readonly("standard_error", &KeepOutEvidence::standard_error)
      .def_readonly("extent", &KeepOutEvidence::extent)
      .def_readonly("top", &KeepOutEvidence::top)
      .def_readonly("pass_height", &KeepOutEvidence::pass_height)
      .def_property_readonly("in_the_way", [](const KeepOutEvidence& e) {
        return std::vector<bool>(e.in_the_way.begin(), e.in_the_way.end());
      })
      .def_readonly("kept", &KeepOutEvidence::kept);
  s.def("closest_approach", &closest_approach, py::arg("xyz"), py::arg("centre"), py::arg("top") = INFINITY);
  s.def("keep_out", [](const Eigen::MatrixXd& xyz, const Eigen::Vector2d& centre, double radius, double top,
                       const Eigen::Vector2d& side) {
        Eigen::MatrixXd out = xyz;
        const int moved = genlfd::keep_out(out, centre, radius, top, side);
        return py::make_tuple(out, moved);
      }, py::arg("xyz"), py::arg("centre"), py::arg("radius"), py::arg("top") = INFINITY,
      py::arg("side") = Eigen::Vector2d::Zero(),
      "A copy of xyz (T, 3) pushed out of the keep-out, and the number of samples moved.");
  s.def("straighten_detour", [](const Eigen::MatrixXd& xyz, const Eigen::Vector2d& centre, double radius,
                                double top) {
        Eigen::MatrixXd out = xyz;
        const int moved = genlfd::straighten_detour(out, centre, radius, top);
        return py::make_tuple(out, moved);
      }, py::arg("xyz"), py::arg("centre"), py::arg("radius"), py::arg("top") = INFINITY,
      "A copy of xyz (T, 3) with its detour round centre straightened, and the number of samples moved.");
  s.def("judge_keep_out", &judge_keep_out, py::arg("demos"), py::arg("held_out"), py::arg("centres"),
        py::arg("top") = INFINITY, py::arg("extent") = 0.0);
  s.def("clearance_like", &clearance_like, py::arg("candidate"), py::arg("obstacle"));
}

}  // namespace genlfd::bindings
