#include "genlfd/smoothness.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {
namespace {

using Sparse = Eigen::SparseMatrix<double>;

// The second divided differences of a path sampled at @p t: row i - 1 gives a_i (file comment of
// smoothness.hpp) from samples i - 1, i, i + 1. @p hbar receives each row's mean time step.
Sparse second_differences(const Eigen::Ref<const Eigen::VectorXd>& t, Eigen::VectorXd& hbar) {
  const Eigen::Index T = t.size();
  Sparse d(T - 2, T);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(3 * (T - 2)));
  hbar.resize(T - 2);
  for (Eigen::Index i = 1; i + 1 < T; ++i) {
    const double h0 = t(i) - t(i - 1), h1 = t(i + 1) - t(i), s = 2.0 / (h0 + h1);
    hbar(i - 1) = (h0 + h1) / 2;
    entries.emplace_back(i - 1, i - 1, s / h0);
    entries.emplace_back(i - 1, i, -s * (1 / h0 + 1 / h1));
    entries.emplace_back(i - 1, i + 1, s / h1);
  }
  d.setFromTriplets(entries.begin(), entries.end());
  return d;
}

void check_times(const Eigen::Ref<const Eigen::VectorXd>& t, const std::string& what) {
  if (!t.allFinite()) throw InvalidInput(what + ": the times must be finite");
  for (Eigen::Index i = 0; i + 1 < t.size(); ++i)
    if (!(t(i + 1) > t(i))) throw InvalidInput(what + ": the times must ascend (sample " + std::to_string(i + 1) + ")");
}

// The paths sampled at one time grid: their second differences z (T-2, one column per moving
// coordinate of each path) are N(0, sigma^2 (rho Lambda + D D^T)) per column, Lambda =
// diag(1 / hbar). Demonstrations usually share their grid, so one factorisation serves them all.
struct Series {
  Eigen::VectorXd t;
  Sparse ddt;                // D D^T
  Eigen::VectorXd inv_hbar;  // diag(Lambda)
  Eigen::MatrixXd z;
};

}  // namespace

std::optional<Smoothness> estimate_smoothness(const std::vector<Eigen::MatrixXd>& paths) {
  std::vector<Series> series;
  Eigen::Index cols = -1;
  double step = 0, steps = 0, scale = 0, z_max = 0;
  for (size_t m = 0; m < paths.size(); ++m) {
    const Eigen::MatrixXd& p = paths[m];
    const std::string what = "path " + std::to_string(m);
    if (p.cols() < 2) throw InvalidInput(what + " has " + std::to_string(p.cols()) + " columns; expected time, then at least one coordinate");
    if (cols >= 0 && p.cols() != cols)
      throw InvalidInput(what + " has " + std::to_string(p.cols()) + " columns where path 0 has " + std::to_string(cols));
    cols = p.cols();
    if (!p.allFinite()) throw InvalidInput(what + " has a value that is not finite");
    check_times(p.col(0), what);
    if (p.rows() < 3) continue;
    // A coordinate that never moves tells nothing of the noise or the motion (a photo's z that was
    // not recorded, an axis held still): its zero differences would shrink both estimates.
    std::vector<Eigen::Index> moving;
    for (Eigen::Index j = 1; j < p.cols(); ++j)
      if (!(p.col(j).array() == p(0, j)).all()) moving.push_back(j);
    if (moving.empty()) continue;
    auto same = std::find_if(series.begin(), series.end(), [&](const Series& s) { return s.t.size() == p.rows() && s.t == p.col(0); });
    if (same == series.end()) {
      Series s;
      s.t = p.col(0);
      series.push_back(std::move(s));
      same = series.end() - 1;
    }
    Eigen::VectorXd hbar;
    const Sparse d = second_differences(p.col(0), hbar);
    if (same->ddt.size() == 0) same->ddt = d * Sparse(d.transpose()), same->inv_hbar = hbar.cwiseInverse();
    const Eigen::MatrixXd z = d * p(Eigen::all, moving);
    Eigen::MatrixXd joined(z.rows(), same->z.cols() + z.cols());
    joined << same->z, z;
    same->z = std::move(joined);
    step += hbar.sum() * static_cast<double>(moving.size());
    steps += static_cast<double>(hbar.size() * moving.size());
    scale = std::max(scale, p(Eigen::all, moving).cwiseAbs().maxCoeff());
    z_max = std::max(z_max, (z.array().colwise() * hbar.array().square()).abs().maxCoeff());
  }
  // A line in t (up to rounding) has no acceleration to learn.
  if (series.empty() || z_max <= 1e-12 * std::max(scale, 1e-300)) return std::nullopt;
  const double h = step / steps;
  const double n = [&] {
    double c = 0;
    for (const Series& s : series) c += static_cast<double>(s.z.size());
    return c;
  }();
  // -2 log restricted likelihood (up to a constant) at rho = 10^u / h^3, sigma^2 profiled out.
  double quad_at = 0;
  const auto cost = [&](double u) {
    const double rho = std::pow(10.0, u) / (h * h * h);
    double logdet = 0, quad = 0;
    for (const Series& s : series) {
      Sparse c = s.ddt;
      for (Eigen::Index i = 0; i < c.rows(); ++i) c.coeffRef(i, i) += rho * s.inv_hbar(i);
      Eigen::SimplicialLDLT<Sparse, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt(c);  // banded: no fill
      if (ldlt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
      logdet += static_cast<double>(s.z.cols()) * ldlt.vectorD().array().log().sum();
      quad += (s.z.array() * ldlt.solve(s.z).array()).sum();
    }
    quad_at = quad;
    return logdet + n * std::log(quad / n);
  };
  // The ratio of the acceleration's variance per step to the noise's spans many decades: a coarse
  // grid first (the cost has one valley in the cases measured), then golden-section within it.
  constexpr double lo = -12, hi = 12, grid = 0.25;
  double best_u = lo, best = std::numeric_limits<double>::infinity();
  for (double u = lo; u <= hi + 1e-9; u += grid) {
    const double c = cost(u);
    if (c < best) best = c, best_u = u;
  }
  if (best_u <= lo + 1e-9) return std::nullopt;
  double a = best_u - grid, b = std::min(hi, best_u + grid);
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = cost(x1), f2 = cost(x2);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = cost(x1);
    else a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = cost(x2);
  }
  const double u = std::min(f1, f2) < best ? (f1 < f2 ? x1 : x2) : best_u;
  cost(u);  // leaves quad_at at u
  const double rho = std::pow(10.0, u) / (h * h * h);
  const double sigma2 = quad_at / n;
  return Smoothness{std::sqrt(sigma2), rho * sigma2};
}

