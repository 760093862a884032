// Keypoints, matching, groups and localisation (genlfd::vision), on synthetic data whose answer is
// known by construction.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "genlfd/errors.hpp"
#include "genlfd/groups.hpp"
#include "genlfd/keypoints.hpp"
#include "genlfd/localisation.hpp"
#include "genlfd/matching.hpp"

using namespace genlfd::vision;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Random-blob texture (smooth enough for stable SIFT orientations).
cv::Mat texture(int size, unsigned seed) {
  cv::Mat t(size, size, CV_8UC1, cv::Scalar(128));
  cv::RNG rng(seed);
  for (int k = 0; k < 60; ++k)
    cv::circle(t, cv::Point(rng.uniform(0, size), rng.uniform(0, size)), rng.uniform(3, 12),
               cv::Scalar(rng.uniform(0, 255)), -1, cv::LINE_AA);
  cv::GaussianBlur(t, t, cv::Size(), 1.0);
  return t;
}

// The texture pasted on a grey canvas, turned by angle_deg (OpenCV sense: +u towards +v) about
// its centre placed at (cx, cy).
cv::Mat scene(const cv::Mat& tex, double cx, double cy, double angle_deg) {
  cv::Mat img(400, 400, CV_8UC1, cv::Scalar(118));
  const double c = std::cos(angle_deg * kPi / 180), s = std::sin(angle_deg * kPi / 180);
  const double tc = (tex.cols - 1) / 2.0;
  cv::Mat a = (cv::Mat_<double>(2, 3) << c, -s, cx - (c * tc - s * tc), s, c, cy - (s * tc + c * tc));
  cv::Mat mask(tex.size(), CV_8UC1, cv::Scalar(255)), warped, wmask;
  cv::warpAffine(tex, warped, a, img.size(), cv::INTER_LINEAR);
  cv::warpAffine(mask, wmask, a, img.size(), cv::INTER_NEAREST);
  warped.copyTo(img, wmask);
  return img;
}

// Planar poses of frames on rigid bodies: body b has pose (x, y, yaw) per image; frames carry a
// fixed offset on their body. Noise is added to every frame's measured pose.
PlanarPoses rigid_poses(const std::vector<std::vector<Eigen::Vector3d>>& body_pose,
                        const std::vector<std::pair<int, Eigen::Vector3d>>& frames, double noise_m,
                        double noise_rad, unsigned seed) {
  const int M = static_cast<int>(body_pose[0].size()), n = static_cast<int>(frames.size());
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  PlanarPoses p{Eigen::MatrixXd(M, n), Eigen::MatrixXd(M, n), Eigen::MatrixXd(M, n)};
  for (int m = 0; m < M; ++m)
    for (int i = 0; i < n; ++i) {
      const auto& [b, off] = frames[i];
      const Eigen::Vector3d& q = body_pose[b][m];
      const Eigen::Vector2d xy = Eigen::Vector2d(q.x(), q.y()) + Eigen::Rotation2Dd(q.z()) * off.head<2>();
      p.x(m, i) = xy.x() + noise_m * nd(gen);
      p.y(m, i) = xy.y() + noise_m * nd(gen);
      p.theta(m, i) = wrap_angle(q.z() + off.z() + noise_rad * nd(gen));
    }
  return p;
}

}  // namespace

TEST_CASE("SIFT keypoints follow a known rotation: position, angle sense and descriptor match") {
  const cv::Mat tex = texture(160, 3);
  const cv::Mat a = scene(tex, 200, 200, 0.0), b = scene(tex, 210, 190, 30.0);
  KeypointDetector det;
  const Keypoints ka = det.detect(a), kb = det.detect(b);
  REQUIRE(ka.size() > 20);
  CandidateFrames f = find_candidate_frames({ka, kb});
  REQUIRE(f.n_frames() > 15);
  const double c = std::cos(30 * kPi / 180), s = std::sin(30 * kPi / 180);
  std::vector<double> pos_err, ang_err;
  for (int i = 0; i < f.n_frames(); ++i) {
    const Eigen::Vector2d p = f.pixels[0].row(i).transpose() - Eigen::Vector2d(200, 200);
    const Eigen::Vector2d want = Eigen::Vector2d(210, 190) + Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y());
    pos_err.push_back((f.pixels[1].row(i).transpose() - want).norm());
    ang_err.push_back(std::abs(std::remainder(f.angles_deg(1, i) - f.angles_deg(0, i) - 30.0, 360.0)));
  }
  std::sort(pos_err.begin(), pos_err.end());
  std::sort(ang_err.begin(), ang_err.end());
  CHECK(pos_err[pos_err.size() / 2] < 0.5);
  CHECK(ang_err[ang_err.size() / 2] < 1.5);  // OpenCV angles grow by the turn, clockwise on screen
  CHECK(f.matches_per_image[0] == ka.size());
}

