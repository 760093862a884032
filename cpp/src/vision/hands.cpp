#include "genlfd/hands.hpp"
#include "genlfd/pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {
namespace {

constexpr double kReferencePixels = 912.0 * 1216.0;  // the thesis images the thresholds were set on

void require_bgr(const cv::Mat& bgr) {
  if (bgr.empty()) throw InvalidInput("hand detector: the image is empty");
  if (bgr.type() != CV_8UC3)
    throw InvalidInput("hand detector: the image must be 8-bit, 3-channel BGR (CV_8UC3), got type " +
                       std::to_string(bgr.type()) + " with " + std::to_string(bgr.channels()) + " channels");
}

int odd_kernel(int k, double scale) {
  int s = static_cast<int>(std::lround(k * scale));
  if (s < 1) s = 1;
  return s | 1;
}

// Median of one 8-bit channel from its histogram over every `step`-th row and column (the
// table fills most of the image, so a sparse sample gives the same median).
double channel_median(const cv::Mat& img, int channel, int step) {
  std::vector<long> hist(256, 0);
  long n = 0;
  for (int r = 0; r < img.rows; r += step) {
    const uchar* row = img.ptr<uchar>(r);
    for (int c = 0; c < img.cols; c += step, ++n) ++hist[row[3 * c + channel]];
  }
  const long half = (n + 1) / 2;
  long acc = 0;
  for (int v = 0; v < 256; ++v) {
    acc += hist[v];
    if (acc >= half) return v;
  }
  return 255;
}

cv::Mat grey_world(const cv::Mat& bgr, const cv::Scalar& ref) {
  cv::Mat lut(1, 256, CV_8UC3);
  for (int ch = 0; ch < 3; ++ch) {
    const int step = bgr.total() > 100000 ? 3 : 1;
    const double med = channel_median(bgr, ch, step);
    const double gain = med > 0 ? ref[ch] / med : 1.0;
    for (int v = 0; v < 256; ++v) lut.at<cv::Vec3b>(0, v)[ch] = cv::saturate_cast<uchar>(v * gain);
  }
  cv::Mat out;
  cv::LUT(bgr, lut, out);
  return out;
}

double deepest_defect(const std::vector<cv::Point>& contour) {
  if (contour.size() < 4) return 0.0;
  std::vector<int> hull;
  cv::convexHull(contour, hull, false, false);
  if (hull.size() < 3) return 0.0;
  std::vector<cv::Vec4i> defects;
  try {
    cv::convexityDefects(contour, hull, defects);
  } catch (const cv::Exception&) {
    return 0.0;  // a self-touching contour; treat as having no finger gaps
  }
  double best = 0.0;
  for (const auto& d : defects) best = std::max(best, d[3] / 256.0);
  return best;
}

// Long-axis direction from the blob's second moments, signed away from the border contact.
double axis_angle(const std::vector<cv::Point>& contour, const cv::Moments& m, const cv::Size& size) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double mu20 = m.mu20 / m.m00, mu02 = m.mu02 / m.m00, mu11 = m.mu11 / m.m00;
  const double common = std::sqrt(4 * mu11 * mu11 + (mu20 - mu02) * (mu20 - mu02));
  const double l1 = (mu20 + mu02 + common) / 2, l2 = (mu20 + mu02 - common) / 2;
  if (!(l2 > 0) || l1 / l2 < 1.2 * 1.2) return nan;  // too round for a meaningful axis
  const double theta = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
  cv::Point2d border(0, 0);
  int n = 0;
  for (const auto& p : contour)
    if (p.x <= 1 || p.y <= 1 || p.x >= size.width - 2 || p.y >= size.height - 2) {
      border += cv::Point2d(p.x, p.y);
      ++n;
    }
  if (n == 0) return nan;
  border *= 1.0 / n;
  const cv::Point2d c(m.m10 / m.m00, m.m01 / m.m00);
  cv::Point2d d(std::cos(theta), std::sin(theta));
  if (d.dot(c - border) < 0) d = -d;
  double deg = std::atan2(d.y, d.x) * 180.0 / kPi;
  if (deg < 0) deg += 360.0;
  return deg;
}

}  // namespace

SkinHandDetector::SkinHandDetector(const SkinHandParams& p) : params_(p) {
  const bool ok = p.y_min >= 0 && p.y_min <= 255 && p.cr_min <= p.cr_max && p.cb_min <= p.cb_max && p.cr_min >= 0 &&
                  p.cr_max <= 255 && p.cb_min >= 0 && p.cb_max <= 255;
  if (!ok)
    throw InvalidInput("SkinHandDetector: colour bounds must lie in [0, 255] with min <= max (y_min, cr_min..cr_max, "
                       "cb_min..cb_max)");
  if (p.open_kernel < 1 || p.close_kernel < 1)
    throw InvalidInput("SkinHandDetector: open_kernel and close_kernel must be >= 1 pixel");
  if (!(p.min_area > 0) || !(p.min_defect_depth >= 0))
    throw InvalidInput("SkinHandDetector: min_area must be > 0 and min_defect_depth >= 0");
  for (int i = 0; i < 3; ++i)
    if (!(p.table_bgr[i] > 0 && p.table_bgr[i] <= 255))
      throw InvalidInput("SkinHandDetector: table_bgr levels must be in (0, 255]");
}

