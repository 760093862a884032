// genlfd::Pose2 against hand-derived compositions.
#include <catch2/catch.hpp>

#include "genlfd/pose.hpp"

using genlfd::Pose2;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("Pose2: composition, inverse and points by hand") {
  const Pose2 a(1.0, 2.0, kPi / 2);
  const Pose2 b(0.5, 0.0, kPi / 4);
  // b's origin (0.5, 0) turned a quarter turn is (0, 0.5); added to a's origin.
  const Pose2 ab = a * b;
  CHECK(ab.x() == Approx(1.0));
  CHECK(ab.y() == Approx(2.5));
  CHECK(ab.theta() == Approx(3 * kPi / 4));
  const Pose2 back = a.inverse() * ab;
  CHECK(back.x() == Approx(0.5));
  CHECK(back.y() == Approx(0.0).margin(1e-15));
  CHECK(back.theta() == Approx(kPi / 4));
  const Eigen::Vector2d p = a * Eigen::Vector2d(0.0, 1.0);  // local +y is world -x
  CHECK(p.x() == Approx(0.0).margin(1e-15));
  CHECK(p.y() == Approx(2.0));
  Eigen::MatrixX2d pts(2, 2);
  pts << 0.0, 1.0, 2.0, 0.0;
  const Eigen::MatrixX2d w = a.transform(pts);
  CHECK(w(0, 0) == Approx(0.0).margin(1e-15));
  CHECK(w(0, 1) == Approx(2.0));
  CHECK(w(1, 0) == Approx(1.0));
  CHECK(w(1, 1) == Approx(4.0));
  CHECK(Pose2(0, 0, 3 * kPi).vector().z() == Approx(kPi));
  CHECK(genlfd::wrap_angle(-kPi) == Approx(kPi));
}
