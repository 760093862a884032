#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "genlfd/errors.hpp"
#include "genlfd/gaussian.hpp"
#include "genlfd/tpgmm.hpp"
#include "synthetic.hpp"

using namespace genlfd;
using Catch::Matchers::Contains;
using genlfd::testing::two_frame_demos;
using genlfd::testing::two_frame_path;

namespace {

TPGMMOptions fixed_iterations(int n, double reg) {
  TPGMMOptions o;
  o.min_iter = o.max_iter = n;
  o.tol = 0.0;
  o.reg = reg;
  return o;
}

// Rigid motion of the plane applied to a frame: xi -> R xi + c.
Frame moved(const Frame& f, const Eigen::Matrix2d& R, const Eigen::Vector2d& c) {
  return Frame(R * f.A(), R * f.b() + c);
}

// Plain EM from the formulas (GENLFD.md section 3), point by point with one Cholesky solve per
// point and component: the independent expectation for the fused kernels of tpgmm_em.cpp.
struct ReferenceEM {
  const std::vector<Eigen::MatrixXd>& local;  // per frame (D x N)
  int K;
  Eigen::VectorXd priors;
  Eigen::MatrixXd means, covs;  // TPGMM storage layout

  int P() const { return static_cast<int>(local.size()); }
  int D() const { return static_cast<int>(local[0].rows()); }
  int N() const { return static_cast<int>(local[0].cols()); }

  // Weighted mean and scatter / (sum w - dof) + reg I of frame p into component c = p*K + k.
  void moments(int p, int k, const Eigen::VectorXd& w, double reg, double dof) {
    const int c = p * K + k, D = this->D();
    const Eigen::VectorXd mu = local[p] * w / w.sum();
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(D, D);
    for (int n = 0; n < N(); ++n) {
      const Eigen::VectorXd d = local[p].col(n) - mu;
      S += w(n) * d * d.transpose();
    }
    means.col(c) = mu;
    covs.middleCols(c * D, D) = S / (w.sum() - dof) + reg * Eigen::MatrixXd::Identity(D, D);
  }

  // Time bins, sample covariance + 1e-4 I, priors by counts.
  void init_time_bins() {
    const Eigen::RowVectorXd t = local[0].row(0);
    const double t0 = t.minCoeff(), t1 = t.maxCoeff();
    Eigen::MatrixXd member = Eigen::MatrixXd::Zero(N(), K);
    for (int n = 0; n < N(); ++n)
      member(n, std::min(K - 1, static_cast<int>(std::floor(K * (t(n) - t0) / (t1 - t0))))) = 1.0;
    means.resize(D(), K * P());
    covs.resize(D(), D() * K * P());
    for (int p = 0; p < P(); ++p)
      for (int k = 0; k < K; ++k) moments(p, k, member.col(k), 1e-4, 1.0);
    priors = member.colwise().sum().transpose() / N();
  }

  // One E-step and M-step; returns the mean per-point log-likelihood before the M-step.
  double iterate(double reg) {
    Eigen::MatrixXd log_joint(N(), K);
    for (int n = 0; n < N(); ++n)
      for (int k = 0; k < K; ++k) {
        double a = std::log(priors(k));
        for (int p = 0; p < P(); ++p) {
          const int c = p * K + k;
          const Eigen::LLT<Eigen::MatrixXd> llt(covs.middleCols(c * D(), D()));
          const Eigen::VectorXd y = llt.matrixL().solve(local[p].col(n) - means.col(c));
          const double log_det = llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
          a += -0.5 * y.squaredNorm() - log_det - 0.5 * D() * kLog2Pi;
        }
        log_joint(n, k) = a;
      }
    Eigen::MatrixXd gamma(N(), K);
    double ll = 0.0;
    for (int n = 0; n < N(); ++n) {
      const double mx = log_joint.row(n).maxCoeff();
      const double lse = mx + std::log((log_joint.row(n).array() - mx).exp().sum());
      gamma.row(n) = (log_joint.row(n).array() - lse).exp();
      ll += lse / N();
    }
    for (int p = 0; p < P(); ++p)
      for (int k = 0; k < K; ++k) moments(p, k, gamma.col(k), reg, 0.0);
    priors = gamma.colwise().sum().transpose() / N();
    return ll;
  }
};

// |a - b| relative to |b|, block by block of `cols` columns (a covariance, or a mean column).
double max_block_rel_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, int cols) {
  double worst = 0.0;
  for (Eigen::Index c = 0; c < b.cols(); c += cols)
    worst = std::max(worst, (a.middleCols(c, cols) - b.middleCols(c, cols)).norm() /
                                b.middleCols(c, cols).norm());
  return worst;
}

}  // namespace

