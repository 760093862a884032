#include "genlfd/camera.hpp"
#include "genlfd/pose.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {
namespace {


std::string fmt(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

std::string fmt_pixel(const Eigen::Vector2d& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ")"; }

void require_finite(double x, const char* what) {
  if (!std::isfinite(x)) throw InvalidInput(std::string("Camera: ") + what + " must be finite, got " + fmt(x));
}

void require_pixel(const Eigen::Vector2d& p) {
  if (!p.allFinite()) throw InvalidInput("Camera: pixel must be finite, got " + fmt_pixel(p));
}

double wrap_pi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  if (a > kPi) a -= 2.0 * kPi;
  return a;
}

}  // namespace

Camera::Camera(const Intrinsics& in, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position,
               double plane_z)
    : intrinsics_(in), rotation_(rotation), position_(position), plane_z_(plane_z) {
  if (!(std::isfinite(in.fx) && in.fx > 0.0) || !(std::isfinite(in.fy) && in.fy > 0.0))
    throw InvalidInput("Camera: focal lengths fx, fy must be finite and > 0 pixels, got fx=" + fmt(in.fx) +
                       ", fy=" + fmt(in.fy));
  require_finite(in.cx, "cx");
  require_finite(in.cy, "cy");
  if (in.width <= 0 || in.height <= 0)
    throw InvalidInput("Camera: image size must be > 0, got width=" + std::to_string(in.width) +
                       ", height=" + std::to_string(in.height));
  if (!rotation.allFinite()) throw InvalidInput("Camera: rotation must be finite");
  const double orth = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = rotation.determinant();
  if (orth > 1e-6 || std::abs(det - 1.0) > 1e-6)
    throw InvalidInput("Camera: rotation must be a proper rotation (R^T R = I, det R = +1, to 1e-6); got "
                       "max |R^T R - I| = " + fmt(orth) + ", det = " + fmt(det) +
                       ". It maps camera-frame vectors (x right, y down, z forward) to the world.");
  if (!position.allFinite()) throw InvalidInput("Camera: position must be finite");
  require_finite(plane_z, "plane_z");
}

Camera Camera::downward_ideal(const DownwardIdealSpec& s) {
  if (!s.position_world.allFinite()) throw InvalidInput("downward_ideal: position_world_m must be finite");
  if (!(std::isfinite(s.distance_to_plane) && s.distance_to_plane > 0.0))
    throw InvalidInput("downward_ideal: distance_to_work_plane_m must be > 0, got " + fmt(s.distance_to_plane));
  if (!(std::isfinite(s.perspective_angle) && s.perspective_angle > 0.0 && s.perspective_angle < kPi))
    throw InvalidInput("downward_ideal: perspective_angle_rad must be in (0, pi), got " + fmt(s.perspective_angle));
  if (s.width <= 0 || s.height <= 0)
    throw InvalidInput("downward_ideal: image size must be > 0, got " + std::to_string(s.width) + " x " +
                       std::to_string(s.height));
  // k = 2 h tan(a/2) / max(W, H) metres per pixel at the plane, and a pinhole's scale there is h / f.
  const double f = std::max(s.width, s.height) / (2.0 * std::tan(s.perspective_angle / 2.0));
  Intrinsics in;
  in.fx = f;
  in.fy = f;
  // The MATLAB formula puts the image centre at 1-based (W/2, H/2).
  in.cx = s.width / 2.0 - 1.0;
  in.cy = s.height / 2.0 - 1.0;
  in.width = s.width;
  in.height = s.height;
  // Camera x (+u) is world -y, camera y (+v) is world -x, so the optical axis is world -z.
  Eigen::Matrix3d r;
  r << 0.0, -1.0, 0.0,
      -1.0, 0.0, 0.0,
       0.0, 0.0, -1.0;
  return Camera(in, r, s.position_world, s.position_world.z() - s.distance_to_plane);
}

