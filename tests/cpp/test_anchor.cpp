// orientation_free_anchor on paths built by hand from a known point of a turning object.
#include "genlfd/anchor.hpp"
#include "genlfd/errors.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace genlfd;

namespace {
Eigen::Vector2d turn(double a, const Eigen::Vector2d& v) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

// Demonstration m: a frame at (m/10, 1 - m/10) turned by angle[m]; the path holds the object's
// point c (local) for the first 20 steps (a grasp), then leaves towards a fixed world point.
void make(const std::vector<double>& angles, const Eigen::Vector2d& c, std::vector<Eigen::MatrixXd>& paths,
          std::vector<Eigen::Vector3d>& poses) {
  for (size_t m = 0; m < angles.size(); ++m) {
    const Eigen::Vector2d b(0.1 * m, 1.0 - 0.1 * m);
    const Eigen::Vector2d grasp = b + turn(angles[m], c);
    Eigen::MatrixXd p(40, 2);
    for (int t = 0; t < 40; ++t) {
      const double s = t < 20 ? 0.0 : (t - 19) / 20.0;
      p.row(t) = ((1 - s) * grasp + s * Eigen::Vector2d(0.5, 0.5)).transpose();
    }
    paths.push_back(p);
    poses.emplace_back(b.x(), b.y(), angles[m]);
  }
}
}  // namespace

TEST_CASE("anchor: the held point of a turning object is recovered in its local coordinates") {
  std::vector<Eigen::MatrixXd> paths;
  std::vector<Eigen::Vector3d> poses;
  const Eigen::Vector2d c(0.021, -0.013);
  make({0.3, -2.0, 1.1, 2.9, -0.7}, c, paths, poses);
  const Eigen::Vector2d got = orientation_free_anchor(paths, poses);
  CHECK(got.x() == Approx(c.x()).margin(1e-6));
  CHECK(got.y() == Approx(c.y()).margin(1e-6));
}

TEST_CASE("anchor: zero when the frame never turns, since no turn tells c from the origin") {
  std::vector<Eigen::MatrixXd> paths;
  std::vector<Eigen::Vector3d> poses;
  make({0.4, 0.4, 0.4}, Eigen::Vector2d(0.05, 0.02), paths, poses);
  const Eigen::Vector2d got = orientation_free_anchor(paths, poses);
  CHECK(got.norm() == 0.0);
}

TEST_CASE("anchor: bad input is refused by name") {
  std::vector<Eigen::MatrixXd> paths;
  std::vector<Eigen::Vector3d> poses;
  make({0.1, 1.0}, Eigen::Vector2d(0.01, 0.0), paths, poses);
  CHECK_THROWS_AS(orientation_free_anchor({paths[0]}, {poses[0]}), InvalidInput);  // one demonstration
  CHECK_THROWS_AS(orientation_free_anchor(paths, {poses[0]}), InvalidInput);       // sizes differ
  CHECK_THROWS_AS(orientation_free_anchor(paths, poses, 0.0), InvalidInput);        // floor
  auto nan = paths;
  nan[1](3, 0) = std::nan("");
  CHECK_THROWS_AS(orientation_free_anchor(nan, poses), InvalidInput);
  auto short_path = paths;
  short_path[1] = paths[1].topRows(5);
  CHECK_THROWS_AS(orientation_free_anchor(short_path, poses), InvalidInput);
}