TEST_CASE("matching rejects bad input with typed errors") {
  KeypointDetector det;
  const cv::Mat img = scene(texture(160, 4), 200, 200, 0.0);
  const Keypoints k = det.detect(img);
  CHECK_THROWS_AS(find_candidate_frames({k}), genlfd::InvalidInput);
  CHECK_THROWS_AS(det.detect(cv::Mat()), genlfd::InvalidInput);
  CHECK_THROWS_AS(det.detect(cv::Mat(10, 10, CV_32F, cv::Scalar(0))), genlfd::InvalidInput);
  const Keypoints blank = det.detect(cv::Mat(400, 400, CV_8UC1, cv::Scalar(100)));
  CHECK(blank.size() == 0);
  CHECK_THROWS_WITH(find_candidate_frames({k, blank}), Catch::Contains("no keypoints"));
  Keypoints other = k;
  other.image_width = 300;
  CHECK_THROWS_WITH(find_candidate_frames({k, other}), Catch::Contains("same camera"));
  CHECK_THROWS_AS(detector_from_name("surf"), genlfd::InvalidInput);
}

TEST_CASE("tolerance rule: two rigid bodies and a loose frame make three groups with the right leads") {
  // Body 0 and body 1 move independently over 5 demonstrations; frame 6 moves on its own.
  std::vector<std::vector<Eigen::Vector3d>> bodies(3);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2), ang(-kPi, kPi);
  for (auto& b : bodies)
    for (int m = 0; m < 5; ++m) b.emplace_back(u(gen), u(gen), ang(gen));
  const std::vector<std::pair<int, Eigen::Vector3d>> frames = {
      {0, {0.00, 0.00, 0.0}}, {0, {0.03, 0.01, 0.5}}, {0, {-0.02, 0.04, -1.0}},
      {1, {0.00, 0.00, 0.0}}, {1, {0.05, -0.02, 2.0}}, {1, {0.01, 0.06, 3.1}}, {2, {0.0, 0.0, 0.0}}};
  const PlanarPoses p = rigid_poses(bodies, frames, 0.0002, 0.005, 1);
  Eigen::VectorXd response(7);
  response << 0.1, 0.5, 0.2, 0.3, 0.1, 0.2, 0.9;
  const FrameGroups g = group_frames(p, response);
  REQUIRE(g.n_groups() == 3);
  // ordered by lead response: the loose frame (0.9), body 0 (lead frame 1, 0.5), body 1 (lead 3)
  CHECK(g.members[0] == std::vector<int>{6});
  CHECK(g.members[1] == std::vector<int>{1, 2, 0});
  CHECK(g.members[2] == std::vector<int>{3, 5, 4});
  // offset of frame 0 in lead 1's frame: inverse of lead 1's offset on body 0
  const Eigen::Vector2d d = Eigen::Rotation2Dd(-0.5) * Eigen::Vector2d(-0.03, -0.01);
  CHECK(g.offsets[1](2, 0) == Approx(d.x()).margin(5e-4));
  CHECK(g.offsets[1](2, 1) == Approx(d.y()).margin(5e-4));
  CHECK(g.offsets[1](2, 2) == Approx(-0.5).margin(0.01));
  CHECK(g.offset_spread_m[1].maxCoeff() < 0.001);
}

