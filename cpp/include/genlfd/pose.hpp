#pragma once
/// @file pose.hpp
/// A rigid motion of the work plane, SE(2): where a frame sits (x, y metres, theta radians,
/// counter-clockwise about +z). The one pose type of the library: task-model frames, anchors,
/// group offsets and the simulator's scoring compose poses with it, in C++ and (bound as
/// genlfd.Pose2) in Python. Like Sophus' SE2: `a * b` is b expressed in a's frame mapped to the
/// world, `a.inverse() * b` is b seen from a.

#include <Eigen/Core>

namespace genlfd {

/// pi, once for the library (M_PI is not standard C++17).
inline constexpr double kPi = 3.14159265358979323846;

/// The angle in (-pi, pi].
double wrap_angle(double a);

class Pose2 {
public:
  Pose2() = default;
  Pose2(double x, double y, double theta) : x_(x), y_(y), theta_(theta) {}
  /// From (x, y, theta).
  explicit Pose2(const Eigen::Vector3d& v) : Pose2(v.x(), v.y(), v.z()) {}

  double x() const { return x_; }
  double y() const { return y_; }
  double theta() const { return theta_; }
  Eigen::Vector2d translation() const { return {x_, y_}; }
  Eigen::Matrix2d rotation() const;
  /// (x, y, theta) with theta wrapped to (-pi, pi].
  Eigen::Vector3d vector() const { return {x_, y_, wrap_angle(theta_)}; }

  /// The composition: this pose's frame, then @p b within it.
  Pose2 operator*(const Pose2& b) const;
  /// A point given in this frame, in the world.
  Eigen::Vector2d operator*(const Eigen::Vector2d& local) const { return translation() + rotation() * local; }
  /// Many points (n, 2) given in this frame, in the world.
  Eigen::MatrixX2d transform(const Eigen::MatrixX2d& local) const;
  Pose2 inverse() const;

private:
  double x_ = 0.0, y_ = 0.0, theta_ = 0.0;
};

}  // namespace genlfd
