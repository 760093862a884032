// The turns OLF criterion (olf.hpp identify_olf_turns) on hand-built demonstrations whose local
// positions do or do not turn with the frame.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "genlfd/errors.hpp"
#include "genlfd/olf.hpp"
#include "genlfd/pose.hpp"

using namespace genlfd;

namespace {
const int kT = 40;

// The local curve X(s) = (0.05 + 0.5 s, 0.1 s^2), s = (t + 1) / T, turned by `placement` about `b`,
// plus 3 mm of seeded noise.
Eigen::MatrixXd placed_path(const Eigen::Vector2d& b, double placement, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.003);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(placement).toRotationMatrix();
  Eigen::MatrixXd path(3, kT);
  for (int t = 0; t < kT; ++t) {
    const double s = (t + 1.0) / kT;
    path(0, t) = 2.0 * s;
    path.block<2, 1>(1, t) = R * Eigen::Vector2d(0.05 + 0.5 * s, 0.1 * s * s) + b + Eigen::Vector2d(noise(rng), noise(rng));
  }
  return path;
}

// One frame per demonstration at angle frame_angle[m]; the path placed by placement[m].
std::vector<Demonstration> one_frame(const std::vector<double>& frame_angle, const std::vector<double>& placement) {
  std::mt19937 rng(5);
  std::vector<Demonstration> demos;
  for (size_t m = 0; m < frame_angle.size(); ++m) {
    const Frame f = Frame::planar(0.1 * m, -0.05 * m, frame_angle[m]);
    demos.emplace_back(placed_path(f.b().head<2>(), placement[m], rng), std::vector<Frame>{f});
  }
  return demos;
}

// Two frames: frame 1 one metre from frame 0 in direction dir[m], its x axis turned delta[m] from
// the direction back to frame 0 (so, as in the two-frame generator, it roughly faces frame 0).
// The path leaves frame 1 either in frame 1's own axes (turns_with_frame) or along the line back
// to frame 0, whatever frame 1's offset.
const std::vector<double> kDir{0.2, -0.4, 0.5, -0.1, 0.3};
std::vector<Demonstration> two_frames(const std::vector<double>& delta, bool turns_with_frame) {
  std::mt19937 rng(11);
  std::vector<Demonstration> demos;
  for (size_t m = 0; m < delta.size(); ++m) {
    const Frame f0 = Frame::planar(0.05 * m, 0.02 * m, kDir[m] + 0.7 * m);
    const Eigen::Vector2d b1 = f0.b().head<2>() + Eigen::Vector2d(std::cos(kDir[m]), std::sin(kDir[m]));
    const double back = kDir[m] + kPi;  // the direction from frame 1 to frame 0
    const Frame f1 = Frame::planar(b1.x(), b1.y(), back + delta[m]);
    demos.emplace_back(placed_path(b1, turns_with_frame ? back + delta[m] : back, rng), std::vector<Frame>{f0, f1});
  }
  return demos;
}

const std::vector<double> kAngles{-0.8, -0.4, 0.0, 0.4, 0.8};
const std::vector<double> kDelta{-0.6, 0.3, 0.0, -0.3, 0.6};

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}
}  // namespace

TEST_CASE("turns criterion: local positions that turn with the frame make it oriented", "[olf][turns]") {
  const auto ev = identify_olf_turns(DataLayout::planar(), one_frame(kAngles, kAngles));
  REQUIRE(ev.size() == 1);
  CHECK_FALSE(ev[0].olf);
  CHECK(ev[0].alternatives == std::vector<std::string>{"ring", "world"});
  CHECK(ev[0].noise == Approx(0.003).epsilon(0.3));  // found from the data
  REQUIRE(ev[0].demo_gain.size() == 5u);
  CHECK(ev[0].gain == Approx(sum(ev[0].demo_gain)));
  for (size_t m = 0; m < 5; ++m) {
    // Every held-out demonstration is better predicted in the frame's axes, where the others say so.
    CHECK(ev[0].region_end[m] > ev[0].region_start[m]);
    CHECK(ev[0].demo_gain[m] > 0.0);
  }
}

