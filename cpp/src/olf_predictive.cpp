// Held-out predictive densities shared by the held-out OLF criteria (olf_predictive.hpp).
#include "olf_predictive.hpp"
#include "genlfd/pose.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace genlfd::detail {

namespace {
}  // namespace

// Held-out log-likelihood of every demonstration m at every step t (M x T) under a bivariate
// Student-t posterior predictive from the other n = M - 1 demonstrations at the same t:
// normal-inverse-Wishart prior with nu0 = 4 (d = 2), so the prior mean covariance is floor2 I;
// predictive dof nu = n + 3, scale (floor2 I + S) (n + 1) / (n nu), S the others' scatter.
Eigen::MatrixXd loo_oriented(const std::vector<Eigen::Matrix2Xd>& X, double floor2) {
  const int M = static_cast<int>(X.size());
  const Eigen::Index T = X[0].cols();
  const double n = M - 1.0, nu = n + 3.0;
  const double c0 = std::lgamma((nu + 2) / 2) - std::lgamma(nu / 2) - std::log(nu * kPi);
  Eigen::MatrixXd out(M, T);
  for (Eigen::Index t = 0; t < T; ++t) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d sq = Eigen::Matrix2d::Zero();
    for (int m = 0; m < M; ++m) {
      sum += X[m].col(t);
      sq += X[m].col(t) * X[m].col(t).transpose();
    }
    for (int m = 0; m < M; ++m) {
      const Eigen::Vector2d x = X[m].col(t);
      const Eigen::Vector2d mu = (sum - x) / n;
      const Eigen::Matrix2d S = (sq - x * x.transpose()) - n * mu * mu.transpose();
      const Eigen::Matrix2d scale = (floor2 * Eigen::Matrix2d::Identity() + S) * ((n + 1) / (n * nu));
      const Eigen::Vector2d e = x - mu;
      const double det = scale.determinant();
      const double q = e.dot(scale.inverse() * e);
      out(m, t) = c0 - 0.5 * std::log(det) - (nu + 2) / 2 * std::log1p(q / nu);
    }
  }
  return out;
}

// The ring: the radius predicted by a 1-D Student-t (normal-inverse-chi^2 prior, nu0 = 2, prior
// variance floor2; dof n + 2, scale^2 = (2 floor2 + sum (r - rbar)^2) / (n + 2) (1 + 1/n)), the angle
// uniform, so the planar density is f(r) / (2 pi r); below the noise radius the angle means nothing,
// so r is floored there.
Eigen::MatrixXd loo_ring(const std::vector<Eigen::Matrix2Xd>& X, double floor2) {
  const int M = static_cast<int>(X.size());
  const Eigen::Index T = X[0].cols();
  const double n = M - 1.0, nu = n + 2.0, rmin = std::sqrt(floor2);
  const double c0 = std::lgamma((nu + 1) / 2) - std::lgamma(nu / 2) - 0.5 * std::log(nu * kPi);
  Eigen::MatrixXd out(M, T);
  Eigen::VectorXd r(M);
  for (Eigen::Index t = 0; t < T; ++t) {
    for (int m = 0; m < M; ++m) r(m) = X[m].col(t).norm();
    const double sum = r.sum(), sq = r.squaredNorm();
    for (int m = 0; m < M; ++m) {
      const double mu = (sum - r(m)) / n;
      const double ss = (sq - r(m) * r(m)) - n * mu * mu;
      const double s2 = (2.0 * floor2 + std::max(ss, 0.0)) / nu * (1.0 + 1.0 / n);
      const double z = (r(m) - mu) * (r(m) - mu) / s2;
      out(m, t) = c0 - 0.5 * std::log(s2) - (nu + 1) / 2 * std::log1p(z / nu) -
                  std::log(2.0 * kPi * std::max(r(m), rmin));
    }
  }
  return out;
}

// Noise scale of local paths: the second differences of i.i.d. noise of standard deviation s have
// standard deviation sqrt(6) s; a median absolute deviation (x 1.4826) ignores the path's corners.
// Floored at 1e-3 of the paths' RMS radius so noise-free data keep a proper covariance.
double noise_scale(const std::vector<Eigen::Matrix2Xd>& X) {
  std::vector<double> e;
  double r2 = 0.0;
  Eigen::Index count = 0;
  for (const auto& x : X) {
    for (Eigen::Index t = 1; t + 1 < x.cols(); ++t) {
      const Eigen::Vector2d d = x.col(t + 1) - 2.0 * x.col(t) + x.col(t - 1);
      e.push_back(std::abs(d(0)));
      e.push_back(std::abs(d(1)));
    }
    r2 += x.colwise().squaredNorm().sum();
    count += x.cols();
  }
  double s = 0.0;
  if (!e.empty()) {
    const size_t h = e.size() / 2;
    std::nth_element(e.begin(), e.begin() + h, e.end());
    double med = e[h];
    if (e.size() % 2 == 0) med = 0.5 * (med + *std::max_element(e.begin(), e.begin() + h));
    s = 1.4826 * med / std::sqrt(6.0);
  }
  return std::max(s, 1e-3 * std::sqrt(r2 / static_cast<double>(count)));
}

double wrap_angle(double a) { return std::remainder(a, 2.0 * kPi); }


}  // namespace genlfd::detail
