#pragma once
/// @file working_resolution.hpp
/// Keypoints of large photos: detected at a working resolution, reported in full-resolution
/// pixels, and re-localised at full resolution where that is worth its cost.
///
/// Why. SIFT's cost and memory grow with the pixel count, and OpenCV's SIFT first doubles the
/// image: on a 12-megapixel (4096 x 3072) photo its first octave alone holds 11 float images of
/// 8192 x 6144 (2.2 GB). A 6-demonstration task of such photos needed 3.2 GB and 36-96 s to train
/// (the machine's load), against 0.4 GB and 4-7 s for the same photos at 1216 x 912 (the thesis
/// camera). A table-top object spans hundreds of pixels at 1216 px already, so the extra detail of
/// a phone photo mostly adds keypoints of sensor noise and texture grain, not frames.
///
/// The rule (working_resolution()): an image whose longer side is at most `max_side` (1600 px) is
/// used as it is; a larger one is reduced (cv::INTER_AREA, an area average like a coarser
/// sensor) so that its longer side is `target_side` (1216 px, the thesis camera's, the size the
/// detector defaults were tuned on), keeping the aspect ratio. Coordinates map back per axis with
/// pixel centres aligned, x_full = (x_work + 0.5) * W / w - 0.5; sizes scale by the mean factor;
/// angles are carried through the (nearly isotropic) scaling exactly. The camera calibration
/// stays the full image's.
///
/// Refinement (refine_keypoint_positions()): a keypoint found at the working resolution is known
/// to about a fraction of a working pixel, several full-resolution pixels. For the keypoints that
/// become frames (the candidate frames in training, the matched members in a new scene: tens to
/// hundreds, not thousands), the extremum of the difference of Gaussians at the keypoint's own
/// scale is searched again on the full-resolution image, in a window of a few sigma around the
/// mapped position, with a quadratic sub-pixel fit. Cost and accuracy of both steps are measured
/// by `genlfd bench photos-12mp` (docs/frames-from-images.md quotes them).

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace genlfd::vision {

struct Keypoints;

/// Default longest side up to which an image is used as it is, pixels.
constexpr int kMaxWorkingSide = 1600;
/// Default longest side a larger image is reduced to, pixels (the thesis camera's 1216 px).
constexpr int kWorkingSide = 1216;

/// Size of the image detection runs on, and how its pixels map to the full image's.
struct WorkingResolution {
  int width = 0, height = 0;  ///< working image size, pixels
  double scale_x = 1.0;       ///< full-resolution pixels per working pixel, columns
  double scale_y = 1.0;       ///< the same, rows
  bool reduced() const { return scale_x != 1.0 || scale_y != 1.0; }
  /// Working (column, row) -> full-resolution (column, row), pixel centres aligned.
  Eigen::Vector2d to_full(double x, double y) const {
    return {(x + 0.5) * scale_x - 0.5, (y + 0.5) * scale_y - 0.5};
  }
};

/// The rule above for a @p width x @p height image. @p max_side 0 means never reduce.
/// @throws InvalidInput for a non-positive size, a negative max_side, or target_side < 16 or
///         greater than max_side.
WorkingResolution working_resolution(int width, int height, int max_side = kMaxWorkingSide,
                                     int target_side = kWorkingSide);

/// Re-localises keypoints @p indices (into @p keypoints; -1 entries and repeats are skipped) on
/// the full-resolution image @p image (8-bit grey, BGR or BGRA; the keypoints' own size): for each,
/// the strongest extremum of the difference of Gaussians at its scale (sigma = size / 2, ratio
/// 2^(1/3) as SIFT's) within half a sigma (at least 2 px of the refinement grid) of its position,
/// with a quadratic sub-pixel fit. A keypoint of large scale is refined on an integer area
/// reduction of its window (sigma 4-8 px there), so one costs about 0.1 ms whatever its
/// size; the grid is still finer relative to sigma than SIFT's octaves (1.6-3.2 px of sigma).
/// A keypoint whose window leaves the image, whose search finds no interior extremum of its sign,
/// or whose fit does not converge keeps its position. Angles, sizes and descriptors are unchanged.
/// @return how many keypoints moved
/// @throws InvalidInput for an image that is not 8-bit with 1, 3 or 4 channels, or an index out
///         of range
int refine_keypoint_positions(const cv::Mat& image, Keypoints& keypoints, const Eigen::VectorXi& indices);

}  // namespace genlfd::vision