TEST_CASE("EM log-likelihood never decreases with reg = 0 and smoothing off", "[tpgmm][em]") {
  const auto demos = two_frame_demos(4, 11);
  for (auto init : {InitMethod::TimeBins, InitMethod::KMeans}) {
    TPGMMOptions o = fixed_iterations(40, 0.0);
    o.init = init;
    TPGMM m(o);
    m.fit(demos, DataLayout::planar());
    const auto& h = m.fit_info().log_likelihood_history;
    REQUIRE(h.size() == 40);
    REQUIRE(m.fit_info().n_iter == 40);
    REQUIRE_FALSE(m.fit_info().converged);
    for (size_t i = 1; i < h.size(); ++i) REQUIRE(h[i] >= h[i - 1] - 1e-12 * std::abs(h[i - 1]));
    CHECK(h.back() > h.front());  // EM actually moved
    CHECK(m.priors().sum() == Approx(1.0).epsilon(1e-14));
  }
}

TEST_CASE("EM recovers a known mixture from samples", "[tpgmm][em]") {
  // One identity frame: TP-GMM reduces to a plain GMM in (t, x, y). Three components well
  // apart in time, 0.2 / 0.3 / 0.5 of the points.
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const double w[3] = {0.2, 0.3, 0.5};
  Eigen::Matrix3d mu;
  mu << 0.3, 1.0, 1.7, 0.0, 0.5, -0.4, 0.2, -0.1, 0.3;  // columns
  Eigen::Matrix3d L[3];
  for (int k = 0; k < 3; ++k) {
    L[k] << 0.05, 0, 0, 0.02 * (k - 1), 0.04, 0, 0.01, -0.01 * k, 0.03;
  }
  std::vector<Demonstration> demos;
  const Frame id(Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero());
  for (int m = 0; m < 4; ++m) {
    Eigen::MatrixXd path(3, 1000);
    for (int i = 0; i < 1000; ++i) {
      const int k = i < 200 ? 0 : (i < 500 ? 1 : 2);
      path.col(i) = mu.col(k) + L[k] * Eigen::Vector3d(n(rng), n(rng), n(rng));
    }
    demos.emplace_back(path, std::vector<Frame>{id});
  }
  TPGMMOptions o;
  o.n_components = 3;
  o.max_iter = 200;
  TPGMM m(o);
  m.fit(demos, DataLayout::planar());
  CHECK(m.fit_info().converged);
  for (int k = 0; k < 3; ++k) {
    CHECK(m.priors()(k) == Approx(w[k]).margin(0.02));
    CHECK((m.means().col(k) - mu.col(k)).norm() < 0.01);
    const Eigen::Matrix3d S = L[k] * L[k].transpose();
    CHECK((m.covariances().middleCols(3 * k, 3) - S).norm() < 0.15 * S.norm());
  }
}

