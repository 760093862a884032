// The demonstrations' smoothness (smoothness.hpp): the restricted-likelihood estimate against the
// known scales of simulated paths, and the smoothed path against hand-derived solutions.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <Eigen/QR>

#include "genlfd/errors.hpp"
#include "genlfd/smoothness.hpp"

using namespace genlfd;

namespace {

// A path whose acceleration is white with intensity @p rate (each step's acceleration
// N(0, rate / h), integrated twice), plus white noise of @p noise: time, then @p dims coordinates.
Eigen::MatrixXd simulated(int T, int dims, double h, double rate, double noise, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  Eigen::MatrixXd p(T, 1 + dims);
  for (int d = 0; d < dims; ++d) {
    double x = 0, v = 0.3;
    for (int i = 0; i < T; ++i) {
      p(i, 0) = h * i;
      p(i, 1 + d) = x + noise * n01(rng);
      x += v * h;
      v += std::sqrt(rate / h) * n01(rng) * h;
    }
  }
  return p;
}

}  // namespace

TEST_CASE("estimate_smoothness recovers the noise and the acceleration rate of simulated paths") {
  std::mt19937 rng(7);
  for (const auto& [rate, noise] : {std::pair{0.4, 0.01}, std::pair{4.0, 0.002}}) {
    std::vector<Eigen::MatrixXd> paths;
    for (int m = 0; m < 10; ++m) paths.push_back(simulated(300, 2, 0.01, rate, noise, rng));
    const auto s = estimate_smoothness(paths);
    REQUIRE(s.has_value());
    CHECK(s->noise_sd == Approx(noise).epsilon(0.05));
    CHECK(s->acceleration_rate == Approx(rate).epsilon(0.3));
  }
}

TEST_CASE("estimate_smoothness: uneven steps, still coordinates and what cannot be learnt") {
  std::mt19937 rng(3);
  std::vector<Eigen::MatrixXd> paths;
  for (int m = 0; m < 6; ++m) paths.push_back(simulated(200, 2, 0.01, 1.0, 0.005, rng));
  const auto base = estimate_smoothness(paths);
  REQUIRE(base.has_value());
  // A coordinate that never moves (a photo's z) changes nothing.
  std::vector<Eigen::MatrixXd> with_z;
  for (const auto& p : paths) {
    Eigen::MatrixXd q(p.rows(), 4);
    q << p, Eigen::VectorXd::Constant(p.rows(), 0.7);
    with_z.push_back(q);
  }
  const auto z = estimate_smoothness(with_z);
  REQUIRE(z.has_value());
  CHECK(z->noise_sd == Approx(base->noise_sd).epsilon(1e-9));
  CHECK(z->acceleration_rate == Approx(base->acceleration_rate).epsilon(1e-9));
  // Paths of other lengths and time grids pool with the rest (each grid is factorised once): the
  // noise is still found.
  std::vector<Eigen::MatrixXd> mixed = paths;
  for (size_t m = 0; m < mixed.size(); m += 2) mixed[m] = Eigen::MatrixXd(mixed[m].topRows(120));
  mixed[1].col(0) *= 1.5;  // a slower teacher, as another grid
  const auto pooled = estimate_smoothness(mixed);
  REQUIRE(pooled.has_value());
  CHECK(pooled->noise_sd == Approx(base->noise_sd).epsilon(0.1));
  // Time in other units: the rate scales as length^2 / time^3, the noise not at all.
  std::vector<Eigen::MatrixXd> ms;
  for (auto p : paths) ms.push_back((p.col(0) *= 1000, p));
  const auto slow = estimate_smoothness(ms);
  REQUIRE(slow.has_value());
  CHECK(slow->noise_sd == Approx(base->noise_sd).epsilon(1e-6));
  CHECK(slow->acceleration_rate == Approx(base->acceleration_rate * 1e-9).epsilon(1e-6));
  // Lines in t, still paths, and paths too short have nothing to learn.
  Eigen::MatrixXd line(50, 3);
  for (int i = 0; i < 50; ++i) line.row(i) << 0.02 * i, 0.1 + 0.3 * 0.02 * i, -0.05 * 0.02 * i;
  CHECK_FALSE(estimate_smoothness({line, line}).has_value());
  Eigen::MatrixXd still = line;
  still.rightCols(2).setConstant(0.4);
  CHECK_FALSE(estimate_smoothness({still}).has_value());
  CHECK_FALSE(estimate_smoothness({line.topRows(2)}).has_value());
  CHECK_FALSE(estimate_smoothness({}).has_value());
  // White noise about a line: no motion to tell from the noise.
  std::normal_distribution<double> n01;
  Eigen::MatrixXd noisy = line;
  for (int i = 0; i < 50; ++i) noisy(i, 1) += 0.01 * n01(rng), noisy(i, 2) += 0.01 * n01(rng);
  CHECK_FALSE(estimate_smoothness({noisy, noisy}).has_value());
}

