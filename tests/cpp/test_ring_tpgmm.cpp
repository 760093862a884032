// TP-GMR with rings on hand-made models whose answers are worked out by hand.
#include "genlfd/errors.hpp"
#include "genlfd/ring_tpgmm.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace genlfd;
using Eigen::Vector2d;

namespace {
const Eigen::RowVectorXd kGrid = Eigen::RowVectorXd::LinSpaced(5, 0.4, 2.0);

// P frames, one component each: local mean (1, x, y), covariance I (so GMR gives that mean and
// covariance I at every t).
TPGMM model_with_means(const std::vector<Vector2d>& local) {
  const int P = static_cast<int>(local.size());
  TPGMMOptions o;
  o.n_components = 1;
  Eigen::MatrixXd means(3, P), covs(3, 3 * P);
  for (int p = 0; p < P; ++p) {
    means.col(p) << 1.0, local[p].x(), local[p].y();
    covs.middleCols(3 * p, 3) = Eigen::Matrix3d::Identity();
  }
  return TPGMM::from_parameters(DataLayout::planar(), o, P, Eigen::VectorXd::Ones(1), means, covs, kGrid);
}

// Constant radius r with variance var.
RingModel ring(double r, double var) {
  GMM g;
  g.priors = Eigen::VectorXd::Ones(1);
  g.means = Eigen::MatrixXd(2, 1);
  g.means << 1.0, r;
  g.covariances = Eigen::MatrixXd(2, 2);
  g.covariances << 1.0, 0.0, 0.0, var;
  return RingModel(g);
}

RingTPGMM rings(TPGMM m, std::vector<bool> flags, std::map<int, RingModel> r, SideRule rule = SideRule::NearestPlain) {
  RingTPGMMOptions o;
  o.tpgmm.n_components = 1;
  o.side_rule = rule;
  return RingTPGMM::from_parts(o, std::move(m), std::move(flags), std::move(r));
}

Vector2d at(const Reproduction& r, int t) { return Vector2d(r.means(0, t), r.means(1, t)); }
}  // namespace

TEST_CASE("OF + OLF: a ring with sigma_r -> 0 puts the path on the ring point nearest the OF mean", "[rings]") {
  // OF frame 0 at the origin, mean (0.5, 0); OLF frame 1 at (1, 0), radius 0.3 -> point (0.7, 0).
  const std::vector<Frame> scene{Frame::planar(0, 0), Frame::planar(1, 0)};
  for (double var : {1e-4, 1e-8, 1e-12}) {
    const RingTPGMM m = rings(model_with_means({{0.5, 0}, {0.3, 0}}), {false, true}, {{1, ring(0.3, var)}});
    const Reproduction r = m.reproduce(scene);
    // Product of N((0.5,0), I) and N((0.7,0), var I): (0.7 - 0.5) * 1/(1 + var) from the OF mean.
    for (int t = 0; t < kGrid.size(); ++t) {
      CHECK(r.means(0, t) == Approx(0.5 + 0.2 / (1.0 + var)).epsilon(1e-12));
      CHECK(r.means(1, t) == Approx(0.0).margin(1e-12));
      CHECK(r.covariances(0, t) == Approx(var / (1.0 + var)).epsilon(1e-9));
    }
  }
  const RingTPGMM exact = rings(model_with_means({{0.5, 0}, {0.3, 0}}), {false, true}, {{1, ring(0.3, 1e-14)}});
  CHECK((at(exact.reproduce(scene), 2) - Vector2d(0.7, 0)).norm() < 1e-12);
  // Plain TP-GMR ignores the ring: N((0.5,0), I) x N((1.3,0), I) -> (0.9, 0).
  CHECK((at(exact.reproduce(scene, kGrid, false), 2) - Vector2d(0.9, 0)).norm() < 1e-12);
  // OF mean inside the ring (radius 0.8 around (1, 0)): the near side, (0.2, 0).
  const RingTPGMM inside = rings(model_with_means({{0.5, 0}, {0.3, 0}}), {false, true}, {{1, ring(0.8, 1e-14)}});
  CHECK((at(inside.reproduce(scene), 0) - Vector2d(0.2, 0)).norm() < 1e-12);
}