TEST_CASE("moving frames and paths rigidly together changes nothing local", "[tpgmm][invariance]") {
  const auto demos = two_frame_demos(5, 3);
  TPGMM a;
  a.fit(demos, DataLayout::planar());
  const double th = 2.1;
  Eigen::Matrix2d R;
  R << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  const Eigen::Vector2d c(3.0, -1.5);
  std::vector<Demonstration> moved_demos;
  for (const auto& d : demos) {
    Eigen::MatrixXd p = d.path;
    p.bottomRows(2) = (R * p.bottomRows(2)).colwise() + c;
    moved_demos.emplace_back(p, std::vector<Frame>{moved(d.frames[0], R, c), moved(d.frames[1], R, c)});
  }
  TPGMM b;
  b.fit(moved_demos, DataLayout::planar());
  CHECK(b.fit_info().n_iter == a.fit_info().n_iter);
  CHECK((b.priors() - a.priors()).norm() < 1e-9);
  CHECK((b.means() - a.means()).norm() < 1e-9);
  CHECK((b.covariances() - a.covariances()).norm() < 1e-9);

  const std::vector<Frame> fr{Frame::planar(0.05, -0.02, 0.3), Frame::planar(0.95, 0.08, -0.2)};
  for (auto order : {ReproductionOrder::GmrThenProduct, ReproductionOrder::ProductThenGmr}) {
    const Reproduction ra = a.reproduce(fr, a.time_grid(), order);
    const Reproduction rb = b.reproduce({moved(fr[0], R, c), moved(fr[1], R, c)}, a.time_grid(), order);
    const Eigen::MatrixXd want = (R * ra.means).colwise() + c;
    CHECK((rb.means - want).cwiseAbs().maxCoeff() < 1e-9);
    for (Eigen::Index t = 0; t < ra.means.cols(); ++t) {
      const Eigen::Map<const Eigen::Matrix2d> Sa(ra.covariances.col(t).data());
      const Eigen::Map<const Eigen::Matrix2d> Sb(rb.covariances.col(t).data());
      REQUIRE((Sb - R * Sa * R.transpose()).norm() < 1e-9 * (1.0 + Sa.norm()));
    }
  }
}

TEST_CASE("reproduction for held-out frames follows the noise-free path", "[tpgmm]") {
  // The path is attached to frame 1 (any pose, any angle); frame 2 is a distractor. Rotations
  // must be undone by A^-1 to explain the data, so the same fit with every A = I must fail.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 0.005);
  auto path_of = [](const Frame& f) {
    Eigen::MatrixXd p(3, 100);
    for (int i = 0; i < 100; ++i) {
      const double s = i / 99.0;
      p.col(i) << 0.01 + 1.99 * s, f.A() * Eigen::Vector2d(0.5 * s, 0.3 * s * s) + f.b();
    }
    return p;
  };
  auto unrotated = [](const Frame& f) { return Frame(Eigen::Matrix2d::Identity(), f.b()); };
  std::vector<Demonstration> demos, identity_demos;
  for (int m = 0; m < 6; ++m) {
    const Frame f1 = Frame::planar(u(rng), u(rng), 3 * u(rng)), f2 = Frame::planar(u(rng), u(rng), 3 * u(rng));
    Eigen::MatrixXd p = path_of(f1);
    for (int i = 0; i < 100; ++i) p.block<2, 1>(1, i) += Eigen::Vector2d(n(rng), n(rng));
    demos.emplace_back(p, std::vector<Frame>{f1, f2});
    identity_demos.emplace_back(p, std::vector<Frame>{unrotated(f1), unrotated(f2)});
  }
  const Frame f1 = Frame::planar(0.3, -0.2, 1.0), f2 = Frame::planar(-0.5, 0.5, 0.0);
  const Eigen::MatrixXd truth = path_of(f1);
  const double bound = 3 * 0.005 + 0.01;
  TPGMM m;
  m.fit(demos, DataLayout::planar());
  const Reproduction r = m.reproduce({f1, f2}, truth.row(0));
  CHECK((r.means - truth.bottomRows(2)).colwise().norm().mean() < bound);
  TPGMM id;
  id.fit(identity_demos, DataLayout::planar());
  const Reproduction ri = id.reproduce({unrotated(f1), unrotated(f2)}, truth.row(0));
  CHECK((ri.means - truth.bottomRows(2)).colwise().norm().mean() > bound);
}

TEST_CASE("a two-frame reproduction starts at frame 1 and ends at frame 2", "[tpgmm]") {
  const auto demos = two_frame_demos(6, 21, 0.005);
  TPGMM m;
  m.fit(demos, DataLayout::planar());
  const Frame f1 = Frame::planar(0.04, -0.05, 0.25), f2 = Frame::planar(1.03, 0.06, -0.35);
  const Reproduction r = m.reproduce({f1, f2}, m.time_grid());
  CHECK((r.means.col(0) - f1.b()).norm() < 0.04);
  CHECK((r.means.col(r.means.cols() - 1) - f2.b()).norm() < 0.04);
}

