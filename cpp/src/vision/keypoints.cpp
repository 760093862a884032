#include "genlfd/keypoints.hpp"
#include "genlfd/pose.hpp"

#include "genlfd/errors.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <vector>

namespace genlfd::vision {

Detector detector_from_name(const std::string& name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == "sift") return Detector::SIFT;
  if (lower == "orb") return Detector::ORB;
  if (lower == "akaze") return Detector::AKAZE;
  throw InvalidInput("detector: expected \"sift\", \"orb\" or \"akaze\", got \"" + name + "\"");
}

std::string detector_name(Detector detector) {
  switch (detector) {
    case Detector::SIFT: return "sift";
    case Detector::ORB: return "orb";
    case Detector::AKAZE: return "akaze";
  }
  return "unknown";
}

namespace {

// n keypoints of one image with every per-keypoint array sized; the caller fills them in.
Keypoints sized_keypoints(int n, Detector detector, int image_width, int image_height) {
  Keypoints out;
  out.pixels.resize(n, 2);
  out.angles_deg.resize(n);
  out.responses.resize(n);
  out.sizes.resize(n);
  out.detector = detector;
  out.image_width = image_width;
  out.image_height = image_height;
  return out;
}

}  // namespace

Keypoints Keypoints::subset(const Eigen::VectorXi& indices) const {
  const int k = static_cast<int>(indices.size());
  Keypoints out = sized_keypoints(k, detector, image_width, image_height);
  out.descriptors.create(k, descriptors.cols, descriptors.type());
  for (int i = 0; i < k; ++i) {
    const int j = indices[i];
    if (j < 0 || j >= size()) throw InvalidInput("Keypoints::subset: index " + std::to_string(j) + " out of range");
    out.pixels.row(i) = pixels.row(j);
    out.angles_deg[i] = angles_deg[j];
    out.responses[i] = responses[j];
    out.sizes[i] = sizes[j];
    descriptors.row(j).copyTo(out.descriptors.row(i));
  }
  out.working_width = working_width;
  out.working_height = working_height;
  return out;
}

cv::Mat to_grey(const cv::Mat& image, const std::string& what) {
  if (image.empty()) throw InvalidInput(what + " is empty (no pixels): pass a decoded image");
  if (image.depth() != CV_8U)
    throw InvalidInput(what + " must be 8-bit per channel (uint8), got OpenCV depth " + std::to_string(image.depth()));
  cv::Mat grey;
  switch (image.channels()) {
    case 1: return image;
    case 3: cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY); return grey;
    case 4: cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY); return grey;
    default:
      throw InvalidInput(what + " must have 1, 3 or 4 channels, got " + std::to_string(image.channels()));
  }
}