TEST_CASE("OLF + OLF: crossing rings meet at the point nearer the plain estimate", "[rings]") {
  // Radii 0.6 around (0,0) and (1,0): x = 0.5, y = +-sqrt(0.36 - 0.25).
  const double h = std::sqrt(0.11);
  const std::vector<Frame> scene{Frame::planar(0, 0), Frame::planar(1, 0)};
  const std::map<int, RingModel> r{{0, ring(0.6, 1e-14)}, {1, ring(0.6, 1e-14)}};
  // Plain estimate (0.5, 0.2) -> upper point; (0.5, -0.2) -> lower point.
  const RingTPGMM up = rings(model_with_means({{0.5, 0.2}, {-0.5, 0.2}}), {true, true}, r);
  CHECK((at(up.reproduce(scene), 1) - Vector2d(0.5, h)).norm() < 1e-10);
  const RingTPGMM down = rings(model_with_means({{0.5, -0.2}, {-0.5, -0.2}}), {true, true}, r);
  CHECK((at(down.reproduce(scene), 1) - Vector2d(0.5, -h)).norm() < 1e-10);
  // The original's lower-index rule ignores the task: +90 degrees from frame 0's centre line.
  const RingTPGMM lower = rings(model_with_means({{0.5, -0.2}, {-0.5, -0.2}}), {true, true}, r, SideRule::LowerIndex);
  CHECK((at(lower.reproduce(scene), 1) - Vector2d(0.5, h)).norm() < 1e-10);
  // Renumbering the frames does not move the nearest-plain point.
  const std::vector<Frame> swapped{Frame::planar(1, 0), Frame::planar(0, 0)};
  const RingTPGMM down_swapped = rings(model_with_means({{-0.5, -0.2}, {0.5, -0.2}}), {true, true}, r);
  CHECK((at(down_swapped.reproduce(swapped), 1) - Vector2d(0.5, -h)).norm() < 1e-10);
  // Rings apart (radii 0.3): each ring's facing point, (0.3, 0) and (0.7, 0); equal variances -> (0.5, 0).
  const RingTPGMM apart = rings(model_with_means({{0.5, 0.2}, {-0.5, 0.2}}), {true, true},
                                {{0, ring(0.3, 1e-6)}, {1, ring(0.3, 1e-6)}});
  CHECK((at(apart.reproduce(scene), 3) - Vector2d(0.5, 0)).norm() < 1e-9);
}

TEST_CASE("a single OLF alone: the ring point nearest its own regressed mean", "[rings]") {
  const RingTPGMM m = rings(model_with_means({{0.6, 0.8}}), {true}, {{0, ring(0.5, 1e-14)}});
  CHECK((at(m.reproduce({Frame::planar(0, 0)}), 0) - Vector2d(0.3, 0.4)).norm() < 1e-12);
  // A scaled frame (A = 2 R(90deg)) doubles the world radius; the local mean (0.6, 0.8) maps to
  // (-1.6, 1.2) + b, so the path sits 1.0 m from b towards it.
  const Frame scaled = Frame::planar(1, 1, M_PI / 2, 2.0);
  const Vector2d p = at(m.reproduce({scaled}), 0);
  CHECK((p - Vector2d(1 - 0.8, 1 + 0.6)).norm() < 1e-12);
}

TEST_CASE("z and g pass through the ring frame without x-y cross terms", "[rings]") {
  // (t, x, y, z): frame 1 says z = 0.3 with a large x-z covariance; the ring drops it.
  TPGMMOptions o;
  o.n_components = 1;
  Eigen::MatrixXd means(4, 2), covs(4, 8);
  means.col(0) << 1, 0.5, 0, 0.1;
  means.col(1) << 1, 0.3, 0, 0.3;
  covs.middleCols(0, 4) = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d c1 = Eigen::Matrix4d::Identity();
  c1(1, 3) = c1(3, 1) = 0.9;
  covs.middleCols(4, 4) = c1;
  const TPGMM tp = TPGMM::from_parameters(DataLayout::planar({"z"}), o, 2, Eigen::VectorXd::Ones(1), means, covs, kGrid);
  const RingTPGMM m = rings(tp, {false, true}, {{1, ring(0.3, 1e-14)}});
  const Reproduction r = m.reproduce({Frame::planar(0, 0), Frame::planar(1, 0)});
  CHECK(r.means(0, 0) == Approx(0.7).epsilon(1e-10));
  CHECK(r.means(2, 0) == Approx(0.2).epsilon(1e-10));  // z: mean of 0.1 and 0.3 (unit variances)
}