TEST_CASE("smoothing with weight 0 is exactly the unsmoothed fit, weight 0.5 differs", "[tpgmm][smoothing]") {
  const auto demos = two_frame_demos(4, 5);
  TPGMMOptions off = fixed_iterations(10, 1e-8);
  TPGMMOptions zero = off;
  zero.smoothing = true;
  zero.smoothing_weight = 0.0;
  TPGMMOptions half = zero;
  half.smoothing_weight = 0.5;
  TPGMM a(off), b(zero), c(half);
  a.fit(demos, DataLayout::planar());
  b.fit(demos, DataLayout::planar());
  c.fit(demos, DataLayout::planar());
  CHECK((a.means() - b.means()).norm() < 1e-12);
  CHECK((a.covariances() - b.covariances()).norm() < 1e-12);
  CHECK((a.means() - c.means()).norm() > 1e-6);
  CHECK(c.priors().sum() == Approx(1.0).epsilon(1e-14));
  const Eigen::MatrixXd g = c.responsibilities(demos, 1);
  CHECK(g.rows() == 400);
  CHECK(g.cols() == 4);
  CHECK((g.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-12);
  CHECK((g - a.responsibilities(demos, 1)).norm() > 1e-6);  // smoothing changes them
}

TEST_CASE("smoothing stays finite where plain densities underflow (D = 5, 25 frames)", "[tpgmm][smoothing]") {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Demonstration> demos;
  for (int m = 0; m < 3; ++m) {
    std::vector<Frame> fr;
    for (int p = 0; p < 25; ++p) fr.push_back(Frame::planar(u(rng), u(rng), 3 * u(rng), 0.05));
    Eigen::MatrixXd path(5, 60);
    for (int t = 0; t < 60; ++t) {
      const double s = t / 59.0;
      path.col(t) << 0.01 + 1.99 * s, s + 0.001 * u(rng), 0.3 * s + 0.001 * u(rng), 0.001 * u(rng), s > 0.5;
      path(4, t) += 0.01 * u(rng);
    }
    demos.emplace_back(path, fr);
  }
  TPGMMOptions o = fixed_iterations(3, 1e-6);
  o.smoothing = true;
  TPGMM m(o);
  m.fit(demos, DataLayout::planar({"z", "g"}));
  CHECK(m.means().allFinite());
  CHECK(m.priors().sum() == Approx(1.0).epsilon(1e-14));
  CHECK(m.fit_info().log_likelihood_history.size() == 3);
}

TEST_CASE("k-means initialisation is seeded and reproducible", "[tpgmm][init]") {
  const auto demos = two_frame_demos(4, 9);
  TPGMMOptions o;
  o.init = InitMethod::KMeans;
  o.random_state = 42;
  TPGMM a(o), b(o);
  a.fit(demos, DataLayout::planar());
  b.fit(demos, DataLayout::planar());
  CHECK(a.fit_info().initial_means == b.fit_info().initial_means);
  CHECK(a.means() == b.means());
}

TEST_CASE("time-bin initialisation: equal bins, sample covariance + 1e-4 I, priors by counts", "[tpgmm][init]") {
  // t = 0..9 (10 points, 2 demos) with K = 3: bins [0, 3), [3, 6), [6, 9] -> 3, 3, 4 points each.
  std::vector<Demonstration> demos;
  for (int m = 0; m < 2; ++m) {
    Eigen::MatrixXd p(3, 10);
    for (int i = 0; i < 10; ++i) p.col(i) << i, 0.1 * i * i + m, std::sin(i) - m;
    demos.emplace_back(p, std::vector<Frame>{Frame::planar(0, 0)});
  }
  TPGMMOptions o = fixed_iterations(1, 1e-8);
  o.n_components = 3;
  TPGMM m(o);
  m.fit(demos, DataLayout::planar());
  const auto& f = m.fit_info();
  CHECK(f.initial_priors(0) == Approx(6.0 / 20));
  CHECK(f.initial_priors(2) == Approx(8.0 / 20));
  // Component 2 holds t = 6..9 of both demonstrations.
  Eigen::MatrixXd pts(3, 8);
  pts << demos[0].path.rightCols(4), demos[1].path.rightCols(4);
  const Eigen::Vector3d mean = pts.rowwise().mean();
  const Eigen::MatrixXd c = pts.colwise() - mean;
  const Eigen::Matrix3d S = c * c.transpose() / 7.0 + 1e-4 * Eigen::Matrix3d::Identity();
  CHECK((f.initial_means.col(2) - mean).norm() < 1e-12);
  CHECK((f.initial_covariances.middleCols(6, 3) - S).norm() < 1e-12);
}

TEST_CASE("every bad input to TPGMM gets a typed error naming the problem", "[tpgmm][errors]") {
  const auto demos = two_frame_demos(3, 1);
  const DataLayout L = DataLayout::planar();
  TPGMM m;
  SECTION("fewer than 2 demonstrations") {
    CHECK_THROWS_WITH(m.fit({demos[0]}, L), Contains("at least 2 demonstrations"));
  }
  SECTION("path dims disagree with the layout") {
    CHECK_THROWS_WITH(m.fit(demos, DataLayout::planar({"z"})), Contains("layout (t, x, y, z) has 4"));
  }
  SECTION("NaN in a path") {
    auto d = demos;
    d[1].path(1, 5) = std::nan("");
    CHECK_THROWS_WITH(m.fit(d, L), Contains("demonstrations[1]: path contains NaN"));
  }
  SECTION("frame count differs between demonstrations") {
    auto d = demos;
    d[2].frames.pop_back();
    CHECK_THROWS_WITH(m.fit(d, L), Contains("demonstrations[2] has 1 frames"));
  }
  SECTION("unequal lengths with smoothing") {
    auto d = demos;
    d[1].path = Eigen::MatrixXd(d[1].path.leftCols(50));
    TPGMMOptions o;
    o.smoothing = true;
    CHECK_THROWS_WITH(TPGMM(o).fit(d, L), Contains("equal lengths"));
    CHECK_NOTHROW(m.fit(d, L));  // fine without smoothing
  }
  SECTION("more components than the data support") {
    TPGMMOptions o;
    o.n_components = 200;
    CHECK_THROWS_WITH(TPGMM(o).fit(demos, L), Contains("more than the data support"));
    o.n_components = 1000;
    CHECK_THROWS_WITH(TPGMM(o).fit(demos, L), Contains("only 300 points"));
  }
  SECTION("singular or non-finite frame matrix") {
    CHECK_THROWS_WITH(Frame(Eigen::Matrix2d::Zero(), Eigen::Vector2d::Zero()), Contains("singular"));
    Eigen::Matrix2d A;
    A << 1, 1, 1, 1 + 1e-14;
    CHECK_THROWS_AS(Frame(A, Eigen::Vector2d::Zero()), InvalidInput);
    CHECK_THROWS_WITH(Frame(Eigen::Matrix2d::Identity(), Eigen::Vector2d(0, INFINITY)), Contains("NaN or inf"));
    CHECK_THROWS_AS(Frame(Eigen::MatrixXd::Identity(2, 3), Eigen::Vector2d::Zero()), InvalidInput);
  }
  SECTION("bad options") {
    TPGMMOptions o;
    o.max_iter = 2;
    CHECK_THROWS_WITH(TPGMM{o}, Contains("max_iter"));
    o = TPGMMOptions{};
    o.smoothing_weight = 1.5;
    CHECK_THROWS_WITH(TPGMM{o}, Contains("smoothing_weight"));
    CHECK_THROWS_AS(init_method_from_string("random"), InvalidInput);
  }
  SECTION("using an unfitted model, or reproducing with the wrong frames") {
    CHECK_THROWS_AS(m.reproduce({}, Eigen::RowVectorXd::Zero(3)), NotFittedError);
    m.fit(demos, L);
    CHECK_THROWS_WITH(m.reproduce({Frame::planar(0, 0)}, m.time_grid()), Contains("model has 2"));
    Frame f3(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    CHECK_THROWS_WITH(m.reproduce({f3, f3}, m.time_grid()), Contains("3-D"));
    Eigen::RowVectorXd t = m.time_grid();
    t(3) = NAN;
    CHECK_THROWS_WITH(m.reproduce(demos[0].frames, t), Contains("NaN"));
  }
  SECTION("bad layouts") {
    CHECK_THROWS_WITH(DataLayout({"t", "x", "x"}, "t", {"x"}), Contains("appears twice"));
    CHECK_THROWS_WITH(DataLayout({"t", "x"}, "s", {"x"}), Contains("'s' is not one of"));
    CHECK_THROWS_WITH(DataLayout({"t", "x"}, "t", {"t"}), Contains("cannot also be spatial"));
  }
}

TEST_CASE("3-D frames: rigid invariance with a spatial rotation about a tilted axis", "[tpgmm][invariance]") {
  // Layout (t, x, y, z, g): x-y-z in frames, gripper g passes through untouched.
  const DataLayout L({"t", "x", "y", "z", "g"}, "t", {"x", "y", "z"});
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 0.003);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rot = [](const Eigen::Vector3d& axis, double a) {
    return Eigen::Matrix3d(Eigen::AngleAxisd(a, axis.normalized()));
  };
  std::vector<Demonstration> demos;
  for (int m = 0; m < 4; ++m) {
    const Frame f(rot(Eigen::Vector3d(u(rng), u(rng), 1.0), u(rng)), Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng)));
    Eigen::MatrixXd p(5, 80);
    for (int i = 0; i < 80; ++i) {
      const double s = i / 79.0;
      p.col(i) << 0.01 + 1.99 * s, f.A() * Eigen::Vector3d(0.3 * s, 0.1 * s * s, 0.2 * (1 - s)) + f.b(), s > 0.6 ? 1.0 : 0.0;
      p.block<3, 1>(1, i) += Eigen::Vector3d(n(rng), n(rng), n(rng));
      p(4, i) += n(rng);
    }
    demos.emplace_back(p, std::vector<Frame>{f});
  }
  TPGMMOptions o;
  o.n_components = 3;
  TPGMM a(o);
  a.fit(demos, L);
  const Eigen::Matrix3d R = rot(Eigen::Vector3d(1.0, -2.0, 0.5), 1.3);
  const Eigen::Vector3d c(0.5, 2.0, -1.0);
  std::vector<Demonstration> moved_demos;
  for (const auto& d : demos) {
    Eigen::MatrixXd p = d.path;
    p.middleRows(1, 3) = (R * p.middleRows(1, 3)).colwise() + c;
    moved_demos.emplace_back(p, std::vector<Frame>{Frame(R * d.frames[0].A(), R * d.frames[0].b() + c)});
  }
  TPGMM b(o);
  b.fit(moved_demos, L);
  CHECK((b.means() - a.means()).norm() < 1e-9);
  const Frame f(rot(Eigen::Vector3d(0.2, 0.1, 1.0), 0.4), Eigen::Vector3d(0.1, -0.2, 0.05));
  const Reproduction ra = a.reproduce({f}, a.time_grid());
  const Reproduction rb = b.reproduce({Frame(R * f.A(), R * f.b() + c)}, a.time_grid());
  REQUIRE(ra.means.rows() == 4);  // x, y, z, g
  CHECK((rb.means.topRows(3) - ((R * ra.means.topRows(3)).colwise() + c)).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((rb.means.row(3) - ra.means.row(3)).cwiseAbs().maxCoeff() < 1e-9);  // g untouched
  // The gripper opens and closes where it did in the demonstrations.
  CHECK(ra.means(3, 10) < 0.5);
  CHECK(ra.means(3, 75) > 0.5);
}

