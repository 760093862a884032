// genlfd keep-outs (keep_out.hpp): the way round the circle against hand-derived tangents and arcs, what is
// left alone (path ends, stretches from above, paths over the object), the leave-one-out
// judgement on hand-built demonstrations with an obstacle in the way of some and a distractor, an
// object beside every path kept out like the obstacle, and the straightening of a detour against
// its hand-built chord (its re-timing: test_timing.cpp).
#include <catch2/catch.hpp>

#include <cmath>

#include "genlfd/errors.hpp"
#include "genlfd/keep_out.hpp"
#include "genlfd/metrics.hpp"

using namespace genlfd;

namespace {

// A straight path along x at height z, from x0 to x1, at y = y0.
Eigen::MatrixXd line(double y0, double z = 0.1, int T = 41, double x0 = -1.0, double x1 = 1.0) {
  Eigen::MatrixXd p(T, 3);
  for (int i = 0; i < T; ++i) p.row(i) << x0 + (x1 - x0) * i / (T - 1), y0, z;
  return p;
}

// Five demonstrations along x; an obstacle on the line in three (the teacher goes round at
// kClear on the -y side, its learnt side), beside it in two. The held-out reproductions run
// straight, as a model that averaged the detours away would.
constexpr double kClear = 0.15;
constexpr double kXs[] = {-0.4, 0.3, 0.0, 0.5, -0.2};
struct Scenes {
  std::vector<Eigen::MatrixXd> demos, held;
  std::vector<Eigen::Vector2d> obstacle;
};
Scenes five_scenes() {
  Scenes s;
  const bool in_way[] = {true, false, true, true, false};
  for (int m = 0; m < 5; ++m) {
    const Eigen::Vector2d c(kXs[m], in_way[m] ? 0.0 : -0.4);
    Eigen::MatrixXd d = line(0.0);
    if (in_way[m]) keep_out(d, c, kClear, INFINITY, Eigen::Vector2d(0.0, -1.0));
    s.demos.push_back(d);
    s.held.push_back(line(0.0));
    s.obstacle.push_back(c);
  }
  return s;
}

}  // namespace

TEST_CASE("keep_out takes a path through the circle the taut way round: tangent, arc, tangent") {
  // The line y = 0.05 from x = -1 to 1 (41 samples) through the circle r = 0.2 about the origin.
  // By hand: from P = (-1, 0.05) the tangent touches the circle where the radius makes
  // acos(r / |P|) = 1.369813 rad with P's direction (pi - 0.049958); over the top (the path's own
  // side, the shorter way) it touches at 3.091634 - 1.369813 = 1.721821 rad and, by symmetry,
  // leaves at pi - 1.721821 = 1.419772 rad towards Q = (1, 0.05). Length: two tangents of
  // sqrt(|P|^2 - r^2) = 0.981071 and the arc 0.2 * 0.302049: 2.022552.
  Eigen::MatrixXd p = line(0.05);
  const Eigen::MatrixXd before = p;
  const int moved = keep_out(p, Eigen::Vector2d::Zero(), 0.2);
  CHECK(moved == 39);  // the whole way, every sample but the ends
  CHECK(p.row(0) == before.row(0));
  CHECK(p.row(40) == before.row(40));
  double length = 0;
  for (int i = 0; i < 41; ++i) {
    CHECK(p.row(i).head<2>().norm() >= 0.2 - 1e-9);  // nowhere inside
    CHECK(p(i, 1) >= 0.05 - 1e-12);                   // round the path's own side (+y)
    if (i > 0) {
      length += (p.row(i) - p.row(i - 1)).head<2>().norm();
      CHECK(p(i, 0) > p(i - 1, 0));  // in order
    }
  }
  // Samples 0.05 apart on the way cut its two corners only by a hair (the arc is 6 cm long).
  CHECK(length == Approx(2.022552).margin(2e-3));
  // The middle sample at the middle of the way, the top of the circle, by symmetry; and a sample on
  // the first tangent: sample 10 is 0.5 along the line, so 0.5 / 2 * 2.022552 along the way.
  CHECK(p(20, 0) == Approx(0.0).margin(1e-9));
  CHECK(p(20, 1) == Approx(0.2).margin(1e-4));
  const Eigen::Vector2d P(-1.0, 0.05), T1 = 0.2 * Eigen::Vector2d(std::cos(1.721821), std::sin(1.721821));
  const Eigen::Vector2d on_tangent = P + (T1 - P).normalized() * (0.25 * 2.022552);
  CHECK((p.row(10).head<2>().transpose() - on_tangent).norm() < 1e-4);  // to the digits above
  CHECK(p.col(2) == before.col(2));  // heights untouched
  // The other side: a path at y = -0.05 goes round below.
  Eigen::MatrixXd q = line(-0.05);
  keep_out(q, Eigen::Vector2d::Zero(), 0.2);
  CHECK(q(20, 1) == Approx(-0.2).margin(1e-4));
  // A side learnt (-y) takes the path at y = +0.05 round below, the way 2.06 m long (within 1.5
  // times the 2.02 m over the top).
  Eigen::MatrixXd r = line(0.05);
  keep_out(r, Eigen::Vector2d::Zero(), 0.2, INFINITY, Eigen::Vector2d(0.0, -1.0));
  CHECK(r(20, 1) == Approx(-0.2).margin(1e-3));
  for (int i = 0; i < 41; ++i) CHECK(r.row(i).head<2>().norm() >= 0.2 - 1e-9);
  // Only the stretch inside and its neighbours (whole_way = false): the samples x = -0.15 .. 0.15
  // lie inside (x^2 + 0.05^2 < 0.04), so those 7 go round, between samples x = -0.2 and 0.2.
  Eigen::MatrixXd s = line(0.05);
  CHECK(keep_out(s, Eigen::Vector2d::Zero(), 0.2, INFINITY, Eigen::Vector2d::Zero(), false) == 7);
  for (int i = 0; i < 41; ++i) {
    if (std::abs(before(i, 0)) > 0.175) CHECK(s.row(i) == before.row(i));
    CHECK(s.row(i).head<2>().norm() >= 0.2 - 1e-9);
  }
}