Eigen::Vector3d Camera::ray(const Eigen::Vector2d& pixel) const {
  require_pixel(pixel);
  const Eigen::Vector3d c((pixel.x() - intrinsics_.cx) / intrinsics_.fx, (pixel.y() - intrinsics_.cy) / intrinsics_.fy,
                          1.0);
  return (rotation_ * c).normalized();
}

Eigen::Vector3d Camera::pixel_to_plane(const Eigen::Vector2d& pixel, double z) const {
  require_finite(z, "plane height z");
  const Eigen::Vector3d r = ray(pixel);
  const double t = (z - position_.z()) / r.z();
  if (!(std::abs(r.z()) > 1e-12) || !(t > 0.0) || !std::isfinite(t))
    throw InvalidInput("Camera: the ray through pixel " + fmt_pixel(pixel) + " does not meet the plane z = " + fmt(z) +
                       " in front of the camera (camera at z = " + fmt(position_.z()) + ")");
  Eigen::Vector3d p = position_ + t * r;
  p.z() = z;  // exact, whatever the rounding of t
  return p;
}

Eigen::Vector3d Camera::pixel_to_world(const Eigen::Vector2d& pixel, double depth) const {
  require_pixel(pixel);
  if (!(std::isfinite(depth) && depth > 0.0))
    throw InvalidInput("Camera: depth at pixel " + fmt_pixel(pixel) +
                       " must be finite and > 0 metres along the optical axis, got " + fmt(depth));
  const Eigen::Vector3d c(depth * (pixel.x() - intrinsics_.cx) / intrinsics_.fx,
                          depth * (pixel.y() - intrinsics_.cy) / intrinsics_.fy, depth);
  return position_ + rotation_ * c;
}

double Camera::depth_of(const Eigen::Vector3d& point) const {
  if (!point.allFinite()) throw InvalidInput("Camera: world point must be finite");
  return (rotation_.transpose() * (point - position_)).z();
}

Eigen::Vector2d Camera::world_to_pixel(const Eigen::Vector3d& point) const {
  if (!point.allFinite()) throw InvalidInput("Camera: world point must be finite");
  const Eigen::Vector3d c = rotation_.transpose() * (point - position_);
  if (!(c.z() > 1e-12))
    throw InvalidInput("Camera: world point (" + fmt(point.x()) + ", " + fmt(point.y()) + ", " + fmt(point.z()) +
                       ") is not in front of the camera (depth " + fmt(c.z()) + " m)");
  return {intrinsics_.fx * c.x() / c.z() + intrinsics_.cx, intrinsics_.fy * c.y() / c.z() + intrinsics_.cy};
}

Eigen::Matrix2d Camera::plane_jacobian(const Eigen::Vector2d& pixel, double z) const {
  // P(u, v) = C + t d with d = R [(u - cx)/fx, (v - cy)/fy, 1] (not normalised) and
  // t = (z - Cz) / d_z, so dP/du = t (d_u - d d_{u,z} / d_z) with d_u = R e_x / fx.
  (void)pixel_to_plane(pixel, z);  // validates that the plane is in front of the camera
  const Eigen::Vector3d d = rotation_ * Eigen::Vector3d((pixel.x() - intrinsics_.cx) / intrinsics_.fx,
                                                        (pixel.y() - intrinsics_.cy) / intrinsics_.fy, 1.0);
  const double t = (z - position_.z()) / d.z();
  const Eigen::Vector3d du = rotation_.col(0) / intrinsics_.fx;
  const Eigen::Vector3d dv = rotation_.col(1) / intrinsics_.fy;
  const Eigen::Vector3d pu = t * (du - d * (du.z() / d.z()));
  const Eigen::Vector3d pv = t * (dv - d * (dv.z() / d.z()));
  Eigen::Matrix2d j;
  j << pu.x(), pv.x(), pu.y(), pv.y();
  return j;
}