TEST_CASE("local data invert scaled and reflected frames (a solve, not a transpose)", "[tpgmm][frames]") {
  const Frame f = Frame::planar(0.4, -1.2, 0.9, 2.5, true);
  const Frame g(Eigen::Matrix2d((Eigen::Matrix2d() << 1.0, 0.7, 0.0, 0.5).finished()), Eigen::Vector2d(-0.3, 0.2));
  Eigen::MatrixXd path(3, 4);
  path << 0.0, 1.0, 2.0, 3.0, 0.1, -0.5, 2.0, 0.0, 0.3, 0.3, -1.0, 4.0;
  const std::vector<Demonstration> demos{Demonstration(path, {f, g}), Demonstration(path * 2.0, {g, f})};
  const auto local = local_data(demos, DataLayout::planar());
  REQUIRE(local.size() == 2);
  for (int m = 0; m < 2; ++m)
    for (int p = 0; p < 2; ++p) {
      const Frame& fr = demos[m].frames[p];
      const Eigen::MatrixXd X = local[p].middleCols(4 * m, 4);
      CHECK((X.row(0) - demos[m].path.row(0)).norm() == 0.0);  // time untouched
      const Eigen::MatrixXd back = (fr.A() * X.bottomRows(2)).colwise() + fr.b();
      CHECK((back - demos[m].path.bottomRows(2)).norm() < 1e-12);
    }
}