TEST_CASE("fitted lead poses follow the body, not the lead keypoint's own noisy angle") {
  // One body with 5 frames; keypoint angles carry 3 degrees of noise, positions 0.1 mm.
  std::vector<std::vector<Eigen::Vector3d>> bodies(1);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2), ang(-kPi, kPi);
  for (int m = 0; m < 6; ++m) bodies[0].emplace_back(u(gen), u(gen), ang(gen));
  const std::vector<std::pair<int, Eigen::Vector3d>> frames = {
      {0, {0.00, 0.00, 0.3}}, {0, {0.02, 0.01, 0.5}}, {0, {-0.02, 0.015, -1.0}}, {0, {0.01, -0.02, 2.0}},
      {0, {-0.015, -0.01, 1.0}}};
  const double noise_rad = 3.0 * kPi / 180.0;
  const PlanarPoses p = rigid_poses(bodies, frames, 0.0001, noise_rad, 5);
  Eigen::VectorXd response = Eigen::VectorXd::LinSpaced(5, 0.9, 0.1);  // frame 0 leads
  const FrameGroups g = group_frames(p, response, GroupOptions{GroupRule::Tolerance, 0.002, 10.0});
  REQUIRE(g.n_groups() == 1);
  REQUIRE(g.leads[0] == 0);
  const Eigen::MatrixX3d fit = fitted_lead_poses(g, p, 0);
  // The lead's angle relative to the body is constant up to the fit's error (a few 0.1 degree),
  // where the keypoint's own angle scatters by its 3 degree noise.
  double fit_spread = 0, kp_spread = 0;
  std::vector<double> rel_fit, rel_kp;
  for (int m = 0; m < 6; ++m) {
    rel_fit.push_back(wrap_angle(fit(m, 2) - bodies[0][m].z()));
    rel_kp.push_back(wrap_angle(p.theta(m, 0) - bodies[0][m].z()));
    const Eigen::Vector2d lead = Eigen::Vector2d(bodies[0][m].x(), bodies[0][m].y());
    CHECK((Eigen::Vector2d(fit(m, 0), fit(m, 1)) - lead).norm() < 0.0005);
  }
  for (int m = 1; m < 6; ++m) {
    fit_spread = std::max(fit_spread, std::abs(wrap_angle(rel_fit[m] - rel_fit[0])));
    kp_spread = std::max(kp_spread, std::abs(wrap_angle(rel_kp[m] - rel_kp[0])));
  }
  CHECK(fit_spread < 0.5 * kPi / 180.0);
  CHECK(kp_spread > 2.0 * fit_spread);
  CHECK_THROWS_AS(fitted_lead_poses(g, p, 1), genlfd::InvalidInput);
}

TEST_CASE("relative angle across the +-pi seam groups under both rules") {
  // Two frames on one body whose relative angle is ~pi: without wrapping it jumps by 2 pi.
  std::vector<std::vector<Eigen::Vector3d>> bodies(1);
  for (int m = 0; m < 6; ++m) bodies[0].emplace_back(0.05 * m, -0.03 * m, 0.7 * m);
  const PlanarPoses p = rigid_poses(bodies, {{0, {0, 0, 0}}, {0, {0.04, 0.0, kPi - 0.001}}}, 0.0001, 0.004, 2);
  const Eigen::VectorXd r = Eigen::VectorXd::Ones(2);
  CHECK(group_frames(p, r).n_groups() == 1);
  GroupOptions thesis;
  thesis.rule = GroupRule::Thesis;
  CHECK(group_frames(p, r, thesis).n_groups() == 1);
}

TEST_CASE("thesis rule: more than max_leads independent frames are truncated to the strongest") {
  std::vector<std::vector<Eigen::Vector3d>> bodies(30);
  std::vector<std::pair<int, Eigen::Vector3d>> frames;
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3), ang(-kPi, kPi);
  for (int b = 0; b < 30; ++b) {
    for (int m = 0; m < 5; ++m) bodies[b].emplace_back(u(gen), u(gen), ang(gen));
    frames.push_back({b, {0, 0, 0}});
  }
  const PlanarPoses p = rigid_poses(bodies, frames, 0.0, 0.0, 4);
  Eigen::VectorXd response(30);
  for (int i = 0; i < 30; ++i) response[i] = 0.01 * i;
  GroupOptions o;
  o.rule = GroupRule::Thesis;
  const FrameGroups g = group_frames(p, response, o);
  CHECK(g.truncated);
  CHECK(g.epsilon == Approx(0.20));
  CHECK(g.n_groups_found > 25);  // a few random pairs pass a CV of 0.2 by chance
  REQUIRE(g.n_groups() == 25);
  CHECK(g.leads.front() == 29);
  double weakest_kept = 1e9, strongest_dropped = -1;
  for (int lead : g.leads) weakest_kept = std::min(weakest_kept, response[lead]);
  for (int i = 0; i < 30; ++i)
    if (g.group_of[i] < 0) strongest_dropped = std::max(strongest_dropped, response[i]);
  CHECK(strongest_dropped >= 0);
  CHECK(strongest_dropped < weakest_kept);
  CHECK(g.group_of[0] == -1);
  CHECK_THROWS_AS(group_frames(p, response.head(3)), genlfd::InvalidInput);
}