TEST_CASE("bad ring models and parts are typed errors", "[rings]") {
  CHECK_THROWS_AS(ring(-0.1, 1e-4), InvalidInput);
  CHECK_THROWS_AS(ring(std::numeric_limits<double>::quiet_NaN(), 1e-4), InvalidInput);
  CHECK_THROWS_AS(rings(model_with_means({{0.5, 0}, {0.3, 0}}), {false, true}, {}), InvalidInput);
  CHECK_THROWS_AS(rings(model_with_means({{0.5, 0}, {0.3, 0}}), {false}, {}), InvalidInput);
  CHECK_THROWS_AS(rings(model_with_means({{0.5, 0}}), {false}, {{3, ring(0.1, 1e-4)}}), InvalidInput);
  const RingTPGMM m = rings(model_with_means({{0.5, 0}, {0.3, 0}}), {false, true}, {{1, ring(0.3, 1e-4)}});
  CHECK_THROWS_AS(m.reproduce({Frame::planar(0, 0)}), InvalidInput);
  CHECK_THROWS_AS(RingTPGMM().reproduce({Frame::planar(0, 0)}), NotFittedError);
}

TEST_CASE("the ring density is normalised and peaks on the ring", "[rings]") {
  const RingModel r = ring(0.4, 0.01);
  // Midpoint rule over [-1.5, 1.5]^2.
  const int n = 300;
  const double h = 3.0 / n;
  Eigen::Matrix2Xd pts(2, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) pts.col(i * n + j) << -1.5 + (i + 0.5) * h, -1.5 + (j + 0.5) * h;
  CHECK(r.density(pts, 1.0).sum() * h * h == Approx(1.0).epsilon(1e-4));
  Eigen::Matrix2Xd probe(2, 3);
  probe << 0.4, 0.0, 0.7, 0.0, 0.4, 0.0;
  const Eigen::VectorXd d = r.density(probe, 1.0);
  CHECK(d(0) == Approx(d(1)));  // any angle
  CHECK(d(0) > d(2));
  CHECK(d(2) == Approx(d(0) * std::exp(-0.09 / 0.02)));
}

TEST_CASE("ring model JSON round trip reproduces the same path", "[rings]") {
  const RingTPGMM m = rings(model_with_means({{0.5, 0.2}, {-0.5, 0.2}}), {true, true},
                            {{0, ring(0.6, 1e-6)}, {1, ring(0.6, 1e-6)}});
  const RingTPGMM back = ring_model_from_json(ring_model_to_json(m), "test");
  const std::vector<Frame> scene{Frame::planar(0, 0.1), Frame::planar(1, 0)};
  CHECK((m.reproduce(scene).means - back.reproduce(scene).means).norm() < 1e-12);
  CHECK(back.olf_flags() == m.olf_flags());
  CHECK_THROWS_AS(ring_model_from_json("{\"format\": 1}", "test"), ModelFormatError);
}

TEST_CASE("nearest-previous keeps the side the path started on, nearest-plain follows the plain estimate", "[rings]") {
  // Two components in time: the plain estimate is above the centre line early, below it late.
  TPGMMOptions o;
  o.n_components = 2;
  Eigen::MatrixXd means(3, 4), covs(3, 12);
  means << 0.2, 1.8, 0.2, 1.8,  //
      0.5, 0.5, -0.5, -0.5,     //
      0.2, -0.2, 0.2, -0.2;
  for (int c = 0; c < 4; ++c) {
    covs.middleCols(3 * c, 3) = Eigen::Matrix3d::Identity();
    covs(0, 3 * c) = 0.01;  // sharp in time: each half of t belongs to one component
  }
  const Eigen::RowVectorXd grid = Eigen::RowVectorXd::LinSpaced(11, 0.0, 2.0);
  const TPGMM tp = TPGMM::from_parameters(DataLayout::planar(), o, 2, Eigen::VectorXd::Constant(2, 0.5), means, covs, grid);
  const std::map<int, RingModel> r{{0, ring(0.6, 1e-14)}, {1, ring(0.6, 1e-14)}};
  const std::vector<Frame> scene{Frame::planar(0, 0), Frame::planar(1, 0)};
  const double h = std::sqrt(0.11);
  RingTPGMMOptions opt;
  opt.tpgmm.n_components = 2;
  opt.side_rule = SideRule::NearestPlain;
  const RingTPGMM plain_rule = RingTPGMM::from_parts(opt, tp, {true, true}, r);
  const Reproduction a = plain_rule.reproduce(scene, grid);
  CHECK(a.means(1, 0) == Approx(h).epsilon(1e-9));
  CHECK(a.means(1, 10) == Approx(-h).epsilon(1e-9));
  opt.side_rule = SideRule::NearestPrevious;
  const RingTPGMM previous_rule = RingTPGMM::from_parts(opt, tp, {true, true}, r);
  const Reproduction b = previous_rule.reproduce(scene, grid);
  for (int t = 0; t < 11; ++t) CHECK(b.means(1, t) == Approx(h).epsilon(1e-9));
  CHECK(side_rule_from_string("nearest-previous") == SideRule::NearestPrevious);
  CHECK_THROWS_AS(side_rule_from_string("coin"), InvalidInput);
}