TEST_CASE("D = 13 (generic kernels) gives the same EM as the fused kernels would: monotone, normalised", "[tpgmm][em]") {
  // The fused SSE2 passes cover D <= 12; this exercises the generic Eigen path, with an odd N.
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Demonstration> demos;
  for (int m = 0; m < 3; ++m) {
    Eigen::MatrixXd p(13, 51);
    for (int i = 0; i < 51; ++i) {
      const double s = i / 50.0;
      p.col(i) << s, std::sin(3 * s), std::cos(2 * s), s * s, 0.5 * s, -s, std::sin(s), std::cos(s), s * s * s,
          std::sin(5 * s), 1 - s, std::cos(4 * s), std::sqrt(s);
      p.bottomRows(12).col(i) += 0.05 * Eigen::Matrix<double, 12, 1>::NullaryExpr([&] { return n(rng); });
    }
    demos.emplace_back(p, std::vector<Frame>{Frame::planar(0.1 * m, 0.0, 0.3 * m)});
  }
  TPGMMOptions o = fixed_iterations(15, 0.0);
  o.n_components = 3;
  TPGMM m(o);
  m.fit(demos, DataLayout::planar({"a", "b", "c", "d", "e", "f", "g", "h", "i", "j"}));
  const auto& h = m.fit_info().log_likelihood_history;
  for (size_t i = 1; i < h.size(); ++i) REQUIRE(h[i] >= h[i - 1] - 1e-12 * std::abs(h[i - 1]));
  CHECK(m.priors().sum() == Approx(1.0).epsilon(1e-14));
  // Final parameters scored on the training data beat the initial ones.
  CHECK(m.score(demos) > h.front());
}