TEST_CASE("partly seen frames: an object missing from one image becomes candidates; the complete ones stay") {
  // Object A is in all four images; object B in images 1-3 only (image 0 shows empty canvas there).
  const cv::Mat ta = texture(120, 3), tb = texture(120, 11);
  std::vector<Keypoints> kps;
  KeypointDetector det;
  const double ax[] = {100, 110, 95, 105}, bx[] = {0, 300, 290, 305};
  for (int m = 0; m < 4; ++m) {
    cv::Mat img = scene(ta, ax[m], 120, 10.0 * m);
    if (m > 0) {
      const cv::Mat b = scene(tb, bx[m], 290, -15.0 * m);
      const cv::Rect box(bx[m] - 95, 290 - 95, 190, 190);
      b(box & cv::Rect(0, 0, 400, 400)).copyTo(img(box & cv::Rect(0, 0, 400, 400)));
    }
    kps.push_back(det.detect(img));
  }
  const CandidateFrames all = find_candidate_frames(kps);
  MatchOptions o;
  o.max_missing = 1;
  const CandidateFrames part = find_candidate_frames(kps, o);
  const int nc = all.n_frames();
  REQUIRE(nc > 5);
  REQUIRE(part.n_frames() > nc + 5);
  // The complete frames come first, the same keypoints in the same order.
  CHECK(part.keypoint_index.leftCols(nc) == all.keypoint_index);
  for (int i = 0; i < nc; ++i) CHECK(part.complete(i));
  int on_b = 0;
  for (int i = nc; i < part.n_frames(); ++i) {
    CHECK_FALSE(part.complete(i));
    CHECK((part.keypoint_index.col(i).array() >= 0).count() == 3);
    if (part.seen(0, i)) continue;
    // not seen in image 0: NaN there, a zero descriptor row; seen on B in image 1
    CHECK(std::isnan(part.pixels[0](i, 0)));
    CHECK(std::isnan(part.angles_deg(0, i)));
    CHECK(cv::norm(part.descriptors[0].row(i)) == 0.0);
    CHECK(std::isfinite(part.mean_responses()[i]));
    on_b += std::abs(part.pixels[1](i, 0) - bx[1]) < 95 && std::abs(part.pixels[1](i, 1) - 290) < 95;
  }
  CHECK(on_b > 5);
  // No keypoint of an image belongs to two frames.
  for (int m = 0; m < 4; ++m) {
    std::vector<int> used;
    for (int i = 0; i < part.n_frames(); ++i)
      if (part.seen(m, i)) used.push_back(part.keypoint_index(m, i));
    std::sort(used.begin(), used.end());
    CHECK(std::adjacent_find(used.begin(), used.end()) == used.end());
  }
  o.max_missing = 3;  // a frame must be seen in two images
  CHECK_THROWS_AS(find_candidate_frames(kps, o), genlfd::InvalidInput);
}