Eigen::MatrixXd smooth_path(const Eigen::Ref<const Eigen::MatrixXd>& means,
                            const Eigen::Ref<const Eigen::MatrixXd>& covariances,
                            const Eigen::Ref<const Eigen::VectorXd>& t, const Smoothness& smoothness) {
  const Eigen::Index D = means.rows(), T = means.cols();
  if (covariances.rows() != D * D || covariances.cols() != T || t.size() != T)
    throw InvalidInput("smooth_path: means are " + std::to_string(D) + " x " + std::to_string(T) + ", covariances " +
                       std::to_string(covariances.rows()) + " x " + std::to_string(covariances.cols()) + " and times " +
                       std::to_string(t.size()) + "; expected D x T, D*D x T and T");
  if (!means.allFinite() || !covariances.allFinite()) throw InvalidInput("smooth_path: a mean or covariance is not finite");
  if (!(smoothness.acceleration_rate > 0) || !std::isfinite(smoothness.acceleration_rate))
    throw InvalidInput("smooth_path: the acceleration rate must be positive and finite, got " +
                       std::to_string(smoothness.acceleration_rate));
  check_times(t, "smooth_path");
  if (T < 3) return means;
  // Solved for the correction to the means, x = m + delta: (P + R) delta = -R m, with P the
  // per-step precisions and R the prior's. Its rounding then scales with the correction, not with
  // the path (a path that is already a line in t comes back exactly).
  std::vector<Eigen::Triplet<double>> precisions, prior;
  precisions.reserve(static_cast<size_t>(T * D * D));
  prior.reserve(static_cast<size_t>(9 * (T - 2) * D));
  for (Eigen::Index i = 0; i < T; ++i) {
    // The precision of a covariance that has collapsed (a ring at its frame) stays finite.
    const Eigen::MatrixXd cov = Eigen::Map<const Eigen::MatrixXd>(covariances.col(i).data(), D, D);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig((cov + cov.transpose()) / 2);
    const Eigen::VectorXd inv = eig.eigenvalues().cwiseMax(1e-12).cwiseInverse();
    const Eigen::MatrixXd precision = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    for (Eigen::Index a = 0; a < D; ++a)
      for (Eigen::Index b = 0; b < D; ++b) precisions.emplace_back(i * D + a, i * D + b, precision(a, b));
  }
  Eigen::VectorXd hbar;
  const Sparse rows = Sparse(second_differences(t, hbar).transpose());  // column r: a_{r+1}'s coefficients
  for (Eigen::Index r = 0; r < rows.outerSize(); ++r) {
    const double w = hbar(r) / smoothness.acceleration_rate;
    for (Sparse::InnerIterator j(rows, r); j; ++j)
      for (Sparse::InnerIterator k(rows, r); k; ++k)
        for (Eigen::Index a = 0; a < D; ++a) prior.emplace_back(j.index() * D + a, k.index() * D + a, w * j.value() * k.value());
  }
  Sparse p(D * T, D * T), q(D * T, D * T);
  p.setFromTriplets(precisions.begin(), precisions.end());
  q.setFromTriplets(prior.begin(), prior.end());
  const Eigen::VectorXd m = Eigen::MatrixXd(means).reshaped();  // step after step
  Eigen::SimplicialLDLT<Sparse, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt(p + q);
  if (ldlt.info() != Eigen::Success) throw InvalidInput("smooth_path: the path's system is not positive definite");
  const Eigen::VectorXd x = m - ldlt.solve(q * m);
  return Eigen::Map<const Eigen::MatrixXd>(x.data(), D, T);
}

}  // namespace genlfd
