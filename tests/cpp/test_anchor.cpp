// orientation_free_anchor on paths built by hand from a known point of a turning object.
#include "genlfd/anchor.hpp"
#include "genlfd/errors.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>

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
  const std::vector<double> angles{0.3, -2.0, 1.1, 2.9, -0.7};
  make(angles, c, paths, poses);
  // With the prior switched (almost) off, c: the held times pin it (the transport, weighted down
  // by its spread, pulls it by well under a micrometre).
  const Eigen::Vector2d exact = orientation_free_anchor(paths, poses, 1e-6, 1e-9);
  CHECK(exact.x() == Approx(c.x()).margin(1e-6));
  CHECK(exact.y() == Approx(c.y()).margin(1e-6));
  // With the default prior (5 degrees), shrunk by h / (h + M turn^2), h = M (1 - |mean exp(i a)|^2).
  std::complex<double> mean(0.0, 0.0);
  for (double a : angles) mean += std::polar(1.0, a) / double(angles.size());
  const double M = angles.size(), h = M * (1.0 - std::norm(mean)), turn = 5.0 * M_PI / 180.0;
  const Eigen::Vector2d got = orientation_free_anchor(paths, poses);
  CHECK(got.x() == Approx(exact.x() * h / (h + M * turn * turn)).margin(1e-12));
  CHECK(got.y() == Approx(exact.y() * h / (h + M * turn * turn)).margin(1e-12));
}

TEST_CASE("anchor: a frame that turns a degree is not anchored by noise far away") {
  std::vector<Eigen::MatrixXd> paths;
  std::vector<Eigen::Vector3d> poses;
  make({0.40, 0.41, 0.39, 0.405, 0.395}, Eigen::Vector2d(0.0, 0.0), paths, poses);
  const double wobble[5][2] = {{0.002, -0.001}, {-0.0015, 0.002}, {0.001, 0.0015}, {-0.002, -0.001}, {0.0005, -0.002}};
  for (int m = 0; m < 5; ++m)  // the held point differs by 2 mm between demonstrations
    for (int t = 0; t < 20; ++t) paths[m].row(t) += Eigen::RowVector2d(wobble[m][0], wobble[m][1]);
  CHECK(orientation_free_anchor(paths, poses).norm() < 0.01);
  CHECK(orientation_free_anchor(paths, poses, 1e-6, 1e-9).norm() > 0.05);  // unregularised: far off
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
  CHECK_THROWS_AS(orientation_free_anchor(paths, poses, 1e-6, -1.0), InvalidInput); // turn
  auto nan = paths;
  nan[1](3, 0) = std::nan("");
  CHECK_THROWS_AS(orientation_free_anchor(nan, poses), InvalidInput);
  auto short_path = paths;
  short_path[1] = paths[1].topRows(5);
  CHECK_THROWS_AS(orientation_free_anchor(short_path, poses), InvalidInput);
}
