// genlfd keep-outs (keep_out.hpp): the push onto the circle against hand-derived arcs, what is
// left alone (path ends, stretches from above, paths over the object), the leave-one-out
// judgement on hand-built demonstrations with an obstacle in the way of some and a distractor, and
// the straightening of a detour against its hand-built chord.
#include <catch2/catch.hpp>

#include <cmath>

#include "genlfd/errors.hpp"
#include "genlfd/keep_out.hpp"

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

TEST_CASE("keep_out moves a stretch inside the circle onto the minor arc, in order, on the side it runs") {
  Eigen::MatrixXd p = line(0.05);
  const Eigen::MatrixXd before = p;
  const int moved = keep_out(p, Eigen::Vector2d::Zero(), 0.2);
  // By hand: samples at x = -0.15 .. 0.15 (step 0.05) lie inside (x^2 + 0.05^2 < 0.04): 7 of them.
  CHECK(moved == 7);
  double angle = M_PI;
  for (int i = 0; i < p.rows(); ++i) {
    const double x = before(i, 0);
    if (x * x + 0.0025 < 0.04 - 1e-12) {
      CHECK(p.row(i).head<2>().norm() == Approx(0.2));  // on the circle
      CHECK(p(i, 1) > 0.05);                            // round the path's own side (+y)
      const double a = std::atan2(p(i, 1), p(i, 0));
      CHECK(a < angle);  // in order along the arc, from the entry (x < 0) to the exit
      angle = a;
    } else {
      CHECK(p.row(i) == before.row(i));
    }
  }
  CHECK(p(20, 0) == Approx(0.0).margin(1e-12));  // the middle sample at the arc's middle, by symmetry
  CHECK(p.col(2) == before.col(2));              // heights untouched
  // The other side: a path at y = -0.05 goes round below.
  Eigen::MatrixXd q = line(-0.05);
  keep_out(q, Eigen::Vector2d::Zero(), 0.2);
  CHECK(q(20, 1) == Approx(-0.2));
  // A side learnt (-y) takes the path at y = +0.05 round below, the long way.
  Eigen::MatrixXd r = line(0.05);
  keep_out(r, Eigen::Vector2d::Zero(), 0.2, INFINITY, Eigen::Vector2d(0.0, -1.0));
  CHECK(r(20, 1) == Approx(-0.2));
  for (int i = 15; i <= 25; ++i) CHECK(r.row(i).head<2>().norm() >= 0.2 - 1e-12);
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
  for (int i = 1; i < p.rows(); ++i) CHECK((p.row(i).head<2>() - p.row(i - 1).head<2>()).norm() < 0.22);
  int up = 0, down = 0;
  for (int i = 0; i < p.rows(); ++i) (p(i, 1) > 1e-9 ? up : (p(i, 1) < -1e-9 ? down : up)) += std::abs(p(i, 1)) > 1e-9;
  CHECK((up == 0 || down == 0));
  CHECK(up + down == 9);  // x = -0.2 .. 0.2 (step 0.05) lie inside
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
  CHECK(e.side.y() < -0.99);  // every detour's closest point lies straight below its centre
  CHECK(e.side.x() == Approx(0.0).margin(1e-9));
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
  // Every demonstration passes 0.16 above the object (y = +0.16); every held-out reproduction
  // runs 0.08 below it, inside the circle no demonstration entered. Pushed out on the shorter arc
  // (below; the upper one is twice as long), the held-out paths end up farther from the
  // demonstrations: in the way of all five, yet the keep-out costs more than a standard error
  // (here 0: all folds alike), so it is dropped.
  std::vector<Eigen::MatrixXd> demos, held;
  std::vector<Eigen::Vector2d> centres;
  for (int m = 0; m < 5; ++m) {
    demos.push_back(line(0.16));
    held.push_back(line(-0.08));
    centres.emplace_back(0.1 * m - 0.2, 0.0);
  }
  const KeepOutEvidence e = judge_keep_out(demos, held, centres);
  CHECK(e.in_the_way == std::vector<char>(5, 1));
  CHECK(e.mean_with > e.mean_without + e.standard_error);
  CHECK_FALSE(e.kept);
}

TEST_CASE("straighten_detour puts a detour round the centre back on its chord, by path length") {
  // A trapezoid round the origin, by hand: (-0.4, 0) -> (-0.1, -0.15) -> (0.1, -0.15) -> (0.4, 0),
  // 10 samples a leg, then a vertical descent at (0.4, 0). Radius 0.15, so the detour is what lies
  // within 0.3 of the origin: from (-0.4, 0)'s leg, where it crosses 0.3, to the matching point of
  // the last leg; the chord between them runs along y ~ -0.1 (inside the radius: straightened).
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
  CHECK(moved > 0);
  // Every sample within the reach lies on the segment between the stretch's end samples, in
  // order, at the fraction of the stretch's x-y length it had; z is kept.
  int first = -1, last = -1;
  for (int i = 0; i < 41; ++i)
    if (before.row(i).head<2>().norm() < 0.3) {
      if (first < 0) first = i;
      last = i;
    }
  REQUIRE(first > 0);
  REQUIRE(last < 30);
  CHECK(moved == last - first - 1);
  const Eigen::Vector2d a = before.row(first).head<2>().transpose(), b = before.row(last).head<2>().transpose();
  std::vector<double> along{0.0};
  for (int i = first + 1; i <= last; ++i)
    along.push_back(along.back() + (before.row(i) - before.row(i - 1)).head<2>().norm());
  for (int i = first; i <= last; ++i) {
    const double f = along[static_cast<size_t>(i - first)] / along.back();
    CHECK((p.row(i).head<2>().transpose() - ((1 - f) * a + f * b)).norm() < 1e-12);
  }
  CHECK(p.col(2).isApprox(before.col(2)));
  CHECK(p.topRows(first + 1).isApprox(before.topRows(first + 1)));
  CHECK(p.bottomRows(41 - last).isApprox(before.bottomRows(41 - last)));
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
