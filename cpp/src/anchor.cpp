#include "genlfd/anchor.hpp"

#include <cmath>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {

namespace {
Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}
}  // namespace

Eigen::Vector2d orientation_free_anchor(const std::vector<Eigen::MatrixXd>& paths,
                                        const std::vector<Eigen::Vector3d>& poses, double floor, double turn) {
  const int M = static_cast<int>(paths.size());
  if (M < 2) throw InvalidInput("anchor: needs at least 2 demonstrations, got " + std::to_string(M));
  if (static_cast<int>(poses.size()) != M)
    throw InvalidInput("anchor: " + std::to_string(M) + " paths but " + std::to_string(poses.size()) + " poses");
  if (!(floor > 0.0) || !std::isfinite(floor))
    throw InvalidInput("anchor: floor must be a positive variance in m^2, got " + std::to_string(floor));
  if (!(turn > 0.0) || !std::isfinite(turn))
    throw InvalidInput("anchor: turn must be a positive angle in radians, got " + std::to_string(turn));
  const Eigen::Index T = paths[0].rows();
  for (int m = 0; m < M; ++m) {
    if (paths[m].rows() != T || paths[m].cols() != 2 || T < 1)
      throw InvalidInput("anchor: paths[" + std::to_string(m) + "] must be (" + std::to_string(T) +
                         " x 2), got (" + std::to_string(paths[m].rows()) + " x " + std::to_string(paths[m].cols()) + ")");
    if (!paths[m].allFinite() || !poses[m].allFinite())
      throw InvalidInput("anchor: demonstration " + std::to_string(m) + " has a value that is not finite");
  }

  std::vector<Eigen::Matrix2d> R(M);
  Eigen::Matrix2d R_mean = Eigen::Matrix2d::Zero();
  for (int m = 0; m < M; ++m) {
    R[m] = rotation(poses[m](2));
    R_mean += R[m] / M;
  }
  // Every R_m - R_mean is a scaled rotation, so the normal matrix is (h + M turn^2) W I: one
  // number says how much the turns tell c apart from the origin (h ~ sum of squared turns).
  double h_per_weight = 0.0;
  for (int m = 0; m < M; ++m) h_per_weight += (R[m] - R_mean).squaredNorm() / 2.0;

  double weights = 0.0;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  Eigen::MatrixXd a(2, M), local(2, M);
  for (Eigen::Index t = 0; t < T; ++t) {
    for (int m = 0; m < M; ++m) {
      a.col(m) = paths[m].row(t).transpose() - poses[m].head<2>();
      local.col(m) = R[m].transpose() * a.col(m);
    }
    const double spread = (local.colwise() - local.rowwise().mean()).squaredNorm() / M;
    const double w = 1.0 / (spread + floor);
    const Eigen::Vector2d a_mean = a.rowwise().mean();
    for (int m = 0; m < M; ++m) g += w * (R[m] - R_mean).transpose() * (a.col(m) - a_mean);
    weights += w;
  }
  return g / (weights * (h_per_weight + M * turn * turn));
}

}  // namespace genlfd
