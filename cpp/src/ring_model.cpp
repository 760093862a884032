#include "genlfd/ring_model.hpp"
#include "genlfd/pose.hpp"

#include <cmath>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {

RingModel::RingModel(GMM gmm) : gmm_(std::move(gmm)) {
  if (gmm_.means.rows() != 2)
    throw InvalidInput("ring model: the GMM must be on (t, r), 2 dimensions, got " + std::to_string(gmm_.means.rows()));
  gmm_.view().validate("ring model");
  for (Eigen::Index k = 0; k < gmm_.means.cols(); ++k) {
    const double r = gmm_.means(1, k);
    if (!std::isfinite(r) || r < 0)
      throw InvalidInput("ring model: component " + std::to_string(k) + " has mean radius " + std::to_string(r) +
                         "; radii must be finite and >= 0");
  }
  conditioner_ = GMRConditioner(gmm_.view(), 0);
}

Eigen::Matrix2Xd RingModel::radius_data(const std::vector<Demonstration>& demos, const DataLayout& layout, int frame) {
  if (layout.n_spatial() != 2)
    throw InvalidInput("ring model: rings need a 2-D spatial block (x, y), the layout has " +
                       std::to_string(layout.n_spatial()) + " spatial dims");
  validate_demonstrations(demos, layout, 1, false);
  if (frame < 0 || frame >= demos[0].n_frames())
    throw InvalidInput("ring model: frame " + std::to_string(frame) + " does not exist (the demonstrations have " +
                       std::to_string(demos[0].n_frames()) + " frames)");
  const std::vector<Eigen::MatrixXd> local = local_data(demos, layout);
  const Eigen::MatrixXd& X = local[frame];
  const int ix = layout.spatial_indices()[0], iy = layout.spatial_indices()[1];
  Eigen::Matrix2Xd out(2, X.cols());
  out.row(0) = X.row(layout.time_index());
  out.row(1) = (X.row(ix).array().square() + X.row(iy).array().square()).sqrt().matrix();
  return out;
}

RingModel RingModel::fit(const std::vector<Demonstration>& demos, const DataLayout& layout, int frame,
                         const TPGMMOptions& options) {
  const Eigen::Matrix2Xd tr = radius_data(demos, layout, frame);
  // (t, r) demonstrations seen through one identity frame on r: a one-frame TP-GMM is a GMM.
  const DataLayout rl({"t", "r"}, "t", {"r"});
  const Frame identity(Eigen::MatrixXd::Identity(1, 1), Eigen::VectorXd::Zero(1), "ring identity");
  std::vector<Demonstration> rd;
  rd.reserve(demos.size());
  Eigen::Index start = 0;
  for (const Demonstration& d : demos) {
    rd.emplace_back(Eigen::MatrixXd(tr.middleCols(start, d.n_steps())), std::vector<Frame>{identity});
    start += d.n_steps();
  }
  TPGMM g(options);
  g.fit(rd, rl);
  GMM gmm{g.priors(), g.means(), g.covariances()};
  // EM on non-negative data keeps the component means >= 0 up to rounding; clip that rounding.
  gmm.means.row(1) = gmm.means.row(1).cwiseMax(0.0);
  return RingModel(std::move(gmm));
}

void RingModel::predict(const Eigen::Ref<const Eigen::RowVectorXd>& t, Eigen::RowVectorXd& mean,
                        Eigen::RowVectorXd& variance) const {
  if (!fitted()) throw NotFittedError("ring model: not fitted");
  conditioner_.predict(t, mu_, cov_);
  mean = mu_.row(0).cwiseMax(0.0);
  variance = cov_.row(0).cwiseMax(0.0);
}

double ring_normaliser(double mu, double sigma) {
  const double s2 = sigma * sigma;
  return 2.0 * kPi *
         (s2 * std::exp(-mu * mu / (2.0 * s2)) + mu * sigma * std::sqrt(kPi / 2.0) * (1.0 + std::erf(mu / (sigma * std::sqrt(2.0)))));
}

Eigen::VectorXd RingModel::density(const Eigen::Ref<const Eigen::Matrix2Xd>& local_xy, double t) const {
  if (!std::isfinite(t)) throw InvalidInput("ring density: t must be finite");
  if (!local_xy.allFinite()) throw InvalidInput("ring density: points must be finite");
  Eigen::RowVectorXd tt(1), mu, var;
  tt(0) = t;
  predict(tt, mu, var);
  const double sigma = std::sqrt(std::max(var(0), 1e-300));
  const double z = ring_normaliser(mu(0), sigma);
  const Eigen::ArrayXd rho = local_xy.colwise().norm().transpose().array();
  return ((-(rho - mu(0)).square() / (2.0 * sigma * sigma)).exp() / z).matrix();
}

}  // namespace genlfd