TEST_CASE("turns criterion: local positions that do not turn with the frame make it orientation-less", "[olf][turns]") {
  // The path keeps one world direction while the frame turns.
  const auto fixed = identify_olf_turns(DataLayout::planar(), one_frame(kAngles, std::vector<double>(5, 0.3)));
  CHECK(fixed[0].olf);
  CHECK(fixed[0].gain <= 0.0);
  // The path arrives from every side, unrelated to the frame: only the radius repeats.
  const auto sides = identify_olf_turns(DataLayout::planar(), one_frame(kAngles, {0.4, 1.657, 2.913, 4.170, 5.427}));
  CHECK(sides[0].olf);
  CHECK(sides[0].gain <= 0.0);
}

TEST_CASE("turns criterion: a frame whose axes roughly face another frame is oriented only if the path turns with it",
          "[olf][turns]") {
  // Frame 1's rotation follows the direction to frame 0 up to +-0.6 rad: it predicts the path's
  // rough direction, but the direction to frame 0 predicts it exactly when the path follows that.
  const auto along = identify_olf_turns(DataLayout::planar(), two_frames(kDelta, false));
  REQUIRE(along.size() == 2u);
  CHECK(along[1].alternatives == std::vector<std::string>{"ring", "world", "toward 0"});
  CHECK(along[1].olf);
  const auto turns = identify_olf_turns(DataLayout::planar(), two_frames(kDelta, true));
  CHECK_FALSE(turns[1].olf);
  CHECK(turns[1].gain > 0.0);
}

TEST_CASE("turns criterion: axes that are one fixed rotation from the frame's are the same model", "[olf][turns]") {
  // A frame that never turns has world axes up to a fixed rotation: only the ring is compared.
  const std::vector<double> still(5, 0.5);
  const auto fixed = identify_olf_turns(DataLayout::planar(), one_frame(still, still));
  CHECK(fixed[0].alternatives == std::vector<std::string>{"ring"});
  CHECK_FALSE(fixed[0].olf);
  // Frame 1 exactly facing frame 0 in every demonstration: "toward 0" is its own axes, not compared.
  const auto facing = identify_olf_turns(DataLayout::planar(), two_frames(std::vector<double>(5, 0.0), false));
  CHECK(facing[1].alternatives == std::vector<std::string>{"ring", "world"});
  CHECK_FALSE(facing[1].olf);
}

TEST_CASE("turns criterion: 3-D frames are oriented; bad input gets typed errors", "[olf][turns]") {
  std::vector<Demonstration> three;
  for (int m = 0; m < 3; ++m) {
    Eigen::MatrixXd path = Eigen::MatrixXd::Random(4, 10);
    path.row(0) = Eigen::RowVectorXd::LinSpaced(10, 0.1, 1.0);
    three.emplace_back(path, std::vector<Frame>{Frame(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())});
  }
  const auto ev = identify_olf_turns(DataLayout({"t", "x", "y", "z"}, "t", {"x", "y", "z"}), three);
  CHECK_FALSE(ev[0].olf);

  auto demos = one_frame(kAngles, kAngles);
  CHECK_THROWS_AS(identify_olf_turns(DataLayout::planar(), {demos[0], demos[1]}), InvalidInput);  // M < 3
  auto shorter = demos;
  shorter[2].path = shorter[2].path.leftCols(30).eval();
  CHECK_THROWS_AS(identify_olf_turns(DataLayout::planar(), shorter), InvalidInput);
  auto extra = demos;
  extra[1].frames.push_back(Frame::planar(0.0, 0.0));
  CHECK_THROWS_AS(identify_olf_turns(DataLayout::planar(), extra), InvalidInput);
  CHECK(olf_criterion_from_string("turns") == OLFCriterion::Turns);
  CHECK(to_string(OLFCriterion::Turns) == "turns");
}
