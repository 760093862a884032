#include "genlfd/ring_direction.hpp"

#include <unsupported/Eigen/SpecialFunctions>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {

std::string to_string(DirectionEstimate e) {
  return e == DirectionEstimate::Demonstrated ? "demonstrated" : "chance-corrected";
}

DirectionEstimate direction_estimate_from_string(const std::string& s) {
  if (s == "demonstrated") return DirectionEstimate::Demonstrated;
  if (s == "chance-corrected") return DirectionEstimate::ChanceCorrected;
  throw InvalidInput("direction_estimate must be 'demonstrated' or 'chance-corrected', got '" + s + "'");
}

namespace {

constexpr int kCorrectionGrid = 256;  // table intervals over R in [0, 1]

// chance_corrected_length on R = i / kCorrectionGrid. The posterior integrals run over rho with
// kappa on a geometric grid up to 1e6: the likelihood of M directions of mean length R peaks near
// kappa = (M - 1) / (2 M (1 - R)), below 128 at the last grid point below R = 1 for any M.
std::vector<double> correction_table(int M) {
  std::vector<double> kappa{0.0};
  for (int i = 0; i < 400; ++i) kappa.push_back(1e-3 * std::pow(1e9, i / 399.0));
  const std::size_t n = kappa.size();
  std::vector<double> rho(n), log_i0(n);  // A(kappa) and log(I0(kappa)) - kappa
  for (std::size_t i = 0; i < n; ++i) {
    const double i0 = Eigen::numext::bessel_i0e(kappa[i]);
    rho[i] = Eigen::numext::bessel_i1e(kappa[i]) / i0;
    log_i0[i] = std::log(i0);
  }
  std::vector<double> table(kCorrectionGrid + 1), l(n), g(n);
  table[0] = 0.0;
  table[kCorrectionGrid] = 1.0;
  for (int j = 1; j < kCorrectionGrid; ++j) {
    const double R = M * static_cast<double>(j) / kCorrectionGrid;
    double lmax = 0.0;  // kappa = 0 has log-likelihood ratio 0
    for (std::size_t i = 0; i < n; ++i) {
      const double x = kappa[i] * R;
      const double i0x = Eigen::numext::bessel_i0e(x);
      // log of the likelihood ratio against no preferred side, mu integrated out:
      // I0(kappa R) / I0(kappa)^M, in exponentially scaled Bessel functions.
      l[i] = std::log(i0x) + x - M * (log_i0[i] + kappa[i]);
      g[i] = rho[i] * Eigen::numext::bessel_i1e(x) / i0x;  // E[rho mu . mu_hat | kappa, data]
      lmax = std::max(lmax, l[i]);
    }
    double z = 0.0, m = 0.0;  // trapezoid over rho (uniform prior density 1)
    for (std::size_t i = 1; i < n; ++i) {
      const double d = rho[i] - rho[i - 1], a = std::exp(l[i] - lmax), b = std::exp(l[i - 1] - lmax);
      z += 0.5 * d * (a + b);
      m += 0.5 * d * (a * g[i] + b * g[i - 1]);
    }
    // Bayes factor of "some side" against "none" is z e^lmax; the prior odds are 1.
    const double p_side = 1.0 / (1.0 + std::exp(-(std::log(z) + lmax)));
    table[j] = p_side * m / z;
  }
  return table;
}

}  // namespace

double chance_corrected_length(double mean_length, int n_demonstrations) {
  if (n_demonstrations < 2)
    throw InvalidInput("chance-corrected direction: needs at least 2 demonstrations, got " +
                       std::to_string(n_demonstrations));
  if (!(mean_length >= 0.0 && mean_length <= 1.0))
    throw InvalidInput("chance-corrected direction: a mean of unit directions has length in [0, 1], got " +
                       std::to_string(mean_length));
  static std::mutex mutex;
  static std::map<int, std::vector<double>> tables;  // never erased: references stay valid
  const std::vector<double>* table;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = tables.find(n_demonstrations);
    if (it == tables.end()) it = tables.emplace(n_demonstrations, correction_table(n_demonstrations)).first;
    table = &it->second;
  }
  const double x = mean_length * kCorrectionGrid;
  const int i = std::min(static_cast<int>(x), kCorrectionGrid - 1);
  return (*table)[i] + (x - i) * ((*table)[i + 1] - (*table)[i]);
}

DirectionStep chance_corrected(const DirectionStep& step, int n_demonstrations) {
  DirectionStep out = step;
  const double len = std::min(step.direction.norm(), 1.0);  // step() clips it; rounding aside
  // At most len, so the kept second moment leaves a positive semi-definite covariance.
  const double corrected = std::min(chance_corrected_length(len, n_demonstrations), len);
  if (len > 0.0) out.direction *= corrected / len;
  out.direction_cov += step.direction * step.direction.transpose() - out.direction * out.direction.transpose();
  return out;
}

DirectionModel::DirectionModel(GMM gmm) : gmm_(std::move(gmm)) {
  if (gmm_.means.rows() != 4)
    throw InvalidInput("direction model: the GMM must be on (t, r, c, s), 4 dimensions, got " +
                       std::to_string(gmm_.means.rows()));
  gmm_.view().validate("direction model");
  for (Eigen::Index k = 0; k < gmm_.means.cols(); ++k) {
    const double r = gmm_.means(1, k);
    if (!std::isfinite(r) || r < 0)
      throw InvalidInput("direction model: component " + std::to_string(k) + " has mean radius " + std::to_string(r) +
                         "; radii must be finite and >= 0");
  }
  conditioner_ = GMRConditioner(gmm_.view(), 0);
}

