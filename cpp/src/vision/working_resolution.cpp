#include "genlfd/working_resolution.hpp"

#include "genlfd/errors.hpp"
#include "genlfd/keypoints.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace genlfd::vision {

WorkingResolution working_resolution(int width, int height, int max_side, int target_side) {
  if (width <= 0 || height <= 0)
    throw InvalidInput("working_resolution: image size must be positive, got " + std::to_string(width) + "x" +
                       std::to_string(height));
  if (max_side < 0) throw InvalidInput("max_working_side must be >= 0 (0 = always full resolution)");
  if (max_side > 0 && (target_side < 16 || target_side > max_side))
    throw InvalidInput("working_side must be in [16, max_working_side = " + std::to_string(max_side) + "], got " +
                       std::to_string(target_side));
  WorkingResolution out;
  out.width = width;
  out.height = height;
  const int longest = std::max(width, height);
  if (max_side == 0 || longest <= max_side) return out;
  const double s = static_cast<double>(target_side) / longest;
  out.width = std::max(1, static_cast<int>(std::lround(width * s)));
  out.height = std::max(1, static_cast<int>(std::lround(height * s)));
  out.scale_x = static_cast<double>(width) / out.width;
  out.scale_y = static_cast<double>(height) / out.height;
  return out;
}

namespace {

constexpr double kSiftStep = 1.2599210498948732;  // 2^(1/3): SIFT's scale ratio between DoG layers
constexpr double kMaxGridSigma = 8.0;             // keypoint sigma on the refinement grid, at most

// The refined full-resolution position of a keypoint at @p p with scale @p sigma (full px), or
// false if it should keep its position.
bool refine_one(const cv::Mat& image, const Eigen::Vector2d& p, double sigma, Eigen::Vector2d& out) {
  if (!(sigma > 0.5) || !p.allFinite()) return false;
  // Grid: whole full-resolution pixels, or blocks of d x d of them for a large keypoint.
  const int d = std::max(1, static_cast<int>(std::floor(sigma / (kMaxGridSigma / 2))));
  const double s = sigma / d;
  const double search = std::max(2.0, s / 2);
  const int half = static_cast<int>(std::ceil(3.0 * kSiftStep * s + search + 2));
  const int cells = 2 * half + 1;
  // Window origin (full px) so that grid cell `half` holds the keypoint's pixel.
  const int cx = static_cast<int>(std::floor((p.x() + 0.5) / d)), cy = static_cast<int>(std::floor((p.y() + 0.5) / d));
  const int x0 = (cx - half) * d, y0 = (cy - half) * d, side = cells * d;
  if (x0 < 0 || y0 < 0 || x0 + side > image.cols || y0 + side > image.rows) return false;
  cv::Mat crop = image(cv::Rect(x0, y0, side, side)), grey, f;
  if (crop.channels() == 3) cv::cvtColor(crop, grey, cv::COLOR_BGR2GRAY);
  else if (crop.channels() == 4) cv::cvtColor(crop, grey, cv::COLOR_BGRA2GRAY);
  else grey = crop;
  grey.convertTo(f, CV_32F, 1.0 / 255.0);
  if (d > 1) {
    cv::Mat reduced;
    cv::resize(f, reduced, cv::Size(cells, cells), 0, 0, cv::INTER_AREA);
    f = reduced;
  }
  // The area average already blurs by about d / sqrt(12) full px, 0.29 grid px.
  const double s1 = std::sqrt(std::max(0.25, s * s - (d > 1 ? 1.0 / 12 : 0.0)));
  cv::Mat g1, g2, dog;
  cv::GaussianBlur(f, g1, cv::Size(), s1, s1, cv::BORDER_REFLECT);
  cv::GaussianBlur(f, g2, cv::Size(), kSiftStep * s1, kSiftStep * s1, cv::BORDER_REFLECT);
  dog = g2 - g1;
  // The keypoint on the grid, and the sign of its extremum (a bright or a dark blob).
  const double gx = (p.x() - x0 + 0.5) / d - 0.5, gy = (p.y() - y0 + 0.5) / d - 0.5;
  const auto at = [&](int x, int y) { return static_cast<double>(dog.at<float>(y, x)); };
  const double centre = at(static_cast<int>(std::lround(gx)), static_cast<int>(std::lround(gy)));
  if (centre == 0.0) return false;
  const double sign = centre > 0 ? 1.0 : -1.0;
  int bx = -1, by = -1;
  double best = -1e300;
  const int r = static_cast<int>(std::ceil(search));
  for (int y = static_cast<int>(std::lround(gy)) - r; y <= static_cast<int>(std::lround(gy)) + r; ++y)
    for (int x = static_cast<int>(std::lround(gx)) - r; x <= static_cast<int>(std::lround(gx)) + r; ++x) {
      if ((x - gx) * (x - gx) + (y - gy) * (y - gy) > search * search) continue;
      if (sign * at(x, y) > best) best = sign * at(x, y), bx = x, by = y;
    }
  if (bx < 1 || by < 1 || bx >= cells - 1 || by >= cells - 1) return false;
  // An extremum inside the search disc, not a slope cut off at its edge.
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if ((dx || dy) && sign * at(bx + dx, by + dy) > best) return false;
  const double dxv = (at(bx + 1, by) - at(bx - 1, by)) / 2, dyv = (at(bx, by + 1) - at(bx, by - 1)) / 2;
  const double dxx = at(bx + 1, by) + at(bx - 1, by) - 2 * at(bx, by);
  const double dyy = at(bx, by + 1) + at(bx, by - 1) - 2 * at(bx, by);
  const double dxy = (at(bx + 1, by + 1) - at(bx + 1, by - 1) - at(bx - 1, by + 1) + at(bx - 1, by - 1)) / 4;
  const double det = dxx * dyy - dxy * dxy;
  if (!(det > 0) || !(sign * dxx < 0)) return false;  // not a peak of the right sign
  const double ox = -(dyy * dxv - dxy * dyv) / det, oy = -(dxx * dyv - dxy * dxv) / det;
  if (!(std::abs(ox) <= 1.0 && std::abs(oy) <= 1.0)) return false;
  out = {x0 + (bx + ox + 0.5) * d - 0.5, y0 + (by + oy + 0.5) * d - 0.5};
  return true;
}

}  // namespace

int refine_keypoint_positions(const cv::Mat& image, Keypoints& keypoints, const Eigen::VectorXi& indices) {
  const int c = image.channels();
  if (image.empty() || image.depth() != CV_8U || (c != 1 && c != 3 && c != 4))
    throw InvalidInput("refine_keypoint_positions: image must be a non-empty 8-bit grey, BGR or BGRA image");
  std::vector<char> done(static_cast<size_t>(keypoints.size()), 0);
  int moved = 0;
  for (Eigen::Index k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    if (i < 0) continue;
    if (i >= keypoints.size())
      throw InvalidInput("refine_keypoint_positions: index " + std::to_string(i) + " out of range (" +
                         std::to_string(keypoints.size()) + " keypoints)");
    if (done[static_cast<size_t>(i)]) continue;
    done[static_cast<size_t>(i)] = 1;
    Eigen::Vector2d q;
    if (refine_one(image, keypoints.pixels.row(i).transpose(), keypoints.sizes[i] / 2, q)) {
      keypoints.pixels.row(i) = q.transpose();
      ++moved;
    }
  }
  return moved;
}

}  // namespace genlfd::vision