TEST_CASE("of_point: the ring point nearest the OF mean, or nearest the previous step", "[rings]") {
  // OF frame 0 at the origin whose mean moves from (0.5, 0) early to (1, 0.5) late (two components
  // sharp in time); OLF frame 1 at (1, 0) with radius 0.3 and sigma_r -> 0, so the path is the
  // ring point itself.
  TPGMMOptions o;
  o.n_components = 2;
  Eigen::MatrixXd means(3, 4), covs(3, 12);
  means << 0.2, 1.8, 0.2, 1.8,  //
      0.5, 1.0, 0.0, 0.0,       //
      0.0, 0.5, 0.0, 0.0;
  for (int c = 0; c < 4; ++c) {
    covs.middleCols(3 * c, 3) = Eigen::Matrix3d::Identity();
    covs(0, 3 * c) = 0.01;
  }
  const Eigen::RowVectorXd grid = Eigen::RowVectorXd::LinSpaced(11, 0.0, 2.0);
  const TPGMM tp = TPGMM::from_parameters(DataLayout::planar(), o, 2, Eigen::VectorXd::Constant(2, 0.5), means, covs, grid);
  const std::map<int, RingModel> r{{1, ring(0.3, 1e-14)}};
  const std::vector<Frame> scene{Frame::planar(0, 0), Frame::planar(1, 0)};
  RingTPGMMOptions opt;
  opt.tpgmm.n_components = 2;
  CHECK(opt.of_point == OFPoint::NearestPrevious);  // the default (docs/rings.md)
  opt.of_point = OFPoint::NearestMean;
  const Reproduction mean_rule = RingTPGMM::from_parts(opt, tp, {false, true}, r).reproduce(scene, grid);
  // Late: the ray from (1, 0) towards (1, 0.5) meets the ring at (1, 0.3).
  CHECK((at(mean_rule, 10) - Vector2d(1.0, 0.3)).norm() < 1e-9);
  CHECK((at(mean_rule, 0) - Vector2d(0.7, 0.0)).norm() < 1e-9);
  opt.of_point = OFPoint::NearestPrevious;
  const Reproduction previous_rule = RingTPGMM::from_parts(opt, tp, {false, true}, r).reproduce(scene, grid);
  // First step as GENLFD.md 7.1 (no previous step); afterwards the previous point (0.7, 0) projects
  // onto the same ring point, and with sigma_r -> 0 the OF cannot pull it round.
  for (int t = 0; t < 11; ++t) CHECK((at(previous_rule, t) - Vector2d(0.7, 0.0)).norm() < 1e-9);
  CHECK(to_string(OFPoint::NearestMean) == "nearest-mean");
  CHECK(of_point_from_string("nearest-previous") == OFPoint::NearestPrevious);
  CHECK_THROWS_AS(of_point_from_string("nearest"), InvalidInput);
}

namespace {
// One component on (t, r, c, s), t ~ N(1, 1): radius R, c = 1 and s = k (t - 1) in the mean, so
// the mean direction (1, k (t - 1)) is longer than 1 and is clipped back to the unit circle: the
// direction at t is at angle atan(k (t - 1)) from the line towards the reference frame.
DirectionModel arc_direction(double R, double k, double tiny) {
  GMM g;
  g.priors = Eigen::VectorXd::Ones(1);
  g.means = Eigen::MatrixXd(4, 1);
  g.means << 1.0, R, 1.0, 0.0;
  Eigen::Matrix4d c = Eigen::Matrix4d::Zero();
  c(0, 0) = 1.0;
  c(1, 1) = tiny;
  c(2, 2) = tiny;
  c(0, 3) = c(3, 0) = k;     // Sigma_st / Sigma_tt = k
  c(3, 3) = k * k + tiny;    // conditional variance of s: tiny
  g.covariances = c;
  return DirectionModel(g);
}
}  // namespace