double Camera::keypoint_yaw(const Eigen::Vector2d& pixel, double angle_deg, double z) const {
  require_finite(angle_deg, "keypoint angle");
  const double a = angle_deg * kPi / 180.0;
  const Eigen::Vector2d w = plane_jacobian(pixel, z) * Eigen::Vector2d(std::cos(a), std::sin(a));
  return wrap_pi(std::atan2(w.y(), w.x()));
}

double Camera::yaw_to_keypoint_angle(const Eigen::Vector2d& pixel, double yaw, double z) const {
  require_finite(yaw, "yaw");
  const Eigen::Matrix2d j = plane_jacobian(pixel, z);
  if (!(std::abs(j.determinant()) > 1e-18))
    throw InvalidInput("Camera: the plane z = " + fmt(z) + " is seen edge-on at pixel " + fmt_pixel(pixel));
  const Eigen::Vector2d d = j.inverse() * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  double deg = std::atan2(d.y(), d.x()) * 180.0 / kPi;
  if (deg < 0.0) deg += 360.0;
  if (deg >= 360.0) deg -= 360.0;
  return deg;
}

namespace {
std::string row_prefix(Eigen::Index i) { return "row " + std::to_string(i) + ": "; }
}  // namespace

// The batch versions re-throw with the row so a caller with thousands of points knows which one.
#define GENLFD_ROWWISE(body)                                   \
  try {                                                        \
    body;                                                      \
  } catch (const InvalidInput& e) {                            \
    throw InvalidInput(row_prefix(i) + e.what());              \
  }

Points3 Camera::rays(const Pixels& pixels) const {
  Points3 out(pixels.rows(), 3);
  for (Eigen::Index i = 0; i < pixels.rows(); ++i) GENLFD_ROWWISE(out.row(i) = ray(pixels.row(i).transpose()).transpose());
  return out;
}

Points3 Camera::pixels_to_plane(const Pixels& pixels, double z) const {
  Points3 out(pixels.rows(), 3);
  for (Eigen::Index i = 0; i < pixels.rows(); ++i)
    GENLFD_ROWWISE(out.row(i) = pixel_to_plane(pixels.row(i).transpose(), z).transpose());
  return out;
}

Points3 Camera::pixels_to_world(const Pixels& pixels, const Eigen::VectorXd& depths) const {
  if (depths.size() != pixels.rows())
    throw InvalidInput("Camera: " + std::to_string(pixels.rows()) + " pixels but " + std::to_string(depths.size()) +
                       " depths; give one depth per pixel");
  Points3 out(pixels.rows(), 3);
  for (Eigen::Index i = 0; i < pixels.rows(); ++i)
    GENLFD_ROWWISE(out.row(i) = pixel_to_world(pixels.row(i).transpose(), depths(i)).transpose());
  return out;
}

Pixels Camera::world_to_pixels(const Points3& points) const {
  Pixels out(points.rows(), 2);
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    GENLFD_ROWWISE(out.row(i) = world_to_pixel(points.row(i).transpose()).transpose());
  return out;
}

Eigen::VectorXd Camera::depths_of(const Points3& points) const {
  Eigen::VectorXd out(points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i) GENLFD_ROWWISE(out(i) = depth_of(points.row(i).transpose()));
  return out;
}

Eigen::VectorXd Camera::keypoint_yaws(const Pixels& pixels, const Eigen::VectorXd& angles_deg,
                                      const Eigen::VectorXd& z) const {
  if (angles_deg.size() != pixels.rows() || z.size() != pixels.rows())
    throw InvalidInput("Camera: " + std::to_string(pixels.rows()) + " pixels, " + std::to_string(angles_deg.size()) +
                       " angles and " + std::to_string(z.size()) + " heights; give one of each per keypoint");
  Eigen::VectorXd out(pixels.rows());
  for (Eigen::Index i = 0; i < pixels.rows(); ++i)
    GENLFD_ROWWISE(out(i) = keypoint_yaw(pixels.row(i).transpose(), angles_deg(i), z(i)));
  return out;
}

#undef GENLFD_ROWWISE

}  // namespace genlfd
