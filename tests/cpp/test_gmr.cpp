#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <cmath>

#include "genlfd/errors.hpp"
#include "genlfd/gaussian.hpp"
#include "genlfd/gmr.hpp"
#include "genlfd/tpgmm.hpp"

using namespace genlfd;

namespace {
Eigen::Matrix3d spd3() {
  Eigen::Matrix3d S;
  S << 0.5, 0.2, -0.1, 0.2, 0.3, 0.05, -0.1, 0.05, 0.2;
  return S;
}
}  // namespace

TEST_CASE("GMR with one component is the closed-form Gaussian conditional", "[gmr]") {
  const Eigen::Matrix3d S = spd3();
  const Eigen::Vector3d mu(1.0, 0.5, -0.3);
  GMM g{Eigen::VectorXd::Ones(1), mu, S};
  Eigen::RowVectorXd t(4);
  t << -1.0, 0.0, 1.0, 2.5;
  for (int in = 0; in < 3; ++in) {
    const GMRResult r = gmr(g.view(), t, in);
    std::vector<int> o;
    for (int i = 0; i < 3; ++i)
      if (i != in) o.push_back(i);
    Eigen::Matrix2d Soo;
    Eigen::Vector2d Sot, muo;
    for (int a = 0; a < 2; ++a) {
      muo(a) = mu(o[a]);
      Sot(a) = S(o[a], in);
      for (int b = 0; b < 2; ++b) Soo(a, b) = S(o[a], o[b]);
    }
    const Eigen::Matrix2d cond = Soo - Sot * Sot.transpose() / S(in, in);
    for (int c = 0; c < t.size(); ++c) {
      const Eigen::Vector2d want = muo + Sot / S(in, in) * (t(c) - mu(in));
      CHECK((r.means.col(c) - want).norm() < 1e-13);
      const Eigen::Map<const Eigen::Matrix2d> got(r.covariances.col(c).data());
      CHECK((got - cond).norm() < 1e-13);
    }
  }
}

TEST_CASE("GMR with two components follows the mixture formulas", "[gmr]") {
  GMM g;
  g.priors = Eigen::Vector2d(0.3, 0.7);
  g.means.resize(2, 2);
  g.means << 0.0, 1.0, 2.0, -1.0;
  g.covariances.resize(2, 4);
  g.covariances << 0.2, 0.05, 0.3, -0.1, 0.05, 0.1, -0.1, 0.2;
  Eigen::RowVectorXd t(3);
  t << 0.0, 0.5, 1.2;
  const GMRResult r = gmr(g.view(), t, 0);
  for (int c = 0; c < 3; ++c) {
    double h[2], m[2], v[2];
    for (int k = 0; k < 2; ++k) {
      const double stt = g.covariances(0, 2 * k), sot = g.covariances(1, 2 * k), soo = g.covariances(1, 2 * k + 1);
      const double dt = t(c) - g.means(0, k);
      h[k] = g.priors(k) * std::exp(-0.5 * dt * dt / stt) / std::sqrt(2 * M_PI * stt);
      m[k] = g.means(1, k) + sot / stt * dt;
      v[k] = soo - sot * sot / stt;
    }
    const double z = h[0] + h[1];
    const double mean = (h[0] * m[0] + h[1] * m[1]) / z;
    const double var = (h[0] * (v[0] + m[0] * m[0]) + h[1] * (v[1] + m[1] * m[1])) / z - mean * mean;
    CHECK(r.means(0, c) == Approx(mean).epsilon(1e-12));
    CHECK(r.covariances(0, c) == Approx(var).epsilon(1e-10));
  }
}

TEST_CASE("GMR far from every component stays finite", "[gmr]") {
  GMM g{Eigen::VectorXd::Ones(1), Eigen::Vector2d(0.0, 1.0), Eigen::Matrix2d::Identity() * 1e-4};
  Eigen::RowVectorXd t(1);
  t << 1e3;  // log weight about -5e9: plain densities would be 0/0
  const GMRResult r = gmr(g.view(), t, 0);
  CHECK(r.means.allFinite());
  CHECK(r.means(0, 0) == Approx(1.0));
}

TEST_CASE("TP-GMR with one frame is GMR of the transformed model, in both orders", "[gmr][tpgmm]") {
  const Eigen::Matrix3d S = spd3();
  Eigen::MatrixXd means(3, 2), covs(3, 6);
  means << 0.5, 1.5, 0.1, 0.4, -0.2, 0.3;
  covs << S, (S + 0.1 * Eigen::Matrix3d::Identity());
  TPGMM m = TPGMM::from_parameters(DataLayout::planar(), TPGMMOptions{2}, 1, Eigen::Vector2d(0.4, 0.6),
                                   means, covs, Eigen::RowVectorXd::LinSpaced(5, 0.0, 2.0));
  const Frame f = Frame::planar(0.3, -0.7, 1.1, 1.7, true);  // scaled and reflected
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  f.lift_all(m.layout(), A, b);
  GMM world;
  world.priors = m.priors();
  world.means.resize(3, 2);
  world.covariances.resize(3, 6);
  for (int k = 0; k < 2; ++k) {
    const Gaussian w = Gaussian{means.col(k), covs.middleCols(3 * k, 3)}.transform(A, b);
    world.means.col(k) = w.mean;
    world.covariances.middleCols(3 * k, 3) = w.covariance;
  }
  const Eigen::RowVectorXd t = Eigen::RowVectorXd::LinSpaced(7, 0.0, 2.0);
  const GMRResult want = gmr(world.view(), t, 0);
  for (auto order : {ReproductionOrder::GmrThenProduct, ReproductionOrder::ProductThenGmr}) {
    const Reproduction r = m.reproduce({f}, t, order);
    CHECK((r.means - want.means).norm() < 1e-12);
    CHECK((r.covariances - want.covariances).norm() < 1e-12);
  }
}