TEST_CASE("groups of partly seen frames follow the complete ones, which stay as they were") {
  // Body 0: frames 0-2 seen everywhere, frame 6 missing from image 2 (an object that already has
  // a complete group: dropped). Body 1: frames 3-5, each missing from one image, and from image 4
  // all of them (lead pose NaN there).
  std::vector<std::vector<Eigen::Vector3d>> bodies(2);
  std::mt19937 gen(9);
  std::uniform_real_distribution<double> u(-0.2, 0.2), ang(-kPi, kPi);
  for (auto& b : bodies)
    for (int m = 0; m < 6; ++m) b.emplace_back(u(gen), u(gen), ang(gen));
  const std::vector<std::pair<int, Eigen::Vector3d>> frames = {
      {0, {0.00, 0.00, 0.0}}, {0, {0.03, 0.01, 0.5}}, {0, {-0.02, 0.04, -1.0}}, {1, {0.00, 0.00, 0.0}},
      {1, {0.05, -0.02, 2.0}}, {1, {0.01, 0.06, 3.1}},  {0, {0.02, -0.03, 0.2}}};
  PlanarPoses p = rigid_poses(bodies, frames, 0.0, 0.0, 1);
  const auto hide = [&](int m, int i) { p.x(m, i) = p.y(m, i) = p.theta(m, i) = NAN; };
  hide(0, 3), hide(1, 4), hide(2, 5), hide(2, 6);
  for (int i = 3; i < 6; ++i) hide(4, i);
  Eigen::VectorXd response(7);
  response << 0.5, 0.2, 0.1, 0.3, 0.4, 0.2, 0.9;
  const FrameGroups g = group_frames(p, response);
  PlanarPoses complete{p.x.leftCols(3), p.y.leftCols(3), p.theta.leftCols(3)};
  const FrameGroups alone = group_frames(complete, response.head(3));
  REQUIRE(alone.n_groups() == 1);
  REQUIRE(g.n_groups() == 2);
  CHECK(g.members[0] == alone.members[0]);
  CHECK(g.offsets[0].isApprox(alone.offsets[0]));
  CHECK(g.members[1] == std::vector<int>{4, 3, 5});  // by response; frame 6 (0.9) is dropped
  CHECK(g.group_of[6] == -1);
  const Eigen::MatrixX3d lead = fitted_lead_poses(g, p, 1);
  for (int m = 0; m < 6; ++m) {
    if (m == 4) {
      CHECK(lead.row(m).array().isNaN().all());
      continue;
    }
    // frame 4 is the lead: body 1's pose composed with its offset, also in image 1 where frame 4
    // itself is hidden, and in images 0 and 2 where two members are seen
    const Eigen::Vector3d& b = bodies[1][m];
    const Eigen::Vector2d xy = b.head<2>() + Eigen::Rotation2Dd(b.z()) * Eigen::Vector2d(0.05, -0.02);
    CHECK(lead(m, 0) == Approx(xy.x()).margin(1e-9));
    CHECK(lead(m, 1) == Approx(xy.y()).margin(1e-9));
    CHECK(wrap_angle(lead(m, 2) - b.z() - 2.0) == Approx(0.0).margin(1e-9));
  }
  // One member seen: its pose less its offset.
  PlanarPoses q = p;
  q.x(0, 5) = q.y(0, 5) = q.theta(0, 5) = NAN;  // image 0: only frame 4 left
  const Eigen::MatrixX3d one = fitted_lead_poses(g, q, 1);
  CHECK(one(0, 0) == Approx(lead(0, 0)).margin(1e-9));
  CHECK(wrap_angle(one(0, 2) - lead(0, 2)) == Approx(0.0).margin(1e-9));
  // A frame seen in one image, or a pose NaN in part, is refused.
  PlanarPoses bad = p;
  for (int m = 1; m < 6; ++m) bad.x(m, 0) = bad.y(m, 0) = bad.theta(m, 0) = NAN;
  CHECK_THROWS_WITH(group_frames(bad, response), Catch::Contains("seen in 1 image"));
  bad = p;
  bad.theta(0, 0) = NAN;
  CHECK_THROWS_WITH(group_frames(bad, response), Catch::Contains("all NaN"));
}