void refine_keypoint_angles(const cv::Mat& grey8, const Eigen::MatrixX2d& pixels, const Eigen::VectorXd& sigmas,
                            Eigen::VectorXd& angles_deg) {
  const int n = static_cast<int>(pixels.rows());
  if (n == 0) return;
  cv::Mat grey;
  grey8.convertTo(grey, CV_32F, 1.0 / 255.0);
  // A Gaussian pyramid with 1.6 px of blur per level (like SIFT's octave bases): each keypoint's
  // gradients are taken where its window is ~10 px wide and the blur is near its own scale.
  // Keypoints finer than the base blur (SIFT's upsampled octave) keep OpenCV's angle: on
  // generated scenes re-estimating them made them worse, not better.
  const double max_sigma = sigmas.maxCoeff();
  std::vector<cv::Mat> levels;
  cv::Mat base;
  cv::GaussianBlur(grey, base, cv::Size(), std::sqrt(1.6 * 1.6 - 0.5 * 0.5));
  levels.push_back(base);
  while (1.6 * (1 << levels.size()) <= max_sigma && levels.back().cols >= 32 && levels.back().rows >= 32) {
    cv::Mat down, next;
    cv::pyrDown(levels.back(), down);
    cv::GaussianBlur(down, next, cv::Size(), std::sqrt(1.6 * 1.6 - 0.94 * 0.94));
    levels.push_back(next);
  }
  for (int i = 0; i < n; ++i) {
    const double sigma = sigmas[i];
    if (!(sigma >= 1.6)) continue;
    int o = std::clamp(static_cast<int>(std::floor(std::log2(sigma / 1.6))), 0, static_cast<int>(levels.size()) - 1);
    const cv::Mat& L = levels[o];
    const double scale = 1.0 / (1 << o);
    const double cx = pixels(i, 0) * scale, cy = pixels(i, 1) * scale, s = sigma * scale;
    const double ws = 1.5 * s;  // SIFT's orientation window: Gaussian of 1.5 sigma, radius 3 of those
    const int r = static_cast<int>(std::lround(3.0 * ws));
    std::vector<double> phi, w;
    for (int y = static_cast<int>(std::lround(cy)) - r; y <= static_cast<int>(std::lround(cy)) + r; ++y) {
      if (y < 1 || y >= L.rows - 1) continue;
      const float* row = L.ptr<float>(y);
      for (int x = static_cast<int>(std::lround(cx)) - r; x <= static_cast<int>(std::lround(cx)) + r; ++x) {
        if (x < 1 || x >= L.cols - 1) continue;
        const double dx = row[x + 1] - row[x - 1];
        const double dy = L.ptr<float>(y + 1)[x] - L.ptr<float>(y - 1)[x];  // +v (rows down)
        const double mag = std::hypot(dx, dy);
        const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        if (mag <= 0 || d2 > r * r) continue;
        phi.push_back(std::atan2(dy, dx));
        w.push_back(mag * std::exp(-d2 / (2 * ws * ws)));
      }
    }
    if (phi.size() < 8) continue;
    // Mean shift on the circle from OpenCV's angle, with a narrowing kernel so a neighbouring
    // peak cannot capture it.
    double theta = angles_deg[i] * kPi / 180.0;
    for (double width : {16.0, 12.0, 10.0, 10.0}) {
      const double k = width * kPi / 180.0;
      double sc = 0, ss = 0;
      for (size_t j = 0; j < phi.size(); ++j) {
        const double d = std::remainder(phi[j] - theta, 2 * kPi);
        if (std::abs(d) > 3 * k) continue;
        const double ww = w[j] * std::exp(-d * d / (2 * k * k));
        sc += ww * std::cos(d);
        ss += ww * std::sin(d);
      }
      if (sc <= 0) break;
      theta += std::atan2(ss, sc);
    }
    double deg = std::fmod(theta * 180.0 / kPi, 360.0);
    if (deg < 0) deg += 360.0;
    angles_deg[i] = deg;
  }
}

KeypointDetector::KeypointDetector(DetectorOptions options) : options_(options) {
  if (options_.max_keypoints < 0) throw InvalidInput("max_keypoints must be >= 0 (0 = detector default)");
  if (!(options_.blur_sigma >= 0 && options_.blur_sigma <= 10))
    throw InvalidInput("blur_sigma must be in [0, 10] pixels, got " + std::to_string(options_.blur_sigma));
  (void)vision::working_resolution(16, 16, options_.max_working_side, options_.working_side);  // checks the pair
  switch (options_.detector) {
    case Detector::SIFT: impl_ = cv::SIFT::create(options_.max_keypoints); break;
    case Detector::ORB: impl_ = cv::ORB::create(options_.max_keypoints > 0 ? options_.max_keypoints : 5000); break;
    case Detector::AKAZE: impl_ = cv::AKAZE::create(); break;
  }
}

WorkingResolution KeypointDetector::working_resolution(int width, int height) const {
  return vision::working_resolution(width, height, options_.max_working_side, options_.working_side);
}