TEST_CASE("TP-GMR with two identical frames halves the covariance (gmr-then-product)", "[gmr][tpgmm]") {
  const Eigen::Matrix3d S = spd3();
  Eigen::MatrixXd means(3, 2), covs(3, 6);
  means << 0.5, 0.5, 0.1, 0.1, -0.2, -0.2;
  covs << S, S;
  TPGMM m = TPGMM::from_parameters(DataLayout::planar(), TPGMMOptions{1}, 2, Eigen::VectorXd::Ones(1),
                                   means, covs, Eigen::RowVectorXd::LinSpaced(5, 0.0, 2.0));
  const Frame f = Frame::planar(0.2, 0.1, 0.4);
  const Eigen::RowVectorXd t = Eigen::RowVectorXd::LinSpaced(3, 0.0, 1.0);
  const Reproduction one = TPGMM::from_parameters(DataLayout::planar(), TPGMMOptions{1}, 1,
                                                  Eigen::VectorXd::Ones(1), means.leftCols(1),
                                                  covs.leftCols(3), t)
                               .reproduce({f}, t);
  const Reproduction two = m.reproduce({f, f}, t);
  CHECK((two.means - one.means).norm() < 1e-12);
  CHECK((two.covariances - 0.5 * one.covariances).norm() < 1e-12);
}

TEST_CASE("TP-GMR in blocks fuses each block's outputs on their own, by hand", "[gmr][tpgmm]") {
  // Two frames at (0, 0) and (1, 1), both unrotated; one component each with x, y correlated
  // +0.8 in the first and -0.8 in the second, unit variances, independent of t. By hand: fused
  // as one block, the precisions (1 / 0.36) [[1, -+0.8], [-+0.8, 1]] sum to (1 / 0.36) 2 I, so
  // the covariance is 0.18 I and the mean 0.18 / 0.36 (1.8, 1.8) = (0.9, 0.9); x and y in
  // blocks of their own, each is the product of two unit-variance Gaussians at 0 and 1: mean 0.5,
  // variance 0.5, and no covariance between them.
  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(3, 2), covs(3, 6);
  covs << 1, 0, 0, 1, 0, 0,  //
      0, 1, 0.8, 0, 1, -0.8,  //
      0, 0.8, 1, 0, -0.8, 1;
  TPGMM m = TPGMM::from_parameters(DataLayout::planar(), TPGMMOptions{1}, 2, Eigen::VectorXd::Ones(1), means, covs,
                                   Eigen::RowVectorXd::LinSpaced(5, 0.0, 2.0));
  const std::vector<Frame> frames{Frame::planar(0.0, 0.0, 0.0), Frame::planar(1.0, 1.0, 0.0)};
  const Eigen::RowVectorXd t = Eigen::RowVectorXd::Constant(1, 0.5);
  {
    const ReproductionOrder order = ReproductionOrder::GmrThenProduct;
    const Reproduction one = m.reproduce(frames, t, order);
    CHECK(one.means.col(0).isApprox(Eigen::Vector2d(0.9, 0.9), 1e-12));
    CHECK(Eigen::Map<const Eigen::Matrix2d>(one.covariances.col(0).data()).isApprox(0.18 * Eigen::Matrix2d::Identity(),
                                                                                       1e-12));
    const Reproduction apart = m.reproduce(frames, t, order, {0, 1});
    CHECK(apart.means.col(0).isApprox(Eigen::Vector2d(0.5, 0.5), 1e-12));
    CHECK(Eigen::Map<const Eigen::Matrix2d>(apart.covariances.col(0).data()).isApprox(0.5 * Eigen::Matrix2d::Identity(),
                                                                                         1e-12));
    CHECK(m.reproduce(frames, t, order, {7, 7}).means == one.means);  // one block, however named
  }
  CHECK_THROWS_WITH(m.reproduce(frames, t, ReproductionOrder::GmrThenProduct, {0, 1, 2}),
                    Catch::Matchers::Contains("one block per output (2), got 3"));
  CHECK_THROWS_WITH(m.reproduce(frames, t, ReproductionOrder::ProductThenGmr, {0, 1}),
                    Catch::Matchers::Contains("gmr-then-product"));
  CHECK(m.reproduce(frames, t, ReproductionOrder::ProductThenGmr, {4, 4}).means ==
        m.reproduce(frames, t, ReproductionOrder::ProductThenGmr).means);
}
