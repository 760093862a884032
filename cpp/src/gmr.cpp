#include "genlfd/gmr.hpp"

#include <cmath>

#include "genlfd/errors.hpp"
#include "genlfd/gaussian.hpp"
#include "vector_exp.hpp"

namespace genlfd {

GMRConditioner::GMRConditioner(const GMMView& gmm, int in_index) {
  const int D = gmm.n_dims(), K = gmm.n_components();
  if (in_index < 0 || in_index >= D)
    throw InvalidInput("gmr: in_index " + std::to_string(in_index) + " is out of range for " +
                       std::to_string(D) + "-D data");
  if (D < 2) throw InvalidInput("gmr: needs at least 2 dimensions (input and one output)");
  gmm.validate("gmr");
  const int O = D - 1;
  std::vector<int> out;
  for (int i = 0; i < D; ++i)
    if (i != in_index) out.push_back(i);
  log_c_.resize(K);
  mu_t_.resize(K);
  inv_tt_.resize(K);
  base_.resize(O, K);
  gain_.resize(O, K);
  cond_.resize(O * O, K);
  for (int k = 0; k < K; ++k) {
    const auto S = gmm.covariance(k);
    const double stt = S(in_index, in_index);
    mu_t_(k) = gmm.means(in_index, k);
    inv_tt_(k) = 1.0 / stt;
    // A zero prior gives log 0 = -inf: that component simply never contributes.
    log_c_(k) = std::log(gmm.priors(k)) - 0.5 * (kLog2Pi + std::log(stt));
    for (int i = 0; i < O; ++i) {
      base_(i, k) = gmm.means(out[i], k);
      gain_(i, k) = S(out[i], in_index) / stt;
    }
    for (int j = 0; j < O; ++j)
      for (int i = 0; i < O; ++i)
        cond_(i + j * O, k) = S(out[i], out[j]) - gain_(i, k) * S(in_index, out[j]);
  }
}

void GMRConditioner::predict(const Eigen::Ref<const Eigen::RowVectorXd>& t, Eigen::MatrixXd& means,
                             Eigen::MatrixXd& covariances) const {
  const int K = n_components(), O = n_outputs();
  const Eigen::Index T = t.size();
  // (T x K) so that every pass below runs down contiguous columns (no per-query reductions).
  log_h_.resize(T, K);
  for (int k = 0; k < K; ++k)
    log_h_.col(k) = (log_c_(k) - 0.5 * inv_tt_(k) * (t.array() - mu_t_(k)).square()).matrix().transpose();
  // Weights normalised in log space so queries far from every component stay finite; below
  // e^-500 of the largest they are floored (negligible, and subnormals are very slow).
  mx_ = log_h_.col(0).transpose();
  for (int k = 1; k < K; ++k) mx_ = mx_.cwiseMax(log_h_.col(k).transpose());
  h_.resize(T, K);
  for (int k = 0; k < K; ++k)
  {
    h_.col(k) = (log_h_.col(k) - mx_.transpose()).array().max(-500.0).matrix();
    detail::vector_exp(h_.col(k).data(), h_.col(k).data(), T);
  }
  sum_ = h_.col(0);
  for (int k = 1; k < K; ++k) sum_ += h_.col(k);
  for (int k = 0; k < K; ++k) h_.col(k).array() /= sum_.array();
  means.resize(O, T);
  covariances.resize(O * O, T);
  switch (O) {
    case 1: accumulate<1>(t, means, covariances); break;
    case 2: accumulate<2>(t, means, covariances); break;
    case 3: accumulate<3>(t, means, covariances); break;
    case 4: accumulate<4>(t, means, covariances); break;
    case 5: accumulate<5>(t, means, covariances); break;
    case 6: accumulate<6>(t, means, covariances); break;
    case 7: accumulate<7>(t, means, covariances); break;
    case 8: accumulate<8>(t, means, covariances); break;
    default: accumulate<Eigen::Dynamic>(t, means, covariances); break;
  }
}

template <int O>
void GMRConditioner::accumulate(const Eigen::Ref<const Eigen::RowVectorXd>& t,
                                Eigen::MatrixXd& means, Eigen::MatrixXd& covariances) const {
  // Fixed-size per-query algebra for the usual output counts: unrolled, no temporaries.
  using Vec = Eigen::Matrix<double, O, 1>;
  using Mat = Eigen::Matrix<double, O, O>;
  const int K = n_components(), o = n_outputs();
  const Eigen::Index T = t.size();
  Vec mu(o), d(o);
  Mat cov(o, o);
  for (Eigen::Index c = 0; c < T; ++c) {
    mu.setZero();
    for (int k = 0; k < K; ++k)
      mu += h_(c, k) * (base_.col(k) + gain_.col(k) * (t(c) - mu_t_(k)));
    cov.setZero();
    for (int k = 0; k < K; ++k) {
      // Centred spread of the component means (no cancellation of E[mm^T] - mu mu^T).
      d = base_.col(k) + gain_.col(k) * (t(c) - mu_t_(k)) - mu;
      cov.noalias() += h_(c, k) * (Eigen::Map<const Mat>(cond_.col(k).data(), o, o) + d * d.transpose());
    }
    Eigen::Map<Vec>(means.col(c).data(), o) = mu;
    Eigen::Map<Mat>(covariances.col(c).data(), o, o) = cov;
  }
}

GMRResult gmr(const GMMView& gmm, const Eigen::Ref<const Eigen::RowVectorXd>& t, int in_index) {
  if (!t.allFinite()) throw InvalidInput("gmr: t contains NaN or inf");
  GMRConditioner c(gmm, in_index);
  GMRResult r;
  c.predict(t, r.means, r.covariances);
  return r;
}

}  // namespace genlfd