TEST_CASE("keep_out leaves alone a path beside the circle, over the object, or ending inside it") {
  Eigen::MatrixXd beside = line(0.25);
  CHECK(keep_out(beside, Eigen::Vector2d::Zero(), 0.2) == 0);
  // Over the object: top 0.1 + radius 0.2 is below the path's 0.35.
  Eigen::MatrixXd over = line(0.0, 0.35);
  CHECK(keep_out(over, Eigen::Vector2d::Zero(), 0.2, 0.1) == 0);
  Eigen::MatrixXd under = line(0.01, 0.25);  // below 0.1 + 0.2: kept out
  CHECK(keep_out(under, Eigen::Vector2d::Zero(), 0.2, 0.1) > 0);
  // A path that ends inside (its target beside the object) is the frames' to decide.
  Eigen::MatrixXd ends = line(0.05, 0.1, 21, -1.0, 0.0);
  const Eigen::MatrixXd ends0 = ends;
  CHECK(keep_out(ends, Eigen::Vector2d::Zero(), 0.2) == 0);
  CHECK(ends == ends0);
  CHECK_THROWS_AS(keep_out(ends, Eigen::Vector2d::Zero(), -1.0), InvalidInput);
  CHECK(closest_approach(line(0.3), Eigen::Vector2d(0.0, 0.0)) == Approx(0.3));
  CHECK(std::isinf(closest_approach(line(0.0, 0.5), Eigen::Vector2d::Zero(), 0.2)));  // all above the top
}

TEST_CASE("a path through the centre goes round one side, continuously") {
  Eigen::MatrixXd p = line(0.0);
  keep_out(p, Eigen::Vector2d::Zero(), 0.21);
  for (int i = 1; i < p.rows(); ++i) CHECK((p.row(i).head<2>() - p.row(i - 1).head<2>()).norm() < 0.06);
  int up = 0, down = 0;
  for (int i = 0; i < p.rows(); ++i) (p(i, 1) > 1e-9 ? up : (p(i, 1) < -1e-9 ? down : up)) += std::abs(p(i, 1)) > 1e-9;
  CHECK((up == 0 || down == 0));
  CHECK(up + down == 39);  // the whole way round: every sample but the ends leaves the line
}

TEST_CASE("keep_out leaves a leg back the way the path came out of the way round") {
  // Out from (-1, 0) through the circle to (1, 0), then back to (-1, 0.6): the way round ends
  // where the path turns back (the chord to a later sample would have it run backwards).
  Eigen::MatrixXd p(61, 3);
  for (int i = 0; i <= 40; ++i) p.row(i) << -1.0 + 0.05 * i, 0.0, 0.1;
  for (int i = 41; i < 61; ++i) p.row(i) << 1.0 - 0.1 * (i - 40), 0.03 * (i - 40), 0.1;
  const Eigen::MatrixXd before = p;
  keep_out(p, Eigen::Vector2d::Zero(), 0.2);
  for (int i = 43; i < 61; ++i) CHECK(p.row(i) == before.row(i));
  for (int i = 0; i < 61; ++i) CHECK(p.row(i).head<2>().norm() >= 0.2 - 1e-9);
}

