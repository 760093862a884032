// Keypoints of large images: the working-resolution rule, the mapping back to full-resolution
// pixels, and the full-resolution refinement (genlfd/working_resolution.hpp).
#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "genlfd/errors.hpp"
#include "genlfd/keypoints.hpp"
#include "genlfd/working_resolution.hpp"

using namespace genlfd::vision;

namespace {

// Random-disc texture, lightly blurred (as test_vision_frames.cpp's).
cv::Mat texture(int size, unsigned seed) {
  cv::Mat t(size, size, CV_8UC1, cv::Scalar(128));
  cv::RNG rng(seed);
  for (int k = 0; k < 120; ++k)
    cv::circle(t, cv::Point(rng.uniform(0, size), rng.uniform(0, size)), rng.uniform(3, 12),
               cv::Scalar(rng.uniform(0, 255)), -1, cv::LINE_AA);
  cv::GaussianBlur(t, t, cv::Size(), 1.0);
  return t;
}

DetectorOptions reducing(int max_side, int side) {
  DetectorOptions o;
  o.max_working_side = max_side;
  o.working_side = side;
  return o;
}

// Isotropic Gaussian blobs of sigma @p s at @p centres (0-based column, row), drawn exactly.
cv::Mat blobs(int size, const std::vector<Eigen::Vector2d>& centres, double s) {
  cv::Mat img(size, size, CV_8UC1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      double v = 60;
      for (const auto& c : centres) {
        const double d2 = (x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y());
        if (d2 < 36 * s * s) v += 160 * std::exp(-d2 / (2 * s * s));
      }
      img.at<uchar>(y, x) = cv::saturate_cast<uchar>(v);
    }
  return img;
}

}  // namespace

TEST_CASE("working resolution: images up to 1600 px keep their size, larger ones go to 1216 px") {
  const auto size = [](int w, int h) {
    const WorkingResolution r = working_resolution(w, h);
    return std::make_pair(r.width, r.height);
  };
  CHECK(size(912, 1216) == std::make_pair(912, 1216));    // the thesis camera
  CHECK(size(1600, 1200) == std::make_pair(1600, 1200));  // at the limit
  CHECK(size(3072, 4096) == std::make_pair(912, 1216));   // the 12 MP fixture: 4096 * 912 / 3072
  CHECK(size(4032, 3024) == std::make_pair(1216, 912));   // a 12 MP phone, landscape
  CHECK(size(1920, 1080) == std::make_pair(1216, 684));   // 1080 * 1216 / 1920 = 684
  CHECK(size(1601, 1200) == std::make_pair(1216, 911));   // 1200 * 1216 / 1601 = 911.4
  CHECK(size(5000, 100) == std::make_pair(1216, 24));     // 100 * 1216 / 5000 = 24.3
  const WorkingResolution never = working_resolution(4096, 3072, 0);
  CHECK(!never.reduced());
  CHECK(never.width == 4096);
  const WorkingResolution r = working_resolution(4096, 3072);
  CHECK(r.scale_x == Approx(4096.0 / 1216));
  CHECK(r.scale_y == Approx(3072.0 / 912));
  // Pixel centres aligned: working pixel 0 spans full pixels [0, s), centre (s - 1) / 2.
  CHECK(r.to_full(0, 0).x() == Approx((4096.0 / 1216 - 1) / 2));
  CHECK(r.to_full(1215, 911).y() == Approx(3072 - (3072.0 / 912 + 1) / 2));
  CHECK_THROWS_AS(working_resolution(0, 10), genlfd::InvalidInput);
  CHECK_THROWS_AS(working_resolution(100, 100, -1), genlfd::InvalidInput);
  CHECK_THROWS_AS(working_resolution(100, 100, 1000, 1200), genlfd::InvalidInput);
  CHECK_THROWS_AS(KeypointDetector(reducing(1000, 8)), genlfd::InvalidInput);
}