TEST_CASE("directed ring: the reproduction of a hand-built case follows a known arc", "[rings][directed]") {
  // OLF frame 0 at b, OF frame 1 one metre away along u = (0.6, 0.8). The OF's Gaussian has
  // covariance I (1 m^2) and the directed ring ~1e-10 m^2, so the product is the directed mean to
  // ~1e-10 m: b + R (cos(th) u + sin(th) u_perp), th = atan(k (t - 1)).
  const double R = 0.3, k = 1.0;
  const Vector2d b(0.2, 0.1), u(0.6, 0.8), v(-0.8, 0.6);
  const Eigen::RowVectorXd grid = Eigen::RowVectorXd::LinSpaced(21, 0.0, 2.0);
  TPGMMOptions o;
  o.n_components = 1;
  Eigen::MatrixXd means(3, 2), covs(3, 6);
  means.col(0) << 1.0, 0.1, 0.0;  // the OLF's own plain Gaussian: replaced by the ring
  means.col(1) << 1.0, -0.5, 0.0;  // the OF's mean, half a metre before it along its x axis
  covs.middleCols(0, 3) = Eigen::Matrix3d::Identity();
  covs.middleCols(3, 3) = Eigen::Matrix3d::Identity();
  const TPGMM tp = TPGMM::from_parameters(DataLayout::planar(), o, 2, Eigen::VectorXd::Ones(1), means, covs, grid);
  RingTPGMMOptions opt;
  opt.tpgmm.n_components = 1;
  CHECK(opt.ring_rule == RingRule::Directed);  // the default (docs/rings.md)
  DirectionModels dirs;
  dirs.emplace(std::make_pair(0, 1), arc_direction(R, k, 1e-10));
  const std::map<int, RingModel> r{{0, ring(R, 1e-10)}};
  const RingTPGMM directed = RingTPGMM::from_parts(opt, tp, {true, false}, r, {}, {}, dirs);
  const std::vector<Frame> scene{Frame::planar(b.x(), b.y()), Frame::planar(b.x() + u.x(), b.y() + u.y(), std::atan2(u.y(), u.x()))};
  const Reproduction a = directed.reproduce(scene, grid);
  for (int t = 0; t < grid.size(); ++t) {
    const double th = std::atan(k * (grid(t) - 1.0));
    const Vector2d expected = b + R * (std::cos(th) * u + std::sin(th) * v);
    CHECK((at(a, t) - expected).norm() < 1e-8);
  }
  // Off the training grid (the direction model is regressed at the query times).
  const Eigen::RowVectorXd half = Eigen::RowVectorXd::Constant(1, 1.5);
  const double th = std::atan(0.5 * k);
  CHECK((at(directed.reproduce(scene, half), 0) - (b + R * (std::cos(th) * u + std::sin(th) * v))).norm() < 1e-8);
  // Rotating the whole scene about the OLF rotates the arc with it.
  const double alpha = 2.0;
  const Eigen::Rotation2Dd rot(alpha);
  const Vector2d ur = rot * u;
  const std::vector<Frame> turned{Frame::planar(b.x(), b.y(), 0.7),
                                  Frame::planar(b.x() + ur.x(), b.y() + ur.y(), std::atan2(ur.y(), ur.x()))};
  const Reproduction c = directed.reproduce(turned, grid);
  for (int t = 0; t < grid.size(); ++t) CHECK((at(c, t) - (b + rot * (at(a, t) - b))).norm() < 1e-8);
  // The point rule on the same ring knows only the distance: the path stays on one ray from the
  // OLF (towards the OF's mean at the first step) instead of sweeping the 90-degree arc.
  opt.ring_rule = RingRule::Point;
  const Reproduction p = RingTPGMM::from_parts(opt, tp, {true, false}, r, {}, {}, dirs).reproduce(scene, grid);
  const Vector2d ray = (at(p, 0) - b).normalized();
  for (int t = 0; t < grid.size(); ++t) CHECK(std::abs((at(p, t) - b).normalized().dot(ray) - 1.0) < 1e-9);
  CHECK((at(a, 0) - b).normalized().dot((at(a, 20) - b).normalized()) == Approx(0.0).margin(1e-8));
  CHECK(ring_rule_from_string("point") == RingRule::Point);
  CHECK(to_string(RingRule::Directed) == "directed");
  CHECK_THROWS_AS(ring_rule_from_string("arc"), InvalidInput);
}