Keypoints KeypointDetector::detect(const cv::Mat& image) const {
  // An empty image is to_grey()'s error, not a size error.
  const WorkingResolution wr = image.empty() ? WorkingResolution{} : working_resolution(image.cols, image.rows);
  cv::Mat grey;
  grey = to_grey(image, "image");
  if (wr.reduced()) {
    // Grey first: on a 12 MP photo the area reduction of three channels costs 110 ms, of one
    // 52 ms, the conversion 10 ms. INTER_AREA averages whole pixels, like a coarser sensor would.
    cv::Mat small;
    cv::resize(grey, small, cv::Size(wr.width, wr.height), 0, 0, cv::INTER_AREA);
    grey = small;
  }
  if (options_.blur_sigma > 0) {
    cv::Mat blurred;
    cv::GaussianBlur(grey, blurred, cv::Size(), options_.blur_sigma);
    grey = blurred;
  }
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  if (options_.detector == Detector::AKAZE && options_.max_keypoints > 0) {
    // AKAZE has no keypoint cap of its own: detect, keep the strongest, then describe only those.
    impl_->detect(grey, kps);
    cv::KeyPointsFilter::retainBest(kps, options_.max_keypoints);
    impl_->compute(grey, kps, desc);
  } else {
    impl_->detectAndCompute(grey, cv::noArray(), kps, desc);
  }
  const int n = static_cast<int>(kps.size());
  Keypoints out = sized_keypoints(n, options_.detector, grey.cols, grey.rows);
  // OpenCV's SIFT upsamples the image 2x with a pixel-centre-aligned resize (x_up = 2 x + 0.5)
  // and halves the coordinates it finds, so every SIFT position is 0.25 px too far right and
  // down (the later `enable_precise_upscale` option exists because of it; it is off by default).
  const double shift = options_.detector == Detector::SIFT ? 0.25 : 0.0;
  for (int i = 0; i < n; ++i) {
    out.pixels(i, 0) = kps[i].pt.x - shift;
    out.pixels(i, 1) = kps[i].pt.y - shift;
    out.angles_deg[i] = kps[i].angle;
    out.responses[i] = kps[i].response;
    out.sizes[i] = kps[i].size;
  }
  if (options_.refine_angles && options_.detector == Detector::SIFT && n > 0)
    refine_keypoint_angles(grey, out.pixels, out.sizes / 2.0, out.angles_deg);
  out.descriptors = n > 0 ? desc : cv::Mat(0, impl_->descriptorSize(), impl_->descriptorType());
  out.working_width = grey.cols;
  out.working_height = grey.rows;
  if (wr.reduced()) {
    // Back to the full image, whose pixels the camera calibration describes. The two axis
    // factors differ by the rounding of the working size only; angles follow them exactly.
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    const double mean_scale = std::sqrt(wr.scale_x * wr.scale_y);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = wr.to_full(out.pixels(i, 0), out.pixels(i, 1));
      out.pixels.row(i) = p.transpose();
      out.sizes[i] *= mean_scale;
      const double a = out.angles_deg[i] / kDeg;
      double deg = std::atan2(wr.scale_y * std::sin(a), wr.scale_x * std::cos(a)) * kDeg;
      if (deg < 0) deg += 360.0;
      out.angles_deg[i] = deg >= 360.0 ? 0.0 : deg;
    }
    out.image_width = image.cols;
    out.image_height = image.rows;
  }
  return out;
}

int KeypointDetector::refine(const cv::Mat& image, Keypoints& keypoints, const Eigen::VectorXi& indices) const {
  if (!options_.refine_positions || options_.detector != Detector::SIFT) return 0;
  if (keypoints.image_width != image.cols || keypoints.image_height != image.rows)
    throw InvalidInput("refine: the keypoints were detected on a " + std::to_string(keypoints.image_width) + "x" +
                       std::to_string(keypoints.image_height) + " image, this one is " + std::to_string(image.cols) +
                       "x" + std::to_string(image.rows));
  if (!working_resolution(image.cols, image.rows).reduced()) return 0;
  return refine_keypoint_positions(image, keypoints, indices);
}

}  // namespace genlfd::vision
