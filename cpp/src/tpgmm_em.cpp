#include "tpgmm_em.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/gaussian.hpp"
#include "em_kernels.hpp"
#include "vector_exp.hpp"

namespace genlfd::detail {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kNegligibleLog = -500.0;

double log_add(double a, double b) {
  if (a == kNegInf) return b;
  if (b == kNegInf) return a;
  return a > b ? a + std::log1p(std::exp(b - a)) : b + std::log1p(std::exp(a - b));
}

double uniform01(std::mt19937_64& rng) {
  // Fixed bit recipe instead of std::uniform_real_distribution, whose output differs between
  // standard libraries: the same seed gives the same model everywhere.
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace

void rowwise_logsumexp(const Eigen::MatrixXd& a, Eigen::VectorXd& out, Eigen::MatrixXd* weights) {
  // Column by column (contiguous, vectorised) rather than Eigen's strided rowwise() reductions.
  // Terms below e^-500 relative to the largest are negligible at double precision; flooring them
  // there keeps exp() and every later product away from subnormal numbers, which are very slow.
  const Eigen::Index N = a.rows(), K = a.cols();
  out = a.col(0);
  for (Eigen::Index k = 1; k < K; ++k) out = out.cwiseMax(a.col(k));
  Eigen::MatrixXd local;
  Eigen::MatrixXd& e = weights ? *weights : local;
  e.resize(N, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    e.col(k) = (a.col(k) - out).array().max(kNegligibleLog);
    vector_exp(e.col(k).data(), e.col(k).data(), N);
  }
  Eigen::ArrayXd s = e.col(0).array();
  for (Eigen::Index k = 1; k < K; ++k) s += e.col(k).array();
  if (weights)
    for (Eigen::Index k = 0; k < K; ++k) e.col(k).array() /= s;
  out.array() += s.log();
}

EMEngine::EMEngine(const std::vector<Eigen::MatrixXd>& local, int n_components)
    : K_(n_components),
      P_(static_cast<int>(local.size())),
      D_(static_cast<int>(local[0].rows())),
      N_(static_cast<int>(local[0].cols())) {
  // Structure of arrays: each dimension of each frame is one contiguous N-vector, so every step
  // below is a vectorised pass over the points.
  soa_.resize(P_);
  for (int p = 0; p < P_; ++p) soa_[p] = local[p].transpose();
  dev_.resize(N_, D_);
  acc_.resize(N_);
  joint_.resize(N_, K_);
  frame_ll_.resize(N_, K_);
  llt_ = Eigen::LLT<Eigen::MatrixXd>(D_);
}

double EMEngine::e_step(const EMParams& prm, const SmoothingSpec& spec, Eigen::MatrixXd& gamma) {
  for (int k = 0; k < K_; ++k) joint_.col(k).setConstant(std::log(prm.priors(k)));
  if (spec.on) smoothed_ = joint_;
  Eigen::MatrixXd linv(D_, D_);
  Eigen::VectorXd v(D_);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(D_, D_);
  for (int p = 0; p < P_; ++p) {
    const Eigen::MatrixXd& X = soa_[p];
    for (int k = 0; k < K_; ++k) {
      const int c = p * K_ + k;
      llt_.compute(prm.covs.middleCols(c * D_, D_));
      if (llt_.info() != Eigen::Success)
        throw NumericalError("TPGMM EM: covariance of frame " + std::to_string(p) + ", component " +
                             std::to_string(k) +
                             " is not positive definite (increase reg or use fewer components)");
      // y = L^-1 (x - mu) = L^-1 x - L^-1 mu, row by row of the triangular L^-1.
      linv = llt_.matrixL().solve(I);
      v.noalias() = linv * prm.means.col(c);
      double log_det = 0.0;
      for (int i = 0; i < D_; ++i) log_det += std::log(llt_.matrixLLT()(i, i));
      const double c0 = -(0.5 * D_ * kLog2Pi + log_det);
      if (fused_quad(X, linv, v, c0, frame_ll_.col(k).data())) continue;
      // Generic path (D > kMaxFusedDim or no SSE2): one pass over the points per entry of L^-1.
      auto q = frame_ll_.col(k).array();
      q.setZero();
      for (int i = 0; i < D_; ++i) {
        acc_.array() = linv(i, 0) * X.col(0).array() - v(i);
        for (int j = 1; j <= i; ++j) acc_.array() += linv(i, j) * X.col(j).array();
        q += acc_.array().square();
      }
      q = -0.5 * q + c0;
    }
    joint_ += frame_ll_;
    if (spec.on) {
      for (int k = 0; k < K_; ++k) smooth(spec, frame_ll_.col(k));
      smoothed_ += frame_ll_;
    }
  }
  // Without smoothing the responsibilities come out of the same pass as the log-likelihood.
  rowwise_logsumexp(joint_, lse_, spec.on ? nullptr : &gamma);
  const double ll = lse_.mean();
  if (!std::isfinite(ll))
    throw NumericalError("TPGMM EM: log-likelihood is not finite (a point has zero density under "
                         "every component); check the data scale or increase reg");
  if (spec.on) rowwise_logsumexp(smoothed_, lse_, &gamma);
  return ll;
}

void EMEngine::smooth(const SmoothingSpec& spec, Eigen::Ref<Eigen::VectorXd> v) {
  // Log-space version of: L_t = mean over demonstrations of N(X_{m,t}); triangular-kernel
  // average of L along t (divided by the kernel weight inside [1, T]); N <- N + w (L - N).
  const int M = spec.n_demos, T = N_ / M, S = spec.window;
  const double log_m = std::log(static_cast<double>(M));
  avg_.resize(T);
  for (int t = 0; t < T; ++t) {
    double mx = kNegInf;
    for (int m = 0; m < M; ++m) mx = std::max(mx, v(m * T + t));
    double s = 0.0;
    if (mx != kNegInf)
      for (int m = 0; m < M; ++m) s += std::exp(v(m * T + t) - mx);
    avg_(t) = mx == kNegInf ? kNegInf : mx + std::log(s) - log_m;
  }
  conv_.resize(T);
  for (int t = 0; t < T; ++t) {
    double mx = kNegInf, wsum = 0.0;
    for (int s = -S; s <= S; ++s) {
      const int u = t + s;
      if (u < 0 || u >= T) continue;
      const double f = 1.0 - std::abs(s) / (S + 1.0);
      wsum += f;
      mx = std::max(mx, std::log(f) + avg_(u));
    }
    double acc = 0.0;
    if (mx != kNegInf)
      for (int s = -S; s <= S; ++s) {
        const int u = t + s;
        if (u < 0 || u >= T) continue;
        acc += std::exp(std::log(1.0 - std::abs(s) / (S + 1.0)) + avg_(u) - mx);
      }
    conv_(t) = mx == kNegInf ? kNegInf : mx + std::log(acc) - std::log(wsum);
  }
  const double w = spec.weight;
  const double log_keep = w < 1.0 ? std::log1p(-w) : kNegInf;
  const double log_pull = w > 0.0 ? std::log(w) : kNegInf;
  for (int m = 0; m < M; ++m)
    for (int t = 0; t < T; ++t) {
      double& x = v(m * T + t);
      x = log_add(log_keep == kNegInf ? kNegInf : log_keep + x,
                  log_pull == kNegInf ? kNegInf : log_pull + conv_(t));
    }
}

EMParams EMEngine::moments_from_labels(const std::vector<int>& label, const char* what) {
  std::vector<int> count(K_, 0);
  for (int l : label) ++count[l];
  for (int k = 0; k < K_; ++k)
    if (count[k] < 2)
      throw InvalidInput("n_components=" + std::to_string(K_) + " is more than the data support: " +
                         what + " " + std::to_string(k) + " holds " + std::to_string(count[k]) +
                         " point(s), needs at least 2 (use fewer components or more data)");
  Eigen::MatrixXd member = Eigen::MatrixXd::Zero(N_, K_);
  for (int n = 0; n < N_; ++n) member(n, label[n]) = 1.0;
  EMParams prm;
  prm.means.resize(D_, K_ * P_);
  prm.covs.resize(D_, D_ * K_ * P_);
  // Sample covariance (1/(n-1)) plus 1e-4 I, priors by counts (GENLFD.md section 3).
  m_step(member, 1e-4, prm, 1.0);
  return prm;
}

void EMEngine::m_step(const Eigen::MatrixXd& gamma, double reg, EMParams& prm, double dof) {
  const Eigen::RowVectorXd nk = gamma.colwise().sum();
  for (int k = 0; k < K_; ++k)
    if (!(nk(k) > 0.0))
      throw NumericalError("TPGMM EM: component " + std::to_string(k) +
                           " lost all its points; use fewer components");
  prm.priors = nk.transpose() / nk.sum();
  for (int p = 0; p < P_; ++p) {
    const Eigen::MatrixXd& X = soa_[p];
    for (int k = 0; k < K_; ++k) {
      const int c = p * K_ + k;
      auto S = prm.covs.middleCols(c * D_, D_);
      if (fused_moments(X, gamma.col(k).data(), nk(k), prm.means.col(c).data(), S.data())) {
        for (int i = 0; i < D_; ++i)
          for (int j = 0; j <= i; ++j) S(i, j) = S(j, i) = S(i, j) / (nk(k) - dof);
      } else {
        const auto g = gamma.col(k).array();
        for (int i = 0; i < D_; ++i) prm.means(i, c) = (X.col(i).array() * g).sum() / nk(k);
        for (int i = 0; i < D_; ++i) dev_.col(i).array() = X.col(i).array() - prm.means(i, c);
        for (int i = 0; i < D_; ++i) {
          acc_.array() = dev_.col(i).array() * g;
          for (int j = 0; j <= i; ++j) S(i, j) = S(j, i) = acc_.dot(dev_.col(j)) / (nk(k) - dof);
        }
      }
      S.diagonal().array() += reg;
    }
  }
}

std::vector<int> time_bin_labels(const std::vector<Eigen::MatrixXd>& local, int time_index, int K) {
  const auto t = local[0].row(time_index);
  const double t0 = t.minCoeff(), t1 = t.maxCoeff();
  if (!(t1 > t0))
    throw InvalidInput("time-bin initialisation needs time values that vary; all points have t = " +
                       std::to_string(t0));
  std::vector<int> label(t.size());
  for (Eigen::Index n = 0; n < t.size(); ++n) {
    int b = static_cast<int>(std::floor(K * (t(n) - t0) / (t1 - t0)));
    label[n] = std::min(std::max(b, 0), K - 1);  // the last bin is closed at t1
  }
  return label;
}

std::vector<int> kmeans_labels(const std::vector<Eigen::MatrixXd>& local, int K, std::uint64_t seed) {
  const int P = static_cast<int>(local.size()), D = static_cast<int>(local[0].rows());
  const int N = static_cast<int>(local[0].cols());
  Eigen::MatrixXd F(P * D, N);
  for (int p = 0; p < P; ++p) F.middleRows(p * D, D) = local[p];
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd C(P * D, K);
  // k-means++ seeding.
  C.col(0) = F.col(static_cast<Eigen::Index>(uniform01(rng) * N) % N);
  Eigen::VectorXd d2 = (F.colwise() - C.col(0)).colwise().squaredNorm().transpose();
  for (int k = 1; k < K; ++k) {
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total > 0.0) {
      double r = uniform01(rng) * total, acc = 0.0;
      for (pick = 0; pick < N - 1; ++pick) {
        acc += d2(pick);
        if (acc > r) break;
      }
    }
    C.col(k) = F.col(pick);
    d2 = d2.cwiseMin((F.colwise() - C.col(k)).colwise().squaredNorm().transpose());
  }
  std::vector<int> label(N, -1);
  for (int iter = 0; iter < 100; ++iter) {
    bool changed = false;
    for (int n = 0; n < N; ++n) {
      Eigen::Index best;
      (C.colwise() - F.col(n)).colwise().squaredNorm().minCoeff(&best);
      if (label[n] != best) {
        label[n] = static_cast<int>(best);
        changed = true;
      }
    }
    if (!changed) break;
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(P * D, K);
    Eigen::VectorXd cnt = Eigen::VectorXd::Zero(K);
    for (int n = 0; n < N; ++n) {
      sum.col(label[n]) += F.col(n);
      cnt(label[n]) += 1.0;
    }
    for (int k = 0; k < K; ++k)
      if (cnt(k) > 0) C.col(k) = sum.col(k) / cnt(k);
  }
  return label;
}

}  // namespace genlfd::detail