TEST_CASE("directed ring Gaussian: moments of a ring with a known or a uniform direction", "[rings][directed]") {
  DirectionStep s;
  s.radius = 0.5;
  s.radius_var = 0.01;
  const Vector2d b(1, 2), q(1, 4);  // towards +y: u = (0, 1), u_perp = (-1, 0)
  Vector2d mean;
  Eigen::Matrix2d cov;
  // Directions uniform round the frame: E[e] = 0, E[e e^T] = I / 2, so the mean is the frame and
  // the covariance E[r^2] / 2 I = (0.25 + 0.01) / 2 I, whatever the scale of the frame (s = 2: x4).
  s.direction.setZero();
  s.direction_cov = 0.5 * Eigen::Matrix2d::Identity();
  directed_gaussian(s, b, q, 2.0, mean, cov);
  CHECK((mean - b).norm() < 1e-15);
  CHECK((cov - 4 * 0.13 * Eigen::Matrix2d::Identity()).norm() < 1e-12);
  // One known direction (c, s) = (0.6, 0.8) relative to u: the point b + r (0.6 u + 0.8 u_perp)
  // = b + 0.5 (-0.8, 0.6); radial variance sigma_r^2 along it, nothing across.
  s.direction = Vector2d(0.6, 0.8);
  s.direction_cov.setZero();
  directed_gaussian(s, b, q, 1.0, mean, cov);
  const Vector2d radial(-0.8, 0.6);
  CHECK((mean - (b + 0.5 * radial)).norm() < 1e-15);
  CHECK((cov - 0.01 * radial * radial.transpose()).norm() < 1e-15);
  CHECK_THROWS_AS(directed_gaussian(s, b, b, 1.0, mean, cov), InvalidInput);
  CHECK_THROWS_AS(directed_gaussian(s, b, q, 0.0, mean, cov), InvalidInput);
}

TEST_CASE("chance-corrected direction: shorter along the same line, second moment kept", "[rings][directed]") {
  CHECK(to_string(DirectionEstimate::ChanceCorrected) == "chance-corrected");
  CHECK(direction_estimate_from_string("demonstrated") == DirectionEstimate::Demonstrated);
  CHECK_THROWS_AS(direction_estimate_from_string("guessed"), InvalidInput);
  DirectionStep s;
  s.radius = 0.3;
  s.radius_var = 0.02;
  s.direction = Vector2d(0.27, -0.36);  // length 0.45: what five random sides give by chance
  s.direction_cov << 0.3, 0.05, 0.05, 0.4;
  const DirectionStep c = chance_corrected(s, 5);
  const double len = chance_corrected_length(0.45, 5);
  CHECK(len < 0.45);
  CHECK((c.direction - s.direction * (len / 0.45)).norm() < 1e-12);
  const Eigen::Matrix2d second = s.direction_cov + s.direction * s.direction.transpose();
  CHECK((c.direction_cov + c.direction * c.direction.transpose() - second).norm() < 1e-12);
  CHECK(c.radius == s.radius);
  CHECK(c.radius_var == s.radius_var);
  // A direction every demonstration shares is left as it is; no direction stays none.
  s.direction = Vector2d(0.6, 0.8);
  CHECK((chance_corrected(s, 5).direction - s.direction).norm() < 1e-12);
  s.direction.setZero();
  CHECK(chance_corrected(s, 5).direction.norm() == 0.0);
  CHECK_THROWS_AS(chance_corrected(s, 1), InvalidInput);
  CHECK_THROWS_AS(chance_corrected_length(1.5, 5), InvalidInput);
}

