// The extension module genlfd._genlfd: a thin layer that converts types and maps errors. The
// Python names mirror the C++ names.
#include "common.hpp"

PYBIND11_MODULE(_genlfd, m) {
  m.doc() = "genlfd C++ core (TP-GMM, TP-GMR, rings, metrics, image task parameters)";
  genlfd::bindings::bind_errors(m);
  genlfd::bindings::bind_metrics(m);
  genlfd::bindings::bind_keep_out(m);
  genlfd::bindings::bind_timing(m);
  genlfd::bindings::bind_smoothness(m);
  genlfd::bindings::bind_tpgmm(m);
  genlfd::bindings::bind_camera(m);
  genlfd::bindings::bind_pose(m);
  genlfd::bindings::bind_relevance(m);
  genlfd::bindings::bind_rings(m);  // before the task model, which returns ring models
#ifdef GENLFD_WITH_VISION
  genlfd::bindings::bind_hands(m);
  genlfd::bindings::bind_keypoints(m);
  genlfd::bindings::bind_frame_groups(m);
  genlfd::bindings::bind_task_model(m);
#endif
}
