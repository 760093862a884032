#include "genlfd/olf.hpp"
#include "genlfd/pose.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {

void OLFOptions::validate() const {
  if (!std::isfinite(eigen_ratio) || eigen_ratio < 1.0)
    throw InvalidInput("OLF identifier: eigen_ratio must be a finite number >= 1, got " + std::to_string(eigen_ratio));
  if (!std::isfinite(angle) || angle < 0.0 || angle > kPi / 2)
    throw InvalidInput("OLF identifier: angle must be in [0, pi/2] radians, got " + std::to_string(angle));
  if (!std::isfinite(coverage) || coverage < 0.0 || coverage > 1.0)
    throw InvalidInput("OLF identifier: coverage must be in [0, 1], got " + std::to_string(coverage));
}

std::vector<FrameDiagnostics> identify_olf(const TPGMM& model, const Eigen::MatrixXd& gamma,
                                           const std::vector<int>& demo_lengths, const OLFOptions& options) {
  options.validate();
  if (!model.fitted()) throw NotFittedError("OLF identifier: the model is not fitted yet");
  const int P = model.n_frames(), K = model.n_components(), D = model.n_dims();
  if (demo_lengths.empty()) throw InvalidInput("OLF identifier: demo_lengths is empty");
  Eigen::Index N = 0;
  for (int n : demo_lengths) {
    if (n < 1) throw InvalidInput("OLF identifier: every demonstration needs at least one point");
    N += n;
  }
  if (gamma.rows() != N || gamma.cols() != K)
    throw InvalidInput("OLF identifier: responsibilities must be (" + std::to_string(N) + " x " + std::to_string(K) +
                       "), got (" + std::to_string(gamma.rows()) + " x " + std::to_string(gamma.cols()) + ")");
  const int M = static_cast<int>(demo_lengths.size());

  // Criterion 1 is shared by every frame (responsibilities are shared).
  Eigen::MatrixXd per_demo(M, K);
  Eigen::Index start = 0;
  for (int m = 0; m < M; ++m) {
    per_demo.row(m) = gamma.middleRows(start, demo_lengths[m]).colwise().sum();
    start += demo_lengths[m];
  }
  const Eigen::RowVectorXd share = options.coverage * gamma.colwise().sum() / M;
  std::vector<bool> covers(K);
  for (int k = 0; k < K; ++k) covers[k] = (per_demo.col(k).array() >= share(k)).all();

  const DataLayout& layout = model.layout();
  std::vector<FrameDiagnostics> out(P);
  if (layout.n_spatial() != 2) {
    for (auto& f : out) {
      f.olf = false;
      f.components.assign(K, ComponentDiagnostics{});
    }
    return out;
  }
  const int ix = layout.spatial_indices()[0], iy = layout.spatial_indices()[1], it = layout.time_index();
  for (int p = 0; p < P; ++p) {
    FrameDiagnostics& f = out[p];
    f.olf = true;
    f.components.resize(K);
    for (int k = 0; k < K; ++k) {
      const auto S = model.covariances().middleCols((p * K + k) * D, D);
      Eigen::Matrix2d xy;
      xy << S(ix, ix), S(ix, iy), S(iy, ix), S(iy, iy);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(xy);
      const double e2 = es.eigenvalues()(0), e1 = es.eigenvalues()(1);
      const Eigen::Vector2d v1 = es.eigenvectors().col(1);
      const Eigen::Vector2d ct(S(ix, it), S(iy, it));
      ComponentDiagnostics& c = f.components[k];
      c.eigen_ratio = e2 > 0 ? e1 / e2 : std::numeric_limits<double>::infinity();
      // "Zero" C_t relative to the scale of the block: below it the direction is noise.
      const double scale = std::sqrt(std::max(S(it, it), 0.0) * std::max(e1, 0.0));
      const double n = ct.norm();
      if (!(n > 1e-12 * scale) || n == 0.0) {
        c.angle = std::numeric_limits<double>::quiet_NaN();
        c.aligned = false;
      } else {
        c.angle = std::acos(std::min(1.0, std::abs(v1.dot(ct)) / n));
        c.aligned = c.angle <= options.angle;
      }
      c.covers_all = covers[k];
      c.narrow = c.eigen_ratio > options.eigen_ratio;
      if (c.oriented()) f.olf = false;
    }
  }
  return out;
}

std::vector<bool> olf_flags(const std::vector<FrameDiagnostics>& diagnostics, const std::map<int, bool>& overrides) {
  std::vector<bool> flags(diagnostics.size());
  for (std::size_t p = 0; p < diagnostics.size(); ++p) flags[p] = diagnostics[p].olf;
  for (const auto& [p, flag] : overrides) {
    if (p < 0 || p >= static_cast<int>(flags.size()))
      throw InvalidInput("OLF override names frame " + std::to_string(p) + " but the model has " +
                         std::to_string(flags.size()) + " frames (indices 0.." + std::to_string(flags.size() - 1) + ")");
    flags[p] = flag;
  }
  return flags;
}

std::string to_string(OLFCriterion c) {
  switch (c) {
    case OLFCriterion::Likelihood: return "likelihood";
    case OLFCriterion::Turns: return "turns";
    default: return "thesis";
  }
}

OLFCriterion olf_criterion_from_string(const std::string& s) {
  if (s == "thesis") return OLFCriterion::Thesis;
  if (s == "likelihood") return OLFCriterion::Likelihood;
  if (s == "turns") return OLFCriterion::Turns;
  throw InvalidInput("OLF criterion must be \"thesis\", \"likelihood\" or \"turns\", got \"" + s + "\"");
}

}  // namespace genlfd