TEST_CASE("directed ring models: round trip, version 1 files and bad parts", "[rings][directed]") {
  const Eigen::RowVectorXd grid = Eigen::RowVectorXd::LinSpaced(11, 0.0, 2.0);
  TPGMMOptions o;
  o.n_components = 1;
  Eigen::MatrixXd means(3, 2), covs(3, 6);
  means.col(0) << 1.0, 0.1, 0.0;
  means.col(1) << 1.0, -0.5, 0.0;
  covs.middleCols(0, 3) = Eigen::Matrix3d::Identity();
  covs.middleCols(3, 3) = Eigen::Matrix3d::Identity();
  const TPGMM tp = TPGMM::from_parameters(DataLayout::planar(), o, 2, Eigen::VectorXd::Ones(1), means, covs, grid);
  RingTPGMMOptions opt;
  opt.tpgmm.n_components = 1;
  DirectionModels dirs;
  dirs.emplace(std::make_pair(0, 1), arc_direction(0.3, 1.0, 1e-6));
  const RingTPGMM m = RingTPGMM::from_parts(opt, tp, {true, false}, {{0, ring(0.3, 1e-6)}}, {}, {}, dirs);
  const std::vector<Frame> scene{Frame::planar(0, 0), Frame::planar(1, 0)};
  const std::string text = ring_model_to_json(m);
  const RingTPGMM back = ring_model_from_json(text, "test");
  CHECK(back.options().ring_rule == RingRule::Directed);
  CHECK(back.direction_models().size() == 1);
  CHECK((m.reproduce(scene).means - back.reproduce(scene).means).norm() < 1e-12);

  // A version 1 file (before directed rings) loads with the point rule and reproduces as then.
  nlohmann::json j = nlohmann::json::parse(text);
  j["rings"]["version"] = 1;
  j["rings"].erase("ring_rule");
  j["rings"].erase("direction_models");
  const RingTPGMM old = ring_model_from_json(j.dump(), "v1");
  CHECK(old.options().ring_rule == RingRule::Point);
  RingTPGMMOptions point = opt;
  point.ring_rule = RingRule::Point;
  const RingTPGMM as_point = RingTPGMM::from_parts(point, tp, {true, false}, {{0, ring(0.3, 1e-6)}});
  CHECK((old.reproduce(scene).means - as_point.reproduce(scene).means).norm() == 0.0);

  // Version 2 needs both keys; direction models are validated like ring models.
  nlohmann::json bad = nlohmann::json::parse(text);
  bad["rings"].erase("direction_models");
  CHECK_THROWS_AS(ring_model_from_json(bad.dump(), "bad"), ModelFormatError);
  bad = nlohmann::json::parse(text);
  bad["rings"]["direction_models"][0]["means"][0][1] = -0.2;
  CHECK_THROWS_AS(ring_model_from_json(bad.dump(), "bad"), ModelFormatError);
  bad = nlohmann::json::parse(text);
  bad["rings"]["direction_models"][0]["reference"] = 0;
  CHECK_THROWS_AS(ring_model_from_json(bad.dump(), "bad"), ModelFormatError);
  bad = nlohmann::json::parse(text);
  bad["rings"]["ring_rule"] = "arc";
  CHECK_THROWS_AS(ring_model_from_json(bad.dump(), "bad"), ModelFormatError);
  DirectionModels self;
  self.emplace(std::make_pair(0, 0), arc_direction(0.3, 1.0, 1e-6));
  CHECK_THROWS_AS(RingTPGMM::from_parts(opt, tp, {true, false}, {{0, ring(0.3, 1e-6)}}, {}, {}, self), InvalidInput);
}

TEST_CASE("directed ring: the reference the direction is most concentrated about, then the next", "[rings][directed]") {
  // OLF frame 0 with two references: frame 1 (mean direction (0.5, 0): half the demonstrations'
  // worth of agreement) and frame 2 (mean direction (1, 0): full agreement). Both OF Gaussians
  // are broad (I), the ring tight, so the path is the chosen reference's ring point: towards
  // frame 2 at radius 0.3. With frame 2 on the OLF's origin there is no direction to it: towards
  // frame 1 at 0.3 * 0.5 (the mean position of a half-concentrated direction).
  auto constant = [](double r, double c) {
    GMM g;
    g.priors = Eigen::VectorXd::Ones(1);
    g.means = Eigen::MatrixXd(4, 1);
    g.means << 1.0, r, c, 0.0;
    g.covariances = 1e-10 * Eigen::MatrixXd::Identity(4, 4);
    g.covariances(0, 0) = 1.0;
    return DirectionModel(g);
  };
  const Eigen::RowVectorXd grid = Eigen::RowVectorXd::LinSpaced(5, 0.4, 2.0);
  TPGMMOptions o;
  o.n_components = 1;
  Eigen::MatrixXd means(3, 3), covs(3, 9);
  for (int p = 0; p < 3; ++p) {
    means.col(p) << 1.0, 0.0, 0.0;
    covs.middleCols(3 * p, 3) = Eigen::Matrix3d::Identity();
  }
  const TPGMM tp = TPGMM::from_parameters(DataLayout::planar(), o, 3, Eigen::VectorXd::Ones(1), means, covs, grid);
  RingTPGMMOptions opt;
  opt.tpgmm.n_components = 1;
  DirectionModels dirs;
  dirs.emplace(std::make_pair(0, 1), constant(0.3, 0.5));
  dirs.emplace(std::make_pair(0, 2), constant(0.3, 1.0));
  const RingTPGMM m = RingTPGMM::from_parts(opt, tp, {true, false, false}, {{0, ring(0.3, 1e-10)}}, {}, {}, dirs);
  const Reproduction a = m.reproduce({Frame::planar(0, 0), Frame::planar(1, 0), Frame::planar(0, 1)});
  const Reproduction b = m.reproduce({Frame::planar(0, 0), Frame::planar(1, 0), Frame::planar(0, 0)});
  for (int t = 0; t < grid.size(); ++t) {
    CHECK((at(a, t) - Vector2d(0.0, 0.3)).norm() < 1e-6);
    CHECK((at(b, t) - Vector2d(0.15, 0.0)).norm() < 1e-6);
  }
}

