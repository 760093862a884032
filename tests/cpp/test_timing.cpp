// genlfd re-timings (timing.hpp): a reshaped path timed as a constant-speed teacher would
// (holds kept), and a path re-timed to constant speed, both against hand-derived times.
#include <catch2/catch.hpp>

#include <cmath>

#include "genlfd/errors.hpp"
#include "genlfd/timing.hpp"

using namespace genlfd;

TEST_CASE("retime_reshaped times a reshaped path as a constant-speed teacher would, holds kept") {
  // Seven samples along x, a hold between samples 3 and 4 (the gripper closes: g 0 -> 1). The
  // straightening halved the first two steps: x 0, 1, 2, 3, 3, 4, 5 -> 0, 0.5, 1, 2, 2, 3, 4. By
  // hand: the moving steps' length ratios 0.5, 0.5, 1, 1, 1 sum to 4 over 5 moving steps, so each
  // takes 1.25 times its ratio and the hold its 1: new sample times 0, 0.625, 1.25, 2.5, 3.5,
  // 4.75, 6. Read at 0..6: x 0, 0.8, 1.6, 2.0, 2.4, 3.2, 4.0, the gripper halfway closed at 3.
  Eigen::MatrixXd before(7, 3), after(7, 4);
  const double xb[] = {0, 1, 2, 3, 3, 4, 5}, xa[] = {0, 0.5, 1, 2, 2, 3, 4}, g[] = {0, 0, 0, 0, 1, 1, 1};
  for (int i = 0; i < 7; ++i) before.row(i) << xb[i], 0.1, 0.2, after.row(i) << xa[i], 0.1, 0.2, g[i];
  const Eigen::MatrixXd r = retime_reshaped(before, after);
  const double want_x[] = {0, 0.8, 1.6, 2.0, 2.4, 3.2, 4.0}, want_g[] = {0, 0, 0, 0.5, 1, 1, 1};
  for (int j = 0; j < 7; ++j) {
    CHECK(r(j, 0) == Approx(want_x[j]).margin(1e-12));
    CHECK(r(j, 1) == Approx(0.1).margin(1e-12));
    CHECK(r(j, 3) == Approx(want_g[j]).margin(1e-12));
  }
  // The teacher's constant speed over the straight path: 4 m in 5 moving steps, 0.8 a step
  // (where a step spans the hold, half of it moves).
  CHECK(r(1, 0) - r(0, 0) == Approx(0.8));
  CHECK(r(6, 0) - r(5, 0) == Approx(0.8));
  // A descent (z alone) keeps its share: from (0, 0, 0.2) down to 0.1, then two x steps halved
  // (1 -> 0.5). Ratios 1, 0.5, 0.5 over 3 moving steps: 1.5 times each, new times 0, 1.5, 2.25, 3;
  // read at 1: two thirds down the descent (z 0.2 - 0.1 * 2/3); at 2: x 0.5 * 2/3.
  Eigen::MatrixXd down(4, 3), flat(4, 3);
  down << 0, 0, 0.2, 0, 0, 0.1, 1, 0, 0.1, 2, 0, 0.1;
  flat << 0, 0, 0.2, 0, 0, 0.1, 0.5, 0, 0.1, 1, 0, 0.1;
  const Eigen::MatrixXd d = retime_reshaped(down, flat);
  CHECK(d(1, 2) == Approx(0.2 - 0.1 * 2 / 3.0));
  CHECK(d(1, 0) == Approx(0.0).margin(1e-12));
  CHECK(d(2, 0) == Approx(0.5 * 2 / 3.0));
  CHECK(d(3, 0) == Approx(1.0));
  // Nothing straightened: the path as it was.
  Eigen::MatrixXd same(7, 4);
  same << before, Eigen::VectorXd::Map(g, 7);
  CHECK(retime_reshaped(before, same) == same);
  // Times a training grid (0.01 s apart) instead of sample steps: the same path.
  const Eigen::VectorXd grid = Eigen::VectorXd::LinSpaced(7, 0.01, 0.07);
  CHECK(retime_reshaped(before, after, grid).isApprox(r, 1e-12));
  // Uneven times: x 0, 1, 2 at t 0, 1, 3, the first step halved (0, 0.5, 1.5). Moving time 3 s,
  // new 0.5 * 1 + 1 * 2 = 2.5 s, so 1.2 times each: new times 0, 0.6, 3. At t = 1: a sixth of the
  // way from 0.5 to 1.5.
  Eigen::VectorXd uneven(3);
  uneven << 0.0, 1.0, 3.0;
  Eigen::MatrixXd slow(3, 3), halved(3, 3);
  slow << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  halved << 0, 0, 0, 0.5, 0, 0, 1.5, 0, 0;
  const Eigen::MatrixXd u = retime_reshaped(slow, halved, uneven);
  CHECK(u(1, 0) == Approx(0.5 + 1.0 / 6));
  CHECK(u(2, 0) == Approx(1.5));
  uneven.resize(7);
  uneven << 0.0, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8;
  Eigen::VectorXd back = uneven;
  back(3) = 0.2;
  CHECK_THROWS_AS(retime_reshaped(before, after, back), InvalidInput);
  CHECK_THROWS_AS(retime_reshaped(before, after.topRows(6)), InvalidInput);
  CHECK_THROWS_AS(retime_reshaped(before, after.leftCols(2)), InvalidInput);
}