Eigen::Matrix4Xd DirectionModel::direction_data(const std::vector<Demonstration>& demos, const DataLayout& layout,
                                                int frame, int reference) {
  if (layout.n_spatial() != 2)
    throw InvalidInput("direction model: rings need a 2-D spatial block (x, y), the layout has " +
                       std::to_string(layout.n_spatial()) + " spatial dims");
  validate_demonstrations(demos, layout, 1, false);
  const int P = demos[0].n_frames();
  for (int f : {frame, reference})
    if (f < 0 || f >= P)
      throw InvalidInput("direction model: frame " + std::to_string(f) + " does not exist (the demonstrations have " +
                         std::to_string(P) + " frames)");
  if (frame == reference) throw InvalidInput("direction model: the reference frame must differ from the frame");
  const std::vector<Eigen::MatrixXd> local = local_data(demos, layout);
  const Eigen::MatrixXd& X = local[frame];
  const int ix = layout.spatial_indices()[0], iy = layout.spatial_indices()[1];
  Eigen::Matrix4Xd out(4, X.cols());
  Eigen::Index col = 0;
  for (std::size_t m = 0; m < demos.size(); ++m) {
    const Demonstration& d = demos[m];
    const Eigen::Vector2d bp = d.frames[frame].b().head<2>();
    const Eigen::Vector2d w = d.frames[reference].b().head<2>() - bp;
    const double len = w.norm();
    if (!(len >= kDirectionMinDistance))
      throw InvalidInput("direction model: in demonstration " + std::to_string(m) + " frames " + std::to_string(frame) +
                         " and " + std::to_string(reference) + " share their origin, so there is no direction between them");
    const Eigen::Vector2d u = w / len, v(-u.y(), u.x());
    for (int t = 0; t < d.n_steps(); ++t, ++col) {
      const Eigen::Vector2d x(d.path(ix, t) - bp.x(), d.path(iy, t) - bp.y());
      const double n = x.norm();
      out(0, col) = X(layout.time_index(), col);
      out(1, col) = std::hypot(X(ix, col), X(iy, col));
      // A point on the origin has no direction; (0, 0) is what a uniform direction averages to.
      out(2, col) = n > 0 ? x.dot(u) / n : 0.0;
      out(3, col) = n > 0 ? x.dot(v) / n : 0.0;
    }
  }
  return out;
}

DirectionModel DirectionModel::fit(const std::vector<Demonstration>& demos, const DataLayout& layout, int frame,
                                   int reference, const TPGMMOptions& options) {
  const Eigen::Matrix4Xd data = direction_data(demos, layout, frame, reference);
  // (t, r, c, s) seen through one identity frame on r, c and s pass through: a one-frame TP-GMM
  // is a GMM.
  const DataLayout dl({"t", "r", "c", "s"}, "t", {"r"});
  const Frame identity(Eigen::MatrixXd::Identity(1, 1), Eigen::VectorXd::Zero(1), "direction identity");
  std::vector<Demonstration> dd;
  dd.reserve(demos.size());
  Eigen::Index start = 0;
  for (const Demonstration& d : demos) {
    dd.emplace_back(Eigen::MatrixXd(data.middleCols(start, d.n_steps())), std::vector<Frame>{identity});
    start += d.n_steps();
  }
  TPGMM g(options);
  g.fit(dd, dl);
  GMM gmm{g.priors(), g.means(), g.covariances()};
  gmm.means.row(1) = gmm.means.row(1).cwiseMax(0.0);  // EM rounding on non-negative radii
  return DirectionModel(std::move(gmm));
}

void DirectionModel::predict(const Eigen::Ref<const Eigen::RowVectorXd>& t, Eigen::MatrixXd& means,
                             Eigen::MatrixXd& covs) const {
  if (!fitted()) throw NotFittedError("direction model: not fitted");
  conditioner_.predict(t, means, covs);
}

DirectionStep DirectionModel::step(const Eigen::MatrixXd& means, const Eigen::MatrixXd& covs, Eigen::Index i) {
  DirectionStep s;
  Eigen::Map<const Eigen::Matrix3d> c(covs.col(i).data());
  s.radius = std::max(means(0, i), 0.0);
  s.radius_var = std::max(c(0, 0), 0.0);
  s.direction = means.col(i).tail<2>();
  // A mean of unit vectors is at most 1 long; the linear regression inside a component can
  // extrapolate past that, so clip it back to the circle.
  const double n = s.direction.norm();
  if (n > 1.0) s.direction /= n;
  s.direction_cov = c.bottomRightCorner<2, 2>();
  return s;
}

void directed_gaussian(const DirectionStep& step, const Eigen::Vector2d& origin, const Eigen::Vector2d& towards,
                       double scale, Eigen::Vector2d& mean, Eigen::Matrix2d& cov) {
  if (!origin.allFinite() || !towards.allFinite() || !std::isfinite(scale) || !(scale > 0))
    throw InvalidInput("directed ring: origins must be finite and the scale finite and > 0");
  const Eigen::Vector2d w = towards - origin;
  const double len = w.norm();
  if (!(len >= kDirectionMinDistance))
    throw InvalidInput("directed ring: the two frame origins coincide, so there is no direction between them");
  Eigen::Matrix2d B;
  B.col(0) = w / len;
  B.col(1) = Eigen::Vector2d(-B(1, 0), B(0, 0));
  const double mr = scale * step.radius, vr = scale * scale * step.radius_var;
  const Eigen::Vector2d& e = step.direction;
  mean = origin + mr * (B * e);
  // Moments of s r B e with r and e independent: E[r^2] E[e e^T] - mu_r^2 e e^T.
  const Eigen::Matrix2d local = (vr + mr * mr) * step.direction_cov + vr * e * e.transpose();
  cov = B * (0.5 * (local + local.transpose())) * B.transpose();
}

}  // namespace genlfd
