// Re-timings (genlfd/timing.hpp) as the submodule genlfd._genlfd.timing.
#include "genlfd/timing.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"

namespace genlfd::bindings {

void bind_timing(py::module_& m) {
  py::module_ s = m.def_submodule("timing", "When a path reaches each of its points (timing.hpp)");
  s.attr("TIMINGS") = py::make_tuple(to_string(Timing::AsRegressed), to_string(Timing::ConstantSpeed));
  s.def("retime_reshaped", &retime_reshaped, py::arg("before"), py::arg("after"), py::arg("t") = Eigen::VectorXd());
  s.def("retime_constant_speed", &retime_constant_speed, py::arg("path"), py::arg("t") = Eigen::VectorXd());
}

}  // namespace genlfd::bindings
