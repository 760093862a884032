// TP-GMR (GENLFD.md section 4) in both orders.
#include <Eigen/Cholesky>
#include <algorithm>
#include <Eigen/LU>

#include "genlfd/errors.hpp"
#include "genlfd/gaussian.hpp"
#include "genlfd/tpgmm.hpp"

namespace genlfd {
namespace {

// Inverse of a symmetric positive definite matrix: closed form for the tiny fixed sizes (the
// matrices are SPD by construction: validated models, GMR), Cholesky otherwise.
template <int O, typename Mat, typename LLT>
void invert_spd(const Mat& a, Mat& inv, LLT& llt, const Mat& I, int frame, Eigen::Index t) {
  bool ok;
  if constexpr (O != Eigen::Dynamic && O <= 4) {
    double det;
    a.computeInverseAndDetWithCheck(inv, det, ok, 0.0);
    ok = ok && det > 0.0 && inv.allFinite();
  } else {
    llt.compute(a);
    ok = llt.info() == Eigen::Success;
    if (ok) inv = llt.solve(I);
  }
  if (!ok)
    throw NumericalError(std::string("TP-GMR: ") +
                         (frame < 0 ? "fused precision" : "covariance of frame " + std::to_string(frame)) +
                         " at step " + std::to_string(t) + " is not positive definite");
}

// Product over frames of the per-frame world Gaussians at every time step. Fixed-size types for
// the usual output counts keep the per-step work free of heap allocations.
template <int O>
void fuse_frames(const std::vector<Eigen::MatrixXd>& mus, const std::vector<Eigen::MatrixXd>& covs,
                 const std::vector<Eigen::MatrixXd>& As, const std::vector<Eigen::VectorXd>& bs,
                 const std::vector<int>& blocks, int o, Reproduction& out) {
  using Mat = Eigen::Matrix<double, O, O>;
  using Vec = Eigen::Matrix<double, O, 1>;
  const int P = static_cast<int>(mus.size());
  const Eigen::Index T = mus[0].cols();
  std::vector<Mat> A(P);
  std::vector<Vec> b(P);
  for (int p = 0; p < P; ++p) {
    A[p] = As[p];
    b[p] = bs[p];
  }
  const Mat I = Mat::Identity(o, o);
  Eigen::LLT<Mat> llt(o);
  Mat lam(o, o), sw(o, o), prec(o, o), sig(o, o);
  Vec eta(o), mw(o), mu(o);
  for (Eigen::Index t = 0; t < T; ++t) {
    lam.setZero();
    eta.setZero();
    for (int p = 0; p < P; ++p) {
      Eigen::Map<const Mat> S(covs[p].col(t).data(), o, o);
      Eigen::Map<const Vec> m(mus[p].col(t).data(), o);
      sw.noalias() = A[p] * S * A[p].transpose();
      if (!blocks.empty())
        for (int i = 0; i < o; ++i)
          for (int j = 0; j < o; ++j)
            if (blocks[i] != blocks[j]) sw(i, j) = 0.0;
      mw.noalias() = A[p] * m;
      mw += b[p];
      invert_spd<O>(sw, prec, llt, I, p, t);
      lam += prec;
      eta.noalias() += prec * mw;
    }
    invert_spd<O>(lam, sig, llt, I, -1, t);
    mu.noalias() = sig * eta;
    Eigen::Map<Vec>(out.means.col(t).data(), o) = mu;
    Eigen::Map<Mat>(out.covariances.col(t).data(), o, o) = 0.5 * (sig + sig.transpose());
  }
}

}  // namespace

Reproduction TPGMM::reproduce(const std::vector<Frame>& frames, const Eigen::RowVectorXd& t,
                              ReproductionOrder order) const {
  return reproduce(frames, t, order, {});
}

Reproduction TPGMM::reproduce(const std::vector<Frame>& frames, const Eigen::RowVectorXd& t, ReproductionOrder order,
                              const std::vector<int>& blocks) const {
  require_fitted("reproduce");
  if (static_cast<int>(frames.size()) != n_frames_)
    throw InvalidInput("reproduce: got " + std::to_string(frames.size()) +
                       " frames but the model has " + std::to_string(n_frames_) +
                       " (one per training frame, same order)");
  if (t.size() < 1) throw InvalidInput("reproduce: t must hold at least one time");
  if (!t.allFinite()) throw InvalidInput("reproduce: t contains NaN or inf");
  const int K = n_components(), D = n_dims(), O = D - 1;
  if (!blocks.empty() && static_cast<int>(blocks.size()) != O)
    throw InvalidInput("reproduce: blocks must name one block per output (" + std::to_string(O) + "), got " +
                       std::to_string(blocks.size()));
  // A component with its outputs' cross-covariances dropped but their covariances with time kept
  // need not be positive definite; a GMR conditional so split always is.
  if (!blocks.empty() && order == ReproductionOrder::ProductThenGmr &&
      std::any_of(blocks.begin(), blocks.end(), [&](int b) { return b != blocks.front(); }))
    throw InvalidInput("reproduce: outputs fused in blocks need the gmr-then-product order");
  Reproduction out;
  out.means.resize(O, t.size());
  out.covariances.resize(O * O, t.size());
  if (order == ReproductionOrder::GmrThenProduct) {
    std::vector<Eigen::MatrixXd> mus(n_frames_), covs(n_frames_), As(n_frames_);
    std::vector<Eigen::VectorXd> bs(n_frames_);
    for (int p = 0; p < n_frames_; ++p) {
      frames[p].lift_outputs(layout_, As[p], bs[p]);
      conditioners_[p].predict(t, mus[p], covs[p]);
    }
    switch (O) {
      case 1: fuse_frames<1>(mus, covs, As, bs, blocks, O, out); break;
      case 2: fuse_frames<2>(mus, covs, As, bs, blocks, O, out); break;
      case 3: fuse_frames<3>(mus, covs, As, bs, blocks, O, out); break;
      case 4: fuse_frames<4>(mus, covs, As, bs, blocks, O, out); break;
      case 5: fuse_frames<5>(mus, covs, As, bs, blocks, O, out); break;
      case 6: fuse_frames<6>(mus, covs, As, bs, blocks, O, out); break;  // x y z g + yaw (cos, sin): D = 7
      case 7: fuse_frames<7>(mus, covs, As, bs, blocks, O, out); break;
      case 8: fuse_frames<8>(mus, covs, As, bs, blocks, O, out); break;
      default: fuse_frames<Eigen::Dynamic>(mus, covs, As, bs, blocks, O, out); break;
    }
    return out;
  }
  // Product of the transformed components first (Calinon's order), then one GMR.
  std::vector<Eigen::MatrixXd> As(n_frames_);
  std::vector<Eigen::VectorXd> bs(n_frames_);
  for (int p = 0; p < n_frames_; ++p) frames[p].lift_all(layout_, As[p], bs[p]);
  GMM fused;
  fused.priors = priors_;
  fused.means.resize(D, K);
  fused.covariances.resize(D, D * K);
  std::vector<Gaussian> factors(n_frames_);
  for (int k = 0; k < K; ++k) {
    for (int p = 0; p < n_frames_; ++p) {
      const int c = p * K + k;
      factors[p] = Gaussian{means_.col(c), covs_.middleCols(c * D, D)}.transform(As[p], bs[p]);
    }
    const Gaussian g = gaussian_product(factors);
    fused.means.col(k) = g.mean;
    fused.covariances.middleCols(k * D, D) = g.covariance;
  }
  GMRConditioner c(fused.view(), layout_.time_index());
  c.predict(t, out.means, out.covariances);
  return out;
}

}  // namespace genlfd
