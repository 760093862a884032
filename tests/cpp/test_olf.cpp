// The OLF identifier on hand-made components whose criteria are worked out by hand.
#include "genlfd/errors.hpp"
#include "genlfd/olf.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

using namespace genlfd;

namespace {
// A one-frame, one-component (t, x, y) model with the given covariance.
TPGMM one_component(const Eigen::Matrix3d& cov) {
  TPGMMOptions o;
  o.n_components = 1;
  Eigen::VectorXd priors = Eigen::VectorXd::Ones(1);
  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(3, 1);
  Eigen::RowVectorXd grid = Eigen::RowVectorXd::LinSpaced(4, 0.5, 2.0);
  return TPGMM::from_parameters(DataLayout::planar(), o, 1, priors, means, cov, grid);
}
// xy block diag(1, e2) and time-position covariances (cx, cy).
Eigen::Matrix3d cov(double e2, double cx, double cy) {
  Eigen::Matrix3d c;
  c << 1, cx, cy, cx, 1, 0, cy, 0, e2;
  return c;
}
const Eigen::MatrixXd kEven = Eigen::MatrixXd::Ones(8, 1);  // 2 demos x 4 points
const std::vector<int> kLengths{4, 4};
}  // namespace

TEST_CASE("a narrow component stretched along time makes the frame oriented", "[olf]") {
  const auto d = identify_olf(one_component(cov(0.01, 0.05, 0.0)), kEven, kLengths);
  REQUIRE(d.size() == 1);
  REQUIRE(d[0].components.size() == 1);
  const ComponentDiagnostics& c = d[0].components[0];
  CHECK(c.eigen_ratio == Approx(100.0));
  CHECK(c.angle == Approx(0.0).margin(1e-12));
  CHECK(c.covers_all);
  CHECK(c.oriented());
  CHECK_FALSE(d[0].olf);
  // Opposite C_t (angle pi) is aligned too.
  CHECK_FALSE(identify_olf(one_component(cov(0.01, -0.05, 0.0)), kEven, kLengths)[0].olf);
}

TEST_CASE("each criterion alone makes the frame orientation-less", "[olf]") {
  // Wide: e1/e2 = 1/0.2 = 5 < 10.
  auto wide = identify_olf(one_component(cov(0.2, 0.05, 0.0)), kEven, kLengths)[0];
  CHECK(wide.components[0].eigen_ratio == Approx(5.0));
  CHECK_FALSE(wide.components[0].narrow);
  CHECK(wide.olf);
  // Misaligned: C_t = (0.05, 0.006) -> atan(0.12) = 0.1194 rad > 0.1; (0.05, 0.004) -> 0.0798 rad.
  // (v1 is x exactly because the xy block is diagonal.)
  auto off = identify_olf(one_component(cov(0.01, 0.05, 0.006)), kEven, kLengths)[0];
  CHECK(off.components[0].angle == Approx(std::atan(0.12)));
  CHECK(off.olf);
  auto on = identify_olf(one_component(cov(0.01, 0.05, 0.004)), kEven, kLengths)[0];
  CHECK(on.components[0].angle == Approx(std::atan(0.08)));
  CHECK_FALSE(on.olf);
  // Zero C_t: no direction, not aligned, angle NaN.
  auto zero = identify_olf(one_component(cov(0.01, 0.0, 0.0)), kEven, kLengths)[0];
  CHECK(std::isnan(zero.components[0].angle));
  CHECK_FALSE(zero.components[0].aligned);
  CHECK(zero.olf);
  // One demonstration alone: demo 0 holds 4 of 4 + 0.1*4 -> demo 1 holds 0.4 < 0.5 * 4.4 / 2 = 1.1.
  Eigen::MatrixXd lopsided = Eigen::MatrixXd::Ones(8, 1);
  lopsided.bottomRows(4).setConstant(0.1);
  auto one_demo = identify_olf(one_component(cov(0.01, 0.05, 0.0)), lopsided, kLengths)[0];
  CHECK_FALSE(one_demo.components[0].covers_all);
  CHECK(one_demo.olf);
  // 0.3 per point: 1.2 >= 0.5 * 5.2 / 2 = 1.3? no. 0.4 per point: 1.6 >= 1.4, yes.
  lopsided.bottomRows(4).setConstant(0.3);
  CHECK_FALSE(identify_olf(one_component(cov(0.01, 0.05, 0.0)), lopsided, kLengths)[0].components[0].covers_all);
  lopsided.bottomRows(4).setConstant(0.4);
  CHECK(identify_olf(one_component(cov(0.01, 0.05, 0.0)), lopsided, kLengths)[0].components[0].covers_all);
}