TEST_CASE("KeepOut::world_centre turns the centre with its lead") {
  const KeepOut k{Eigen::Vector2d(0.1, 0.0), 0.2};
  // By hand: R(pi/2) (0.1, 0) = (0, 0.1).
  CHECK(k.world_centre(Eigen::Vector3d(1.0, 2.0, M_PI / 2)).isApprox(Eigen::Vector2d(1.0, 2.1), 1e-12));
}

TEST_CASE("judge_keep_out keeps an object the demonstrations went round, drops one they never met") {
  const auto [demos, held, obstacle] = five_scenes();
  const double clear = kClear;
  const double* xs = kXs;
  std::vector<Eigen::Vector2d> far;
  for (int m = 0; m < 5; ++m) far.emplace_back(xs[m], 2.0);
  const KeepOutEvidence e = judge_keep_out(demos, held, obstacle);
  CHECK(e.kept);
  CHECK(e.radius == Approx(clear));
  CHECK(e.clearance == Approx(clear));
  CHECK(e.in_the_way == std::vector<char>{1, 0, 1, 1, 0});
  CHECK(e.mean_with < e.mean_without);
  // Every detour's closest points lie on its arc, which runs within 0.1 rad of straight below
  // the centre (the obstacles stand off the line's middle, so the tangents touch unevenly).
  CHECK(e.side.y() < -0.99);
  CHECK(std::abs(e.side.x()) < 0.1);
  const KeepOutEvidence d = judge_keep_out(demos, held, far);
  CHECK_FALSE(d.kept);
  CHECK(d.mean_with == Approx(d.mean_without));
  // In the way of one demonstration only: its fold learns radius and side from the others, so no
  // evidence either way, and the object is not kept.
  std::vector<Eigen::MatrixXd> one = demos;
  one[2] = line(0.0);
  one[3] = line(0.0);
  std::vector<Eigen::Vector2d> one_c = obstacle;
  one_c[2] = Eigen::Vector2d(xs[2], -0.4);
  one_c[3] = Eigen::Vector2d(xs[3], -0.4);
  const KeepOutEvidence lone = judge_keep_out(one, held, one_c);
  CHECK(lone.in_the_way == std::vector<char>{1, 0, 0, 0, 0});
  CHECK_FALSE(lone.kept);
  // A low object (top 0.05) under a path at 0.1: nothing beside it to learn.
  CHECK_FALSE(judge_keep_out(demos, held, obstacle, -0.2).kept);
  CHECK_THROWS_AS(judge_keep_out({demos[0], demos[1]}, {held[0], held[1]}, {obstacle[0], obstacle[1]}), InvalidInput);
}

TEST_CASE("judge_keep_out drops a side the teachers did not share for the shorter way") {
  // The obstacle 0.03 off the line, above it in scenes 0, 2, 4 and below in 1, 3; each teacher
  // goes round the shorter way (below when it stands above). Their mean direction points below
  // (three of five), so held to it the straight held-out paths of scenes 1 and 3 would go round
  // the long way (within 1.5 times the short one, so taken), away from their demonstrations; the
  // shorter way matches every demonstration.
  std::vector<Eigen::MatrixXd> demos, held;
  std::vector<Eigen::Vector2d> centres;
  for (int m = 0; m < 5; ++m) {
    const Eigen::Vector2d c(kXs[m], m % 2 == 0 ? 0.03 : -0.03);
    Eigen::MatrixXd d = line(0.0);
    keep_out(d, c, kClear);
    CHECK(d.col(1).sum() * c.y() < 0.0);  // went round the side away from the centre
    demos.push_back(d);
    held.push_back(line(0.0));
    centres.push_back(c);
  }
  const KeepOutEvidence e = judge_keep_out(demos, held, centres);
  CHECK(e.kept);
  CHECK(e.side.isZero());
  // The shorter way reproduces each demonstration's own way round (up to the radius each fold
  // learns from the others), so it beats the straight paths by far.
  CHECK(e.mean_with < 0.2 * e.mean_without);
  // Held to the learnt side, scenes 1 and 3 go round the far side: both worse than straight.
  for (int m : {1, 3}) {
    double r = INFINITY;
    for (int o = 0; o < 5; ++o)
      if (o != m) r = std::min(r, e.demo_approach[o]);
    Eigen::MatrixXd far = held[m];
    keep_out(far, centres[m], r, INFINITY, Eigen::Vector2d(0.0, -1.0));
    CHECK(far.col(1).sum() < 0.0);
    CHECK(metrics::d_total(far.leftCols(2), demos[m].leftCols(2)) > e.error_with[m] + 0.05);
  }
}