TEST_CASE("keypoints of an upscaled image come back in its pixels, where the small image has them") {
  // The small image is the working image of its 4x upscaled copy (up to the round trip's
  // resampling), so every keypoint must reappear at 4 (p + 0.5) - 0.5, 4x the size, same angle.
  const cv::Mat small = texture(360, 7);
  cv::Mat big;
  cv::resize(small, big, cv::Size(1440, 1440), 0, 0, cv::INTER_CUBIC);
  DetectorOptions plain;
  plain.refine_positions = false;
  const Keypoints a = KeypointDetector(plain).detect(small);
  DetectorOptions opts = reducing(1000, 360);
  opts.refine_positions = false;
  const Keypoints b = KeypointDetector(opts).detect(big);
  REQUIRE(a.size() > 50);
  CHECK(b.image_width == 1440);
  CHECK(b.working_width == 360);
  CHECK(b.pixels.maxCoeff() > 360);  // full-resolution pixels, not working ones
  int near = 0;
  std::vector<double> size_ratio, angle_diff;
  for (int i = 0; i < a.size(); ++i) {
    const Eigen::RowVector2d expect = (a.pixels.row(i).array() + 0.5) * 4.0 - 0.5;
    // SIFT gives one keypoint per orientation peak, so several may share a position: take the
    // one of the same orientation among those within a quarter of a working pixel.
    int j = -1;
    for (int k = 0; k < b.size(); ++k)
      if ((b.pixels.row(k) - expect).norm() <= 1.0 &&
          (j < 0 || std::abs(std::remainder(b.angles_deg[k] - a.angles_deg[i], 360.0)) <
                        std::abs(std::remainder(b.angles_deg[j] - a.angles_deg[i], 360.0))))
        j = k;
    if (j < 0) continue;
    ++near;
    size_ratio.push_back(b.sizes[j] / a.sizes[i]);
    angle_diff.push_back(std::abs(std::remainder(b.angles_deg[j] - a.angles_deg[i], 360.0)));
  }
  CHECK(near >= 0.8 * a.size());
  std::sort(size_ratio.begin(), size_ratio.end());
  std::sort(angle_diff.begin(), angle_diff.end());
  CHECK(size_ratio[size_ratio.size() / 2] == Approx(4.0).epsilon(0.02));
  CHECK(angle_diff[angle_diff.size() / 2] < 1.0);
}

TEST_CASE("full-resolution refinement moves blob keypoints closer to the blob centres") {
  // Blobs at known sub-pixel centres, sigma 6 full px; detected 4x reduced (sigma 1.5 working px,
  // SIFT's finest octaves), so the working estimate carries a quarter-pixel grid into full
  // pixels. The refinement must land closer to the true centres, and not move any farther off.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  std::vector<Eigen::Vector2d> centres;
  for (int gy = 0; gy < 7; ++gy)
    for (int gx = 0; gx < 7; ++gx) centres.emplace_back(100 + 140 * gx + frac(rng) * 4, 100 + 140 * gy + frac(rng) * 4);
  const cv::Mat image = blobs(1040, centres, 6.0);
  const KeypointDetector det(reducing(800, 260));
  Keypoints kps = det.detect(image);
  REQUIRE(kps.working_width == 260);
  // The strongest keypoint at each blob.
  Eigen::VectorXi at(centres.size());
  for (size_t c = 0; c < centres.size(); ++c) {
    at[c] = -1;
    double best = -1;
    for (int i = 0; i < kps.size(); ++i)
      if ((kps.pixels.row(i).transpose() - centres[c]).norm() < 8 && kps.responses[i] > best)
        best = kps.responses[i], at[c] = i;
  }
  REQUIRE((at.array() >= 0).count() >= 45);
  const auto error = [&](const Keypoints& k) {
    double sum = 0;
    int n = 0;
    for (size_t c = 0; c < centres.size(); ++c)
      if (at[c] >= 0) sum += (k.pixels.row(at[c]).transpose() - centres[c]).norm(), ++n;
    return sum / n;
  };
  const double before = error(kps);
  const Keypoints unrefined = kps;
  const int moved = det.refine(image, kps, at);
  const double after = error(kps);
  INFO("mean error before " << before << " px, after " << after << " px, moved " << moved);
  CHECK(moved >= 40);
  CHECK(after < 0.5 * before);
  CHECK(after < 0.1);
  // Refining again finds the same extremum (the search starts where the last one ended).
  Keypoints again = kps;
  det.refine(image, again, at);
  CHECK((again.pixels - kps.pixels).cwiseAbs().maxCoeff() < 1e-3);
  // No refinement when detection ran at full resolution, or when switched off.
  Keypoints full = KeypointDetector().detect(image);
  const Keypoints full_copy = full;
  Eigen::VectorXi all(full.size());
  for (int i = 0; i < full.size(); ++i) all[i] = i;
  CHECK(KeypointDetector().refine(image, full, all) == 0);
  CHECK(full.pixels == full_copy.pixels);
  DetectorOptions off = reducing(800, 260);
  off.refine_positions = false;
  Keypoints k2 = unrefined;
  CHECK(KeypointDetector(off).refine(image, k2, at) == 0);
  CHECK_THROWS_AS(det.refine(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), k2, at), genlfd::InvalidInput);
}