TEST_CASE("EM at D = 7, 9, 12 (fused kernels) and 13 (generic) matches a point-by-point reference EM", "[tpgmm][em]") {
  // Two frames, N = 3 x 101 (odd: the kernels' one-point tails run too), K = 3; the pass-through
  // dims are smooth profiles with noise, so every covariance is well conditioned and rounding
  // differences stay at rounding level through the iterations.
  const int n_iter = 8;
  const double reg = 1e-6;
  for (int D : {7, 9, 12, 13}) {
    CAPTURE(D);
    std::mt19937 rng(11 + D);
    std::normal_distribution<double> noise(0.0, 0.02);
    std::vector<Demonstration> demos = two_frame_demos(3, 17, 0.01, 101);
    std::vector<std::string> extra;
    for (int d = 3; d < D; ++d) extra.push_back("e" + std::to_string(d));
    for (auto& demo : demos) {
      Eigen::MatrixXd p(D, demo.path.cols());
      p.topRows(3) = demo.path;
      for (Eigen::Index i = 0; i < p.cols(); ++i)
        for (int d = 3; d < D; ++d) p(d, i) = 0.3 * std::sin((d - 1) * demo.path(0, i) + d) + noise(rng);
      demo.path = p;
    }
    const DataLayout layout = DataLayout::planar(extra);
    TPGMMOptions o = fixed_iterations(n_iter, reg);
    o.n_components = 3;
    TPGMM m(o);
    m.fit(demos, layout);

    const auto local = local_data(demos, layout);
    ReferenceEM ref{local, 3, {}, {}, {}};
    ref.init_time_bins();
    const FitInfo& info = m.fit_info();
    CHECK((info.initial_priors - ref.priors).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(max_block_rel_error(info.initial_means, ref.means, 1) < 1e-10);
    CHECK(max_block_rel_error(info.initial_covariances, ref.covs, D) < 1e-10);

    REQUIRE(info.log_likelihood_history.size() == static_cast<size_t>(n_iter));
    for (int it = 0; it < n_iter; ++it) {
      CAPTURE(it);
      const double want = ref.iterate(reg);
      CHECK(std::abs(info.log_likelihood_history[it] - want) <= 1e-10 * std::abs(want));
    }
    CHECK((m.priors() - ref.priors).cwiseAbs().maxCoeff() < 1e-10 * ref.priors.maxCoeff());
    CHECK(max_block_rel_error(m.means(), ref.means, 1) < 1e-10);
    CHECK(max_block_rel_error(m.covariances(), ref.covs, D) < 1e-10);
  }
}