TEST_CASE("clearance_like keeps an object beside every path out like the obstacle that was in the way") {
  // The five scenes above: the obstacle (keypoints reaching 0.03 from its centre) is kept with
  // clearance 0.15, gone round at the paths' height 0.1. A second object (reach 0.05) stands
  // beside every path at y = +0.5: no held-out path meets it, so its own judgement has no
  // evidence; kept out like the obstacle, 0.15 beyond its own reach: 0.15 - 0.03 + 0.05 = 0.17.
  const auto [demos, held, obstacle] = five_scenes();
  const KeepOutEvidence o = judge_keep_out(demos, held, obstacle, INFINITY, 0.03);
  REQUIRE(o.kept);
  CHECK(o.pass_height == Approx(0.1));
  std::vector<Eigen::Vector2d> beside, near, flat;
  for (int m = 0; m < 5; ++m) beside.emplace_back(kXs[m], 0.5), near.emplace_back(kXs[m], 0.19);
  const KeepOutEvidence b = judge_keep_out(demos, held, beside, INFINITY, 0.05);
  CHECK_FALSE(b.kept);
  CHECK(b.radius == Approx(0.5));
  CHECK(clearance_like(b, o) == Approx(0.17));
  // Lower than the height the teacher went round at (top 0.08 < 0.1): paths pass over it.
  CHECK(clearance_like(judge_keep_out(demos, held, beside, 0.08, 0.05), o) == 0.0);
  // At y = 0.19 the straight demonstrations pass it at 0.19: outside the 0.17 circle, so kept;
  // with a reach of 0.08 the circle (0.20) would move them, and the teacher showed that passing
  // at 0.19 is safe, so it is not.
  CHECK(clearance_like(judge_keep_out(demos, held, near, INFINITY, 0.05), o) == Approx(0.17));
  CHECK(clearance_like(judge_keep_out(demos, held, near, INFINITY, 0.08), o) == 0.0);
  // Nothing is learnt from an obstacle that was not kept, nor for the obstacle itself.
  CHECK(clearance_like(b, b) == 0.0);
  CHECK(clearance_like(o, o) == 0.0);
  // In the way of one held-out path only. Five straight demonstrations at y = 0 pass an object at
  // (0, 0.2) at 0.2; the held-out paths run at y = -0.22 (0.22 off theirs), but fold 0's at
  // y = 0.18, inside the 0.2 circle: no evidence either way. Keeping it out takes it round the
  // shorter side, -y, nearer its demonstration: not worse, so kept out like the obstacle (0.17,
  // outside every demonstration). At y = 0.22 the shorter side is +y, away from it, worse by more
  // than the standard error (0: the other folds are alike): dropped on evidence, it stays dropped.
  std::vector<Eigen::MatrixXd> straight(5, line(0.0)), beside_held(5, line(-0.22));
  const std::vector<Eigen::Vector2d> up(5, Eigen::Vector2d(0.0, 0.2));
  beside_held[0] = line(0.18);
  const KeepOutEvidence helped = judge_keep_out(straight, beside_held, up, INFINITY, 0.05);
  REQUIRE(helped.in_the_way == std::vector<char>{1, 0, 0, 0, 0});
  CHECK(helped.mean_with < helped.mean_without);
  CHECK(clearance_like(helped, o) == Approx(0.17));
  beside_held[0] = line(0.22);
  const KeepOutEvidence hurt = judge_keep_out(straight, beside_held, up, INFINITY, 0.05);
  REQUIRE(hurt.in_the_way == std::vector<char>{1, 0, 0, 0, 0});
  CHECK(hurt.mean_with > hurt.mean_without + hurt.standard_error);
  CHECK(clearance_like(hurt, o) == 0.0);
  // In the way of two held-out paths and not kept (its keep-out makes them worse; the next test
  // case's set): judged on evidence, so not kept out like anything.
  std::vector<Eigen::MatrixXd> above(5, line(0.16, 0.1, 41, -0.25, 0.25)), below(5, line(-0.155, 0.1, 41, -0.25, 0.25));
  const KeepOutEvidence worse = judge_keep_out(above, below, std::vector<Eigen::Vector2d>(5, Eigen::Vector2d::Zero()));
  REQUIRE_FALSE(worse.kept);
  CHECK(clearance_like(worse, o) == 0.0);
  // Not judged (seen in two scenes): no radius, nothing like anything.
  for (int m = 0; m < 3; ++m) beside[m] = Eigen::Vector2d(NAN, NAN);
  CHECK(clearance_like(judge_keep_out(demos, held, beside, INFINITY, 0.05), o) == 0.0);
}