TEST_CASE("estimate_smoothness refuses bad paths by name") {
  Eigen::MatrixXd p(5, 2);
  p << 0, 0, 1, 1, 2, 4, 3, 9, 4, 16;
  Eigen::MatrixXd back = p;
  back(3, 0) = 1.5;
  CHECK_THROWS_WITH(estimate_smoothness({p, back}), Catch::Contains("path 1") && Catch::Contains("ascend"));
  Eigen::MatrixXd nan = p;
  nan(2, 1) = std::nan("");
  CHECK_THROWS_AS(estimate_smoothness({nan}), InvalidInput);
  CHECK_THROWS_WITH(estimate_smoothness({p, Eigen::MatrixXd::Zero(5, 3)}), Catch::Contains("columns"));
  CHECK_THROWS_AS(estimate_smoothness({p.leftCols(1)}), InvalidInput);
}

TEST_CASE("smooth_path: the hand-solved three-step case, lines kept, tight Gaussians pin the path") {
  // T = 3, D = 1, unit steps and variances, rate 1: minimise |x - m|^2 + (x0 - 2 x1 + x2)^2, so
  // x = m - d (d.m) / (1 + d.d) with d = (1, -2, 1): m = (0, 1, 0) gives (2, 3, 2) / 7.
  Eigen::MatrixXd m(1, 3), cov = Eigen::MatrixXd::Ones(1, 3);
  m << 0, 1, 0;
  const Eigen::VectorXd t = Eigen::Vector3d(0, 1, 2);
  const Eigen::MatrixXd x = smooth_path(m, cov, t, {0.0, 1.0});
  CHECK(x(0, 0) == Approx(2.0 / 7));
  CHECK(x(0, 1) == Approx(3.0 / 7));
  CHECK(x(0, 2) == Approx(2.0 / 7));
  // Uneven steps, 2-D, wide Gaussians: a path that is a line in t costs the prior nothing.
  const int T = 40;
  Eigen::VectorXd when(T);
  for (int i = 0; i < T; ++i) when(i) = 0.01 * i + 0.002 * (i % 3);
  Eigen::MatrixXd line(2, T), wide(4, T);
  for (int i = 0; i < T; ++i) {
    line.col(i) << 0.5 + 2 * when(i), -1 + 0.3 * when(i);
    wide.col(i) << 1.0, 0.2, 0.2, 2.0;
  }
  CHECK((smooth_path(line, wide, when, {0.0, 1.0}) - line).cwiseAbs().maxCoeff() < 1e-9);
  // A zigzag under wide Gaussians and a stiff prior comes out nearly straight; under tight ones
  // it stays where it is.
  Eigen::MatrixXd zig = line;
  for (int i = 0; i < T; ++i) zig(1, i) += (i % 2 ? 0.01 : -0.01);
  const Eigen::MatrixXd flat = smooth_path(zig, wide, when, {0.0, 1e-2});
  // A line in t: the least-squares line through it leaves no residual (the zigzag's was 1 cm).
  Eigen::MatrixXd basis(T, 2);
  basis << Eigen::VectorXd::Ones(T), when;
  for (int d = 0; d < 2; ++d) {
    const Eigen::VectorXd y = flat.row(d).transpose();
    const Eigen::VectorXd fit = basis * basis.colPivHouseholderQr().solve(y);
    CHECK((y - fit).cwiseAbs().maxCoeff() < 1e-5);
  }
  const Eigen::MatrixXd tight = wide * 1e-12;
  CHECK((smooth_path(zig, tight, when, {0.0, 1.0}) - zig).cwiseAbs().maxCoeff() < 1e-6);
  // Fewer than three steps: the means.
  CHECK(smooth_path(m.leftCols(2), cov.leftCols(2), t.head(2), {0.0, 1.0}) == m.leftCols(2));
}

TEST_CASE("smooth_path refuses bad input") {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2, 4), cov = Eigen::MatrixXd::Ones(4, 4);
  const Eigen::VectorXd t = Eigen::Vector4d(0, 1, 2, 3);
  CHECK_THROWS_AS(smooth_path(m, cov.topRows(3), t, {0.0, 1.0}), InvalidInput);
  CHECK_THROWS_AS(smooth_path(m, cov, t.head(3), {0.0, 1.0}), InvalidInput);
  CHECK_THROWS_WITH(smooth_path(m, cov, t, {0.0, 0.0}), Catch::Contains("rate"));
  CHECK_THROWS_WITH(smooth_path(m, cov, Eigen::Vector4d(0, 1, 1, 3), {0.0, 1.0}), Catch::Contains("ascend"));
  m(0, 1) = std::nan("");
  CHECK_THROWS_WITH(smooth_path(m, cov, t, {0.0, 1.0}), Catch::Contains("finite"));
}