TEST_CASE("thresholds are configurable and rotation does not matter", "[olf]") {
  OLFOptions strict;
  strict.eigen_ratio = 200;
  CHECK(identify_olf(one_component(cov(0.01, 0.05, 0.0)), kEven, kLengths, strict)[0].olf);
  OLFOptions loose;
  loose.angle = 0.2;
  CHECK_FALSE(identify_olf(one_component(cov(0.01, 0.05, 0.006)), kEven, kLengths, loose)[0].olf);
  // The same component rotated by 45 degrees: xy = R diag(1, 0.01) R^T, C_t = R (0.05, 0).
  const double c = std::cos(M_PI / 4), s = std::sin(M_PI / 4);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  Eigen::Matrix3d rc = Eigen::Matrix3d::Zero();
  rc(0, 0) = 1;
  rc.block<2, 2>(1, 1) = R * Eigen::Vector2d(1, 0.01).asDiagonal() * R.transpose();
  rc.block<2, 1>(1, 0) = R * Eigen::Vector2d(0.05, 0);
  rc.block<1, 2>(0, 1) = rc.block<2, 1>(1, 0).transpose();
  const auto d = identify_olf(one_component(rc), kEven, kLengths)[0];
  CHECK(d.components[0].eigen_ratio == Approx(100.0));
  CHECK(d.components[0].angle == Approx(0.0).margin(1e-7));
  CHECK_FALSE(d.olf);
  OLFOptions bad;
  bad.eigen_ratio = -1.0;
  CHECK_THROWS_AS(bad.validate(), InvalidInput);
}

TEST_CASE("overrides replace verdicts, a nonexistent frame is an error", "[olf]") {
  const auto d = identify_olf(one_component(cov(0.01, 0.05, 0.0)), kEven, kLengths);
  CHECK(olf_flags(d) == std::vector<bool>{false});
  CHECK(olf_flags(d, {{0, true}}) == std::vector<bool>{true});
  CHECK_THROWS_AS(olf_flags(d, {{1, true}}), InvalidInput);
  CHECK_THROWS_AS(olf_flags(d, {{-1, false}}), InvalidInput);
  CHECK_THROWS_WITH(olf_flags(d, {{3, true}}), Catch::Contains("frame 3"));
  CHECK_THROWS_AS(identify_olf(one_component(cov(0.01, 0.05, 0.0)), Eigen::MatrixXd::Ones(7, 1), kLengths),
                  InvalidInput);
}

namespace {
// Five demonstrations of one planar frame whose angle differs per demonstration; the local path is
// the curve X(s) = (0.05 + 0.5 s, 0.1 s^2), put into the world by `placement(m)` (a rotation), plus
// 3 mm of seeded noise.
std::vector<Demonstration> one_frame_demos(const std::vector<double>& frame_angle, const std::vector<double>& placement) {
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 0.003);
  const int T = 40;
  std::vector<Demonstration> demos;
  for (size_t m = 0; m < frame_angle.size(); ++m) {
    const Frame f = Frame::planar(0.1 * m, -0.05 * m, frame_angle[m]);
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(placement[m]).toRotationMatrix();
    Eigen::MatrixXd path(3, T);
    for (int t = 0; t < T; ++t) {
      const double s = (t + 1.0) / T;
      path(0, t) = 2.0 * s;
      path.block<2, 1>(1, t) = R * Eigen::Vector2d(0.05 + 0.5 * s, 0.1 * s * s) + f.b() +
                               Eigen::Vector2d(noise(rng), noise(rng));
    }
    demos.emplace_back(path, std::vector<Frame>{f});
  }
  return demos;
}
const std::vector<double> kAngles{-0.8, -0.4, 0.0, 0.4, 0.8};
const Eigen::MatrixXd kOne = Eigen::MatrixXd::Ones(5 * 40, 1);  // one component over the whole path
}  // namespace