TEST_CASE("judge_keep_out leaves out the scenes an object was not seen in, as if they were not there") {
  // The five scenes of the first case plus a sixth in which the object was not seen (NaN centre,
  // a partly seen frame): its path went straight through where the object would be. Judged on
  // all six, the evidence is that of the five alone, and the sixth is not in the way.
  auto [demos, held, centres] = five_scenes();
  const KeepOutEvidence five = judge_keep_out(demos, held, centres);
  demos.push_back(line(0.0));
  held.push_back(line(0.0));
  centres.emplace_back(NAN, NAN);
  const KeepOutEvidence six = judge_keep_out(demos, held, centres);
  CHECK(six.kept == five.kept);
  CHECK(six.kept);
  CHECK(six.clearance == Approx(five.clearance));
  CHECK(six.mean_with == Approx(five.mean_with));
  CHECK(six.mean_without == Approx(five.mean_without));
  CHECK(six.standard_error == Approx(five.standard_error));
  CHECK(six.side.isApprox(five.side, 1e-12));
  CHECK(six.in_the_way == std::vector<char>{1, 0, 1, 1, 0, 0});
  CHECK(std::isnan(six.demo_approach[5]));
  CHECK(std::isnan(six.error_with[5]));
  // Seen in two scenes only: no evidence.
  for (int m = 0; m < 3; ++m) centres[m] = Eigen::Vector2d(NAN, NAN);
  const KeepOutEvidence two = judge_keep_out(demos, held, centres);
  CHECK_FALSE(two.kept);
  CHECK(two.in_the_way == std::vector<char>(6, 0));
}

TEST_CASE("judge_keep_out drops a circle the held-out paths entered when keeping them out makes them worse") {
  // Every demonstration passes 0.16 above the object (y = +0.16, x from -0.25 to 0.25); every
  // held-out reproduction runs 0.155 below it, inside the circle no demonstration entered. The way
  // round above, the side learnt, is 0.856 m against 0.500 m below (by hand: tangents of 0.2469 m
  // from the ends, arcs of 2.2606 and 0.0402 rad at 0.16 m), beyond 1.5 times: so they go round
  // below and end up farther from the demonstrations. In the way of all five, yet the keep-out
  // costs more than a standard error (here 0: all folds alike), so it is dropped.
  std::vector<Eigen::MatrixXd> demos, held;
  std::vector<Eigen::Vector2d> centres;
  for (int m = 0; m < 5; ++m) {
    demos.push_back(line(0.16, 0.1, 41, -0.25, 0.25));
    held.push_back(line(-0.155, 0.1, 41, -0.25, 0.25));
    centres.emplace_back(0.0, 0.0);
  }
  const KeepOutEvidence e = judge_keep_out(demos, held, centres);
  CHECK(e.in_the_way == std::vector<char>(5, 1));
  CHECK(e.mean_with > e.mean_without + e.standard_error);
  CHECK_FALSE(e.kept);
}