TEST_CASE("localisation: rigid fit from members, occluded lead inferred, hidden object named") {
  std::vector<std::vector<Eigen::Vector3d>> bodies(1);
  for (int m = 0; m < 4; ++m) bodies[0].emplace_back(0.02 * m, 0.01 * m, 0.3 * m);
  const std::vector<std::pair<int, Eigen::Vector3d>> fr = {
      {0, {0, 0, 0}}, {0, {0.03, 0, 0.2}}, {0, {0, 0.04, -0.4}}, {0, {-0.02, -0.03, 1.0}}};
  const PlanarPoses p = rigid_poses(bodies, fr, 0.0, 0.0, 5);
  Eigen::VectorXd resp(4);
  resp << 0.9, 0.5, 0.4, 0.3;
  const FrameGroups g = group_frames(p, resp);
  REQUIRE(g.n_groups() == 1);
  CandidateFrames cf;  // the Localiser needs descriptors and pixels; estimate() uses the poses only
  cf.keypoint_index = Eigen::MatrixXi::Zero(4, 4);
  cf.descriptors.assign(4, cv::Mat::zeros(4, 128, CV_32F));
  cf.pixels.assign(4, Eigen::MatrixX2d::Zero(4, 2));
  const Localiser loc(cf, g, p);
  // New scene: the body at (0.3, -0.1) turned by 2.0 rad; scene keypoints 0..3 are frames 0..3
  // plus a wrong match (keypoint 4, far away).
  const Eigen::Vector3d body(0.3, -0.1, 2.0);
  Eigen::MatrixX3d world(5, 3);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d xy = body.head<2>() + Eigen::Rotation2Dd(body.z()) * fr[i].second.head<2>();
    world.row(i) << xy.x(), xy.y(), wrap_angle(body.z() + fr[i].second.z());
  }
  world.row(4) << -0.5, 0.5, 0.0;
  // used members are ordered lead first, then by response: frame ids 0, 1, 2, 3
  Eigen::VectorXi matches(4);
  matches << 0, 1, 4, 3;  // frame 2 matched wrongly
  Localisation r = loc.estimate(matches, world);
  CHECK(r.seen[0]);
  CHECK(r.poses(0, 0) == Approx(0.3).margin(1e-9));
  CHECK(r.poses(0, 1) == Approx(-0.1).margin(1e-9));
  CHECK(r.poses(0, 2) == Approx(2.0).margin(1e-9));
  CHECK(r.inliers[0] == std::vector<int>{0, 1, 3});
  matches << -1, 1, 2, 3;  // lead occluded
  r = loc.estimate(matches, world);
  CHECK_FALSE(r.seen[0]);
  CHECK(r.poses(0, 0) == Approx(0.3).margin(1e-9));
  CHECK(r.poses(0, 2) == Approx(2.0).margin(1e-9));
  matches << -1, -1, -1, 3;  // one member: its angle fixes the rotation
  r = loc.estimate(matches, world);
  CHECK(r.poses(0, 1) == Approx(-0.1).margin(1e-9));
  matches << -1, -1, -1, -1;
  CHECK_THROWS_AS(loc.estimate(matches, world), genlfd::FrameNotFound);
  CHECK_THROWS_WITH(loc.estimate(matches, world), Catch::Contains("group 0 (lead frame 0"));
}

