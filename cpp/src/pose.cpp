#include "genlfd/pose.hpp"

#include <cmath>

namespace genlfd {

namespace {
}

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // in [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

Eigen::Matrix2d Pose2::rotation() const {
  const double c = std::cos(theta_), s = std::sin(theta_);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

Pose2 Pose2::operator*(const Pose2& b) const {
  const Eigen::Vector2d t = *this * b.translation();
  return {t.x(), t.y(), theta_ + b.theta_};
}

Eigen::MatrixX2d Pose2::transform(const Eigen::MatrixX2d& local) const {
  return (local * rotation().transpose()).rowwise() + translation().transpose();
}

Pose2 Pose2::inverse() const {
  const Eigen::Vector2d t = -(rotation().transpose() * translation());
  return {t.x(), t.y(), -theta_};
}

}  // namespace genlfd
