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

namespace genlfd {
namespace {

constexpr double kPi = 3.14159265358979323846;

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

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

}  // namespace

std::string to_string(OLFCriterion c) { return c == OLFCriterion::Likelihood ? "likelihood" : "thesis"; }

OLFCriterion olf_criterion_from_string(const std::string& s) {
  if (s == "thesis") return OLFCriterion::Thesis;
  if (s == "likelihood") return OLFCriterion::Likelihood;
  throw InvalidInput("OLF criterion must be \"thesis\" or \"likelihood\", got \"" + s + "\"");
}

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
      const double a = wrap(std::atan2(A(1, 0), A(0, 0)) - a0);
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