TEST_CASE("parallax: one object's frames at two heights group once their height is fitted, and are found at it") {
  // A camera centre H = 0.4 m above the plane, over (0.05, -0.02). Body 0 carries three frames
  // on the plane and two 25 mm above it (a tray's floor and rim); body 1 moves on its own. A point
  // h above the plane is seen on it at c + (b - c) H / (H - h): the rim frames drift 2-5 mm
  // against the floor ones as the body moves, more than the 2 mm tolerance.
  const Parallax par{0.05, -0.02, 0.40};
  const double rim = 0.025;
  const std::vector<double> heights = {0, 0, 0, rim, rim, 0};
  const std::vector<std::pair<int, Eigen::Vector3d>> fr = {{0, {0, 0, 0}},          {0, {0.03, 0.01, 0.4}},
                                                           {0, {-0.02, 0.03, -1.0}}, {0, {0.05, -0.04, 2.0}},
                                                           {0, {-0.04, -0.05, 0.7}}, {1, {0, 0, 0}}};
  std::vector<std::vector<Eigen::Vector3d>> bodies(2);
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-0.15, 0.15), ang(-kPi, kPi);
  for (auto& b : bodies)
    for (int m = 0; m < 6; ++m) b.emplace_back(u(gen), u(gen), ang(gen));
  const auto seen_on_plane = [&](const Eigen::Vector3d& body, int i) {
    const Eigen::Vector2d c(par.x, par.y);
    const Eigen::Vector2d b = body.head<2>() + Eigen::Rotation2Dd(body.z()) * fr[i].second.head<2>();
    return Eigen::Vector2d(c + (b - c) * par.height / (par.height - heights[i]));
  };
  PlanarPoses p = rigid_poses(bodies, fr, 0.00005, 0.002, 3);
  for (int m = 0; m < 6; ++m)
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector2d xy = seen_on_plane(bodies[fr[i].first][m], i);
      p.x(m, i) += xy.x() - (bodies[fr[i].first][m].head<2>() +
                             Eigen::Rotation2Dd(bodies[fr[i].first][m].z()) * fr[i].second.head<2>()).x();
      p.y(m, i) += xy.y() - (bodies[fr[i].first][m].head<2>() +
                             Eigen::Rotation2Dd(bodies[fr[i].first][m].z()) * fr[i].second.head<2>()).y();
    }
  Eigen::VectorXd resp(6);
  resp << 0.9, 0.5, 0.4, 0.3, 0.2, 0.6;  // frame 0, on the plane, leads body 0

  const FrameGroups plain = group_frames(p, resp);
  CHECK(plain.n_groups() == 3);  // body 0 split in two, body 1
  CHECK((plain.heights_m.array() == 0).all());

  GroupOptions o;
  o.parallax = par;
  const FrameGroups g = group_frames(p, resp, o);
  REQUIRE(g.n_groups() == 2);
  REQUIRE(g.members[0] == std::vector<int>{0, 1, 2, 3, 4});
  CHECK(g.members[1] == std::vector<int>{5});
  for (int i = 0; i < 5; ++i) CHECK(g.heights_m[i] == Approx(heights[i]).margin(0.001));
  CHECK(g.heights_m[5] == 0.0);  // body 1 needed no height
  CHECK(g.offset_spread_m[0].maxCoeff() < 0.0005);

  // The lead (on the plane) follows body 0 exactly, fitted from all five members at their heights.
  const Eigen::MatrixX3d lead = fitted_lead_poses(g, p, 0);
  for (int m = 0; m < 6; ++m) {
    CHECK(lead(m, 0) == Approx(bodies[0][m].x()).margin(3e-4));
    CHECK(lead(m, 1) == Approx(bodies[0][m].y()).margin(3e-4));
  }

  // A new scene where only the two rim frames are matched: the lead is found from them.
  CandidateFrames cf;
  cf.keypoint_index = Eigen::MatrixXi::Zero(6, 6);
  cf.descriptors.assign(6, cv::Mat::zeros(6, 128, CV_32F));
  cf.pixels.assign(6, Eigen::MatrixX2d::Zero(6, 2));
  const Eigen::Vector3d body(0.14, 0.12, 1.2);
  Eigen::MatrixX3d world(6, 3);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector2d xy = seen_on_plane(body, i);
    world.row(i) << xy.x(), xy.y(), wrap_angle(body.z() + fr[i].second.z());
  }
  Eigen::VectorXi matches(5);  // used members of group 0: frames 0..4 (lead first, by response)
  matches << -1, -1, -1, 3, 4;
  const Localisation found = Localiser(cf, g, p, {0}).estimate(matches, world);
  CHECK(found.poses(0, 0) == Approx(body.x()).margin(5e-4));
  CHECK(found.poses(0, 1) == Approx(body.y()).margin(5e-4));
  // The control: the same members taken as on the plane put the lead millimetres off.
  FrameGroups flat = g;
  flat.heights_m.setZero();
  const Localisation off = Localiser(cf, flat, p, {0}).estimate(matches, world);
  CHECK(std::hypot(off.poses(0, 0) - body.x(), off.poses(0, 1) - body.y()) > 0.003);

  o.parallax.height = -1;
  CHECK_THROWS_AS(group_frames(p, resp, o), genlfd::InvalidInput);
}

TEST_CASE("keypoint world poses go through the camera") {
  genlfd::DownwardIdealSpec spec;
  spec.position_world = Eigen::Vector3d(-0.125, 2.6, 1.08);
  spec.distance_to_plane = 0.383;
  spec.perspective_angle = kPi / 3;
  spec.width = 912;
  spec.height = 1216;
  const genlfd::Camera cam = genlfd::Camera::downward_ideal(spec);
  Keypoints k;
  k.pixels.resize(2, 2);
  k.pixels << 455, 607, 0, 0;
  k.angles_deg = Eigen::Vector2d(0, 90);
  const Eigen::MatrixX3d w = keypoint_world_poses(cam, k, cam.plane_z());
  // the principal point (W/2 - 1, H/2 - 1) lies under the camera
  CHECK(w(0, 0) == Approx(-0.125).margin(1e-9));
  CHECK(w(0, 1) == Approx(2.6).margin(1e-9));
  // rows run along world -x, columns along -y: angle 0 (+u) points to world -y, 90 (+v) to -x
  CHECK(std::abs(std::remainder(w(0, 2) + kPi / 2, 2 * kPi)) < 1e-9);
  CHECK(std::abs(std::remainder(w(1, 2) - kPi, 2 * kPi)) < 1e-9);
  const double k_m = 2 * 0.383 * std::tan(kPi / 6) / 1216;
  CHECK(w(1, 0) == Approx(-0.125 + k_m * 607).margin(1e-9));
}
