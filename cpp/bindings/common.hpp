#pragma once
// Shared helpers of the binding layer. Each area binds itself from its own file through one
// bind_<area>(m) declared here and called from module.cpp; the conversions below live in
// convert.cpp so that every area checks arguments the same way and says so in the same words.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "genlfd/demonstration.hpp"
#include "genlfd/frame.hpp"

namespace genlfd::bindings {
namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_tpgmm(py::module_& m);          // layouts, frames, demonstrations, TP-GMM, GMR
void bind_relevance(py::module_& m);
void bind_metrics(py::module_& m);
void bind_keep_out(py::module_& m);
void bind_timing(py::module_& m);
void bind_smoothness(py::module_& m);
void bind_rings(py::module_& m);
void bind_camera(py::module_& m);
void bind_pose(py::module_& m);           // SE(2) poses
void bind_hands(py::module_& m);          // vision builds only (GENLFD_WITH_VISION)
void bind_keypoints(py::module_& m);      // vision builds only: keypoints + matching
void bind_frame_groups(py::module_& m);   // vision builds only: groups + localisation
void bind_task_model(py::module_& m);     // vision builds only: genlfd::TaskModel

// --- numpy <-> Eigen. A numpy C-order (T, D) array is an Eigen column-major (D x T) matrix in
// the same memory, so paths cross without reordering.
using CArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `obj` as a C-contiguous float64 array, or InvalidInput naming `name`.
CArray as_array(py::handle obj, const std::string& name);
/// "(3, 2)" for messages.
std::string shape_text(const CArray& a);
/// Throws InvalidInput "name: expected shape <expected>, got (..)" unless a.ndim() == dims.size()
/// and every non-negative entry of dims matches; NaN/inf are rejected unless allow_nonfinite.
void check_shape(const CArray& a, const std::string& name, const std::vector<py::ssize_t>& dims,
                 const std::string& expected, bool allow_nonfinite = false);
/// Copies doubles into a new array of the given shape.
py::array_t<double> to_array(const double* data, const std::vector<py::ssize_t>& shape);
/// (rows x cols) matrix from a C-order 2-D array (row-major reinterpretation).
Eigen::MatrixXd matrix_from_rows(const CArray& a);

// --- arguments shared by several areas.

/// A (T,) float array of query times with T >= 1, or InvalidInput naming `name`.
Eigen::RowVectorXd times_of(py::handle t, const std::string& name);
/// A sequence of genlfd.Frame, or InvalidInput naming `name` and the first bad entry.
std::vector<Frame> frames_of(py::handle obj, const std::string& name);
/// A sequence of genlfd.Demonstration, or InvalidInput naming `name` and the first bad entry.
std::vector<Demonstration> demos_of(py::handle obj, const std::string& name);
/// A random_state argument as a seed; negative values are refused rather than wrapped.
std::uint64_t seed_of(long long random_state);
/// (O x T) means and (O*O x T) covariance blocks -> numpy ((T, O), (T, O, O)); the blocks are
/// symmetric, so their column-major order is also numpy's row-major one.
py::tuple reproduction_tuple(const Eigen::MatrixXd& means, const Eigen::MatrixXd& covariances);

}  // namespace genlfd::bindings