TEST_CASE("straighten_detour puts a detour round the centre back on its chord, by path length") {
  // A trapezoid round the origin, by hand: (-0.4, 0) -> (-0.1, -0.15) -> (0.1, -0.15) -> (0.4, 0),
  // 10 samples a leg, then a vertical descent at (0.4, 0). Radius 0.15: the stretch within 0.3 of
  // the origin has a chord inside the radius (a detour), and the whole path from (-0.4, 0) runs
  // along the chord to (0.4, 0), which passes through the centre: all of it goes onto that chord.
  Eigen::MatrixXd p(41, 3);
  const Eigen::Vector2d corners[] = {{-0.4, 0.0}, {-0.1, -0.15}, {0.1, -0.15}, {0.4, 0.0}};
  for (int leg = 0; leg < 3; ++leg)
    for (int i = 0; i < 10; ++i) {
      const double f = i / 10.0;
      p.row(leg * 10 + i) << ((1 - f) * corners[leg] + f * corners[leg + 1]).transpose(), 0.1;
    }
  for (int i = 30; i < 41; ++i) p.row(i) << 0.4, 0.0, 0.1 - 0.005 * (i - 30);  // the descent
  const Eigen::MatrixXd before = p;
  const int moved = straighten_detour(p, Eigen::Vector2d::Zero(), 0.15);
  CHECK(moved == 39);
  // Each sample on y = 0 at the fraction of the trapezoid's x-y length it had: legs of
  // sqrt(0.3^2 + 0.15^2) = 0.335410, 0.2 and 0.335410, 0.870820 in all, onto 0.8.
  const double leg = std::hypot(0.3, 0.15), total = 2 * leg + 0.2;
  for (int i = 0; i < 41; ++i) {
    const double along = i <= 10 ? leg * i / 10 : i <= 20 ? leg + 0.2 * (i - 10) / 10
                                               : i <= 30 ? leg + 0.2 + leg * (i - 20) / 10 : total;
    CHECK(p(i, 0) == Approx(-0.4 + 0.8 * along / total).margin(1e-12));
    CHECK(p(i, 1) == Approx(0.0).margin(1e-12));
  }
  CHECK(p.col(2) == before.col(2));
}

TEST_CASE("straighten_detour takes the whole detour, also where it begins beyond twice the radius") {
  // The teacher's way round a block: from (-0.6, 0) to (-0.2, -0.15), along y = -0.15 to
  // (0.2, -0.15), on to (0.6, 0): 10 samples a leg. Radius 0.15, its closest approach (reach 0.3):
  // the stretch within reach runs from x = -0.27 to 0.27 (its chord at y = -0.125, inside the
  // radius), but the detour is the whole polygon, whose chord runs through the centre.
  Eigen::MatrixXd p(31, 3);
  const Eigen::Vector2d corners[] = {{-0.6, 0.0}, {-0.2, -0.15}, {0.2, -0.15}, {0.6, 0.0}};
  for (int leg = 0; leg < 3; ++leg)
    for (int i = 0; i < 10; ++i)
      p.row(leg * 10 + i) << ((1 - i / 10.0) * corners[leg] + i / 10.0 * corners[leg + 1]).transpose(), 0.2;
  p.row(30) << 0.6, 0.0, 0.2;
  CHECK(straighten_detour(p, Eigen::Vector2d::Zero(), 0.15) == 29);
  double length = 0;
  for (int i = 1; i < 31; ++i) length += (p.row(i) - p.row(i - 1)).head<2>().norm();
  CHECK(length == Approx(1.2).margin(1e-12));
  CHECK(p.col(1).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("straighten_detour keeps a lift in place and leaves detours that are not the keep-out's") {
  // A path that lifts at (-0.2, 0) (x-y still), then runs round the origin at 0.12 and on: the
  // lift's samples keep their x-y, because they add no x-y length to the stretch.
  Eigen::MatrixXd p(30, 3);
  for (int i = 0; i < 10; ++i) p.row(i) << -0.2, 0.0, 0.01 * i;
  for (int i = 10; i < 30; ++i) {
    const double a = M_PI - M_PI * (i - 9) / 20.0;
    p.row(i) << 0.2 * std::cos(a), -0.12 * std::sin(a), 0.1;
  }
  const Eigen::MatrixXd before = p;
  CHECK(straighten_detour(p, Eigen::Vector2d::Zero(), 0.13) > 0);
  for (int i = 0; i < 10; ++i) CHECK(p.row(i).isApprox(before.row(i)));
  // Beside the object (the chord stays outside the radius), above it, or all out of reach: untouched.
  Eigen::MatrixXd beside = line(0.2);
  CHECK(straighten_detour(beside, Eigen::Vector2d::Zero(), 0.15) == 0);
  Eigen::MatrixXd over = before;
  CHECK(straighten_detour(over, Eigen::Vector2d::Zero(), 0.13, 0.0) == 0);
  CHECK(over.isApprox(before));
  Eigen::MatrixXd away = line(1.0);
  CHECK(straighten_detour(away, Eigen::Vector2d::Zero(), 0.15) == 0);
  CHECK_THROWS_AS(straighten_detour(away, Eigen::Vector2d::Zero(), -0.1), InvalidInput);
  Eigen::MatrixXd empty(0, 3);
  CHECK_THROWS_AS(straighten_detour(empty, Eigen::Vector2d::Zero(), 0.1), InvalidInput);
}