cv::Mat SkinHandDetector::skin_mask(const cv::Mat& bgr) const {
  require_bgr(bgr);
  return skin_mask_at_size(bgr);
}

cv::Mat SkinHandDetector::skin_mask_at_size(const cv::Mat& bgr) const {
  const double scale = std::sqrt(static_cast<double>(bgr.total()) / kReferencePixels);
  const cv::Mat balanced = params_.grey_world ? grey_world(bgr, params_.table_bgr) : bgr;
  cv::Mat ycrcb, mask;
  cv::cvtColor(balanced, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::inRange(ycrcb, cv::Scalar(params_.y_min, params_.cr_min, params_.cb_min),
              cv::Scalar(255, params_.cr_max, params_.cb_max), mask);
  const int ko = odd_kernel(params_.open_kernel, scale), kc = odd_kernel(params_.close_kernel, scale);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {ko, ko}));
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {kc, kc}));
  return mask;
}

std::vector<HandDetection> SkinHandDetector::detect(const cv::Mat& bgr) const {
  require_bgr(bgr);
  cv::Mat work = bgr;
  if (params_.max_working_pixels > 0 && static_cast<double>(bgr.total()) > params_.max_working_pixels) {
    // A whole factor keeps INTER_AREA on its fast block-averaging path.
    const double f = std::ceil(std::sqrt(static_cast<double>(bgr.total()) / params_.max_working_pixels));
    cv::resize(bgr, work, cv::Size(), 1.0 / f, 1.0 / f, cv::INTER_AREA);
  }
  // The real factors after rounding the size to whole pixels.
  const double sx = static_cast<double>(bgr.cols) / work.cols, sy = static_cast<double>(bgr.rows) / work.rows;
  const cv::Mat mask = skin_mask_at_size(work);
  const double ratio = static_cast<double>(work.total()) / kReferencePixels;
  const double min_area = params_.min_area * ratio;
  const double min_defect = params_.min_defect_depth * std::sqrt(ratio);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<HandDetection> out;
  for (const auto& c : contours) {
    const cv::Moments m = cv::moments(c);
    const double area = m.m00;
    if (area < min_area) continue;
    const double defect = deepest_defect(c);
    if (min_defect > 0 && defect < min_defect) continue;  // no gaps between fingers: a skin-coloured object
    HandDetection d;
    const cv::Rect r = cv::boundingRect(c);
    // Working pixels [x, x + w) cover input pixels [x sx, (x + w) sx).
    d.box = cv::Rect2d(r.x * sx, r.y * sy, r.width * sx, r.height * sy);
    d.area = area * sx * sy;
    d.centroid = {(m.m10 / m.m00 + 0.5) * sx - 0.5, (m.m01 / m.m00 + 0.5) * sy - 0.5};
    d.axis_angle_deg = axis_angle(c, m, work.size());
    // Both cues saturate at twice their threshold: a clear hand scores 1, a marginal blob ~0.25.
    const double area_score = std::min(1.0, area / (2.0 * min_area));
    const double shape_score = min_defect > 0 ? std::min(1.0, defect / (2.0 * min_defect)) : 1.0;
    d.confidence = area_score * shape_score;
    out.push_back(d);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const HandDetection& a, const HandDetection& b) { return a.confidence > b.confidence; });
  return out;
}

std::optional<HandDetection> most_confident(const std::vector<HandDetection>& detections) {
  if (detections.empty()) return std::nullopt;
  return *std::max_element(detections.begin(), detections.end(), [](const HandDetection& a, const HandDetection& b) {
    return a.confidence < b.confidence;
  });
}

SkinHandParams skin_hand_params_for_camera(const Camera& camera, const HandSizes& sizes, SkinHandParams p) {
  const double mpp = std::abs(camera.position().z() - camera.plane_z()) / camera.intrinsics().fx;
  if (!(mpp > 0)) throw InvalidInput("camera scale on its work plane must be > 0 m/px, got " + std::to_string(mpp));
  // detect() multiplies lengths by sqrt(ratio) and areas by ratio, ratio = image / thesis pixels.
  const double ratio = static_cast<double>(camera.intrinsics().width) * camera.intrinsics().height / kReferencePixels;
  const double root = std::sqrt(ratio);
  p.min_area = sizes.hand_area_m2 / (mpp * mpp) / ratio;
  p.min_defect_depth = sizes.gap_depth_m / mpp / root;
  p.open_kernel = std::max(1, static_cast<int>(std::nearbyint(sizes.open_m / mpp / root)));
  p.close_kernel = std::max(1, static_cast<int>(std::nearbyint(sizes.close_m / mpp / root)));
  return p;
}

}  // namespace genlfd