TEST_CASE("likelihood criterion: a path that turns with the frame makes it oriented", "[olf]") {
  // The path is placed by the frame's own rotation: local positions are the same in every demo.
  const auto ev = identify_olf_likelihood(one_component(cov(0.01, 0.05, 0.0)), one_frame_demos(kAngles, kAngles), kOne);
  REQUIRE(ev.size() == 1);
  CHECK(ev[0].rotates);
  CHECK(ev[0].noise == Approx(0.003).epsilon(0.3));  // the noise scale is found from the data
  CHECK(ev[0].share[0] == Approx(1.0));
  CHECK(ev[0].gain[0] > 0.0);
  CHECK_FALSE(ev[0].olf);
}

TEST_CASE("likelihood criterion: a path fixed in the world while the frame turns is orientation-less", "[olf]") {
  // Same frames, but the path keeps one world direction (0.3 rad): it does not turn with the frame.
  const auto ev = identify_olf_likelihood(one_component(cov(0.01, 0.05, 0.0)),
                                          one_frame_demos(kAngles, std::vector<double>(5, 0.3)), kOne);
  CHECK(ev[0].rotates);
  CHECK(ev[0].gain[0] < 0.0);
  CHECK(ev[0].olf);
}

TEST_CASE("likelihood criterion: a path arriving from every side is orientation-less", "[olf]") {
  // Placement angles spread round the circle, unrelated to the frame's: only the radius repeats.
  const auto ev = identify_olf_likelihood(one_component(cov(0.01, 0.05, 0.0)),
                                          one_frame_demos(kAngles, {0.4, 1.657, 2.913, 4.170, 5.427}), kOne);
  CHECK(ev[0].gain[0] < 0.0);
  CHECK(ev[0].olf);
}

TEST_CASE("likelihood criterion: a frame that never turns is oriented when its axes carry the path", "[olf]") {
  // Orientation cannot be told from world axes here; the oriented model still beats the ring.
  const std::vector<double> fixed(5, 0.5);
  const auto ev = identify_olf_likelihood(one_component(cov(0.01, 0.05, 0.0)), one_frame_demos(fixed, fixed), kOne);
  CHECK_FALSE(ev[0].rotates);
  CHECK_FALSE(ev[0].olf);
}

TEST_CASE("likelihood criterion on dyadic windows: the same verdicts, 2n - 1 windows, log of it to beat", "[olf]") {
  const TPGMM model = one_component(cov(0.01, 0.05, 0.0));
  const auto turns = identify_olf_likelihood(model, one_frame_demos(kAngles, kAngles), kOne, 4);
  const auto fixed = identify_olf_likelihood(model, one_frame_demos(kAngles, std::vector<double>(5, 0.3)), kOne, 4);
  REQUIRE(turns[0].gain.size() == 7u);  // 1 + 2 + 4
  CHECK(turns[0].threshold == Approx(std::log(7.0)));
  CHECK_FALSE(turns[0].olf);
  CHECK(fixed[0].olf);
  // The whole-path window is the sum of its halves (indicator windows, gains add up).
  CHECK(turns[0].gain[0] == Approx(turns[0].gain[1] + turns[0].gain[2]));
  CHECK(turns[0].gain[1] == Approx(turns[0].gain[3] + turns[0].gain[4]));
}

TEST_CASE("likelihood criterion: bad input gets typed errors", "[olf]") {
  const TPGMM model = one_component(cov(0.01, 0.05, 0.0));
  auto demos = one_frame_demos(kAngles, kAngles);
  CHECK_THROWS_AS(identify_olf_likelihood(model, {demos[0]}, Eigen::MatrixXd::Ones(40, 1)), InvalidInput);
  CHECK_THROWS_AS(identify_olf_likelihood(model, demos, Eigen::MatrixXd::Ones(10, 1)), InvalidInput);
  demos[2].path = demos[2].path.leftCols(30).eval();
  CHECK_THROWS_AS(identify_olf_likelihood(model, demos, Eigen::MatrixXd::Ones(190, 1)), InvalidInput);
  CHECK_THROWS_AS(identify_olf_likelihood(TPGMM(), demos, kOne), NotFittedError);
  const auto good = one_frame_demos(kAngles, kAngles);
  CHECK_THROWS_AS(identify_olf_likelihood(model, good, kOne, 3), InvalidInput);   // not a power of 2
  CHECK_THROWS_AS(identify_olf_likelihood(model, good, kOne, 64), InvalidInput);  // more parts than steps
  CHECK(olf_criterion_from_string("likelihood") == OLFCriterion::Likelihood);
  CHECK(to_string(OLFCriterion::Thesis) == "thesis");
  CHECK_THROWS_AS(olf_criterion_from_string("vote"), InvalidInput);
}