TEST_CASE("retime_constant_speed puts every sample at its time's share of the 3-D length") {
  // x 0, 1, 3, 6 at t 0..3 (steps 1, 2, 3; length 6), a gripper column 0, 0, 1, 1. At constant
  // speed sample j lies 2j along: x 0, 2, 4, 6; the gripper is read where x is, so at x = 2
  // (halfway from sample 1 to 2) it is 0.5, at x = 4 (a third from 2 to 3) it is 1.
  Eigen::MatrixXd p(4, 4);
  p << 0, 0, 0, 0, 1, 0, 0, 0, 3, 0, 0, 1, 6, 0, 0, 1;
  const Eigen::MatrixXd r = retime_constant_speed(p);
  const double want_x[] = {0, 2, 4, 6}, want_g[] = {0, 0.5, 1, 1};
  for (int j = 0; j < 4; ++j) {
    CHECK(r(j, 0) == Approx(want_x[j]).margin(1e-12));
    CHECK(r(j, 3) == Approx(want_g[j]).margin(1e-12));
  }
  // z counts as x and y do: down 2, then 1 along x (length 3); at t = 1 of 2, 1.5 along: z 0.5.
  Eigen::MatrixXd d(3, 3);
  d << 0, 0, 2, 0, 0, 0, 1, 0, 0;
  const Eigen::MatrixXd rd = retime_constant_speed(d);
  CHECK(rd(1, 2) == Approx(0.5));
  CHECK(rd(1, 0) == Approx(0.0).margin(1e-12));
  // Uneven times: x 0, 1, 2 at t 0, 1, 3; at t = 1 a third of the time has passed, so x = 2/3.
  Eigen::VectorXd uneven(3);
  uneven << 0.0, 1.0, 3.0;
  Eigen::MatrixXd s(3, 3);
  s << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  CHECK(retime_constant_speed(s, uneven)(1, 0) == Approx(2.0 / 3));
  // Already at constant speed (and any time scale): unchanged; a path that does not move: itself.
  CHECK(retime_constant_speed(s).isApprox(s, 1e-12));
  CHECK(retime_constant_speed(s, Eigen::VectorXd::LinSpaced(3, 0.01, 0.03)).isApprox(s, 1e-12));
  const Eigen::MatrixXd still = Eigen::MatrixXd::Constant(3, 4, 0.3);
  CHECK(retime_constant_speed(still) == still);
  // A hold is not kept: the path does not stop (training never chooses this timing for
  // demonstrations that hold). x 0, 1, 1, 2: x 0, 2/3, 4/3, 2.
  Eigen::MatrixXd h(4, 3);
  h << 0, 0, 0, 1, 0, 0, 1, 0, 0, 2, 0, 0;
  const Eigen::MatrixXd rh = retime_constant_speed(h);
  CHECK(rh(1, 0) == Approx(2.0 / 3));
  CHECK(rh(2, 0) == Approx(4.0 / 3));
  // The ends are kept exactly.
  CHECK(r.row(0) == p.row(0));
  CHECK(r.row(3) == p.row(3));
  Eigen::VectorXd back(3);
  back << 0.0, 1.0, 1.0;
  CHECK_THROWS_AS(retime_constant_speed(s, back), InvalidInput);
  CHECK_THROWS_AS(retime_constant_speed(s, Eigen::VectorXd::LinSpaced(4, 0, 1)), InvalidInput);
  CHECK_THROWS_AS(retime_constant_speed(s.leftCols(2)), InvalidInput);
  CHECK_THROWS_AS(retime_constant_speed(s.topRows(1)), InvalidInput);
  Eigen::MatrixXd bad = s;
  bad(1, 1) = NAN;
  CHECK_THROWS_AS(retime_constant_speed(bad), InvalidInput);
  CHECK(timing_from_string("constant-speed") == Timing::ConstantSpeed);
  CHECK(to_string(Timing::AsRegressed) == "as-regressed");
  CHECK_THROWS_AS(timing_from_string("constant"), InvalidInput);
}
