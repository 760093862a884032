// The demonstrations' smoothness (genlfd/smoothness.hpp) as the submodule genlfd._genlfd.smoothness.
#include "genlfd/smoothness.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"

namespace genlfd::bindings {

void bind_smoothness(py::module_& m) {
  py::module_ s = m.def_submodule("smoothness", "How smoothly the demonstrations move, and the path it smooths (smoothness.hpp)");
  py::class_<Smoothness>(s, "Smoothness")
      .def(py::init([](double noise_sd, double acceleration_rate) { return Smoothness{noise_sd, acceleration_rate}; }),
           py::arg("noise_sd"), py::arg("acceleration_rate"))
      .def_readonly("noise_sd", &Smoothness::noise_sd)
      .def_readonly("acceleration_rate", &Smoothness::acceleration_rate)
      .def("__repr__", [](const Smoothness& x) {
        return "Smoothness(noise_sd=" + std::to_string(x.noise_sd) + ", acceleration_rate=" + std::to_string(x.acceleration_rate) + ")";
      });
  s.def("estimate_smoothness", &estimate_smoothness, py::arg("paths"));
  s.def("smooth_path", &smooth_path, py::arg("means"), py::arg("covariances"), py::arg("t"), py::arg("smoothness"));
}

}  // namespace genlfd::bindings
