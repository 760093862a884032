// Orientation-less frames by held-out likelihood across demonstrations (olf.hpp,
// identify_olf_likelihood): does a held-out demonstration's path, seen from the frame, sit where the
// other demonstrations put it in the frame's own axes, better than without its orientation?
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/olf.hpp"
#include "olf_predictive.hpp"

namespace genlfd {
using detail::loo_oriented;
using detail::loo_ring;
using detail::noise_scale;

std::vector<FrameEvidence> identify_olf_likelihood(const TPGMM& model, const std::vector<Demonstration>& demos,
                                                   const Eigen::MatrixXd& gamma, int windows) {
  if (!model.fitted()) throw NotFittedError("OLF likelihood criterion: the model is not fitted yet");
  const int M = static_cast<int>(demos.size()), P = model.n_frames(), K = model.n_components();
  if (M < 2) throw InvalidInput("OLF likelihood criterion: needs at least 2 demonstrations (one is held out), got " +
                                std::to_string(M));
  const DataLayout& layout = model.layout();
  validate_demonstrations(demos, layout, 1, false);
  const int T = demos[0].n_steps();
  for (int m = 0; m < M; ++m) {
    if (demos[m].n_steps() != T)
      throw InvalidInput("OLF likelihood criterion: demonstrations are compared at matched steps, so all need the "
                         "same number of steps; demonstration " + std::to_string(m) + " has " +
                         std::to_string(demos[m].n_steps()) + ", demonstration 0 has " + std::to_string(T));
    if (demos[m].n_frames() != P)
      throw InvalidInput("OLF likelihood criterion: demonstration " + std::to_string(m) + " has " +
                         std::to_string(demos[m].n_frames()) + " frames, the model " + std::to_string(P));
  }
  if (gamma.rows() != static_cast<Eigen::Index>(M) * T || gamma.cols() != K)
    throw InvalidInput("OLF likelihood criterion: responsibilities must be (" + std::to_string(M * T) + " x " +
                       std::to_string(K) + "), got (" + std::to_string(gamma.rows()) + " x " +
                       std::to_string(gamma.cols()) + ")");
  if (windows < 0 || windows > T || (windows & (windows - 1)) != 0)
    throw InvalidInput("OLF likelihood criterion: windows must be 0 (the fit's components) or a power of 2 up to "
                       "the number of steps (" + std::to_string(T) + "), got " + std::to_string(windows));
  std::vector<FrameEvidence> out(P);
  if (layout.n_spatial() != 2) {
    for (auto& f : out) {
      f.olf = false;
      f.gain.assign(K, 0.0);
      f.share.assign(K, 0.0);
    }
    return out;
  }
  const int ix = layout.spatial_indices()[0], iy = layout.spatial_indices()[1];

  // Per frame: the oriented model's and the best orientation-free model's summed log-likelihoods.
  Eigen::MatrixXd L_oriented(P, T), L_free(P, T);
  for (int p = 0; p < P; ++p) {
    std::vector<Eigen::Matrix2Xd> local(M), world(M);
    double a_min = 0.0, a_max = 0.0;
    const double a0 = std::atan2(demos[0].frames[p].A()(1, 0), demos[0].frames[p].A()(0, 0));
    for (int m = 0; m < M; ++m) {
      const Frame& f = demos[m].frames[p];
      const Eigen::Matrix2d A = f.A().topLeftCorner<2, 2>();
      const Eigen::Vector2d b = f.b().head<2>();
      Eigen::Matrix2Xd d(2, T);
      d.row(0) = demos[m].path.row(ix).array() - b(0);
      d.row(1) = demos[m].path.row(iy).array() - b(1);
      local[m] = A.partialPivLu().solve(d);
      world[m] = d / std::sqrt(std::abs(A.determinant()));
      const double a = detail::wrap_angle(std::atan2(A(1, 0), A(0, 0)) - a0);
      a_min = std::min(a_min, a);
      a_max = std::max(a_max, a);
    }
    FrameEvidence& ev = out[p];
    ev.rotates = a_max - a_min > 1e-9;
    ev.noise = noise_scale(local);
    const double floor2 = ev.noise * ev.noise;
    L_oriented.row(p) = loo_oriented(local, floor2).colwise().sum();
    L_free.row(p) = loo_ring(local, floor2).colwise().sum();
    // The orientation-free explanation is the better of the two models at each step (summed
    // over the held-out demonstrations first: one model per step, as for the oriented one).
    if (ev.rotates) L_free.row(p) = L_free.row(p).cwiseMax(loo_oriented(world, floor2).colwise().sum());
  }
  // w_p(t): softmax over frames of each frame's best model.
  const Eigen::MatrixXd best = L_oriented.cwiseMax(L_free);
  Eigen::MatrixXd w(P, T);
  for (int t = 0; t < T; ++t) {
    const double mx = best.col(t).maxCoeff();
    w.col(t) = (best.col(t).array() - mx).exp().matrix();
    w.col(t) /= w.col(t).sum();
  }
  // Windows: gbar_k(t), the responsibilities averaged over the demonstrations at matched t, or
  // the indicators of the dyadic windows.
  Eigen::MatrixXd gbar;
  if (windows == 0) {
    gbar = Eigen::MatrixXd::Zero(T, K);
    for (int m = 0; m < M; ++m) gbar += gamma.middleRows(static_cast<Eigen::Index>(m) * T, T);
    gbar /= M;
  } else {
    gbar = Eigen::MatrixXd::Zero(T, 2 * windows - 1);
    int col = 0;
    for (int n = 1; n <= windows; n *= 2)
      for (int j = 0; j < n; ++j, ++col)
        for (int t = j * T / n; t < (j + 1) * T / n; ++t) gbar(t, col) = 1.0;
  }
  const int W = static_cast<int>(gbar.cols());
  const double threshold = std::log(static_cast<double>(W));
  for (int p = 0; p < P; ++p) {
    FrameEvidence& ev = out[p];
    const Eigen::RowVectorXd g = (w.row(p).array() * (L_oriented.row(p) - L_free.row(p)).array()).matrix();
    ev.olf = true;
    ev.threshold = threshold;
    for (int k = 0; k < W; ++k) {
      const double mass = gbar.col(k).sum();
      const double share = mass > 0.0 ? w.row(p).dot(gbar.col(k)) / mass : 0.0;
      const double gain = g.dot(gbar.col(k));
      ev.gain.push_back(gain);
      ev.share.push_back(share);
      if (share >= 0.5 && gain > threshold) ev.olf = false;
    }
  }
  return out;
}

}  // namespace genlfd