TEST_CASE("ring_frames: either test's held-out evidence gives a ring; the file keeps the rule", "[rings][olf]") {
  // Three demonstrations; the frame turns by +-0.05 rad and the path keeps one world direction,
  // with 3 mm of seeded noise. The thesis criteria see one narrow component along the path
  // (oriented); the turns test has held-out evidence that the path does not turn with the frame.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<Demonstration> demos;
  for (int m = 0; m < 3; ++m) {
    const Frame f = Frame::planar(0.1 * m, -0.05 * m, 0.05 * (m - 1));
    Eigen::MatrixXd path(3, 40);
    for (int t = 0; t < 40; ++t) {
      const double s = (t + 1.0) / 40.0;
      const Vector2d p = Eigen::Rotation2Dd(0.3).toRotationMatrix() * Vector2d(0.05 + 0.5 * s, 0.1 * s * s);
      path.col(t) << 2.0 * s, p.x() + f.b()(0) + noise(rng), p.y() + f.b()(1) + noise(rng);
    }
    demos.emplace_back(path, std::vector<Frame>{f});
  }
  RingTPGMMOptions o;
  o.tpgmm.n_components = 2;
  o.ring_frames = RingFrames::Thesis;
  RingTPGMM thesis(o);
  thesis.fit(demos, DataLayout::planar());
  CHECK(thesis.olf_flags() == std::vector<bool>{false});
  CHECK(thesis.turns_evidence().empty());
  o.ring_frames = RingFrames::ThesisOrTurns;
  RingTPGMM either(o);
  either.fit(demos, DataLayout::planar());
  CHECK_FALSE(either.diagnostics()[0].olf);
  REQUIRE(either.turns_evidence().size() == 1);
  CHECK(either.turns_evidence()[0].gain < 0.0);
  CHECK(either.olf_flags() == std::vector<bool>{true});
  const std::string either_text = ring_model_to_json(either);
  either.fit(demos, DataLayout::planar(), {{0, false}});  // an override wins over both tests
  CHECK(either.olf_flags() == std::vector<bool>{false});

  CHECK(ring_frames_from_string(to_string(RingFrames::Thesis)) == RingFrames::Thesis);
  CHECK(ring_frames_from_string("thesis-or-turns") == RingFrames::ThesisOrTurns);
  CHECK_THROWS_AS(ring_frames_from_string("either"), InvalidInput);
  const std::string text = ring_model_to_json(thesis);
  CHECK(ring_model_from_json(text, "test").options().ring_frames == RingFrames::Thesis);
  // Version 3 files predate the rule: the thesis criteria chose their flags.
  nlohmann::json j = nlohmann::json::parse(either_text);
  CHECK(j["rings"]["ring_frames"] == "thesis-or-turns");
  j["rings"]["version"] = 3;
  j["rings"].erase("ring_frames");
  const RingTPGMM old = ring_model_from_json(j.dump(), "v3");
  CHECK(old.options().ring_frames == RingFrames::Thesis);
  CHECK(old.olf_flags() == std::vector<bool>{true});  // the stored flags, whatever the rule
  j["rings"]["version"] = 4;
  j["rings"]["ring_frames"] = 7;
  CHECK_THROWS_AS(ring_model_from_json(j.dump(), "bad"), ModelFormatError);
}
