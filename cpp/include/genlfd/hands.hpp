#pragma once
/// @file hands.hpp
/// Hand detection for hand frames (GENLFD.md 1.4): a detector interface and a default detector
/// with no learned weights (skin colour with a luminance gate, plus shape checks).
///
/// A hand frame sits at the centre of the most confident detection's box with a zero image
/// angle; it then goes through the camera like a keypoint (Camera::keypoint_yaw with angle 0).

#include <opencv2/core.hpp>
#include "genlfd/camera.hpp"
#include <optional>
#include <vector>

namespace genlfd {

/// One detected hand. Pixels are 0-based (u = column, v = row).
struct HandDetection {
  cv::Rect2d box;            ///< bounding box: x, y (top-left), width, height, pixels
  double confidence = 0.0;   ///< in (0, 1]; higher is more certain
  double area = 0.0;         ///< blob area, pixels
  cv::Point2d centroid;      ///< blob centroid, pixels
  /// Direction of the blob's long axis (OpenCV angle sense: degrees from +u towards +v, in
  /// [0, 360)), signed to point away from where the blob touches the image border (the wrist);
  /// NaN if the blob does not touch the border or is too round to have an axis.
  double axis_angle_deg = 0.0;
  /// Centre of the box: where the hand frame goes.
  cv::Point2d centre() const { return {box.x + box.width / 2.0, box.y + box.height / 2.0}; }
};

/// What every hand detector offers: detections sorted by confidence, most confident first.
class HandDetector {
public:
  virtual ~HandDetector() = default;
  /// @param bgr 8-bit 3-channel BGR image
  /// @throws InvalidInput if the image is empty or not 8-bit BGR
  virtual std::vector<HandDetection> detect(const cv::Mat& bgr) const = 0;
};

/// Thresholds of the skin detector. Colour bounds are 8-bit YCrCb levels after the grey-world
/// step; sizes are for a 912 x 1216 image and scale with the image's size (lengths by the
/// square root of the pixel-count ratio, areas by the ratio).
struct SkinHandParams {
  /// Scale each channel so its image median equals `table_bgr`: removes the light's colour cast
  /// when a neutral table fills most of the image (the thesis and simulated scenes).
  bool grey_world = true;
  cv::Scalar table_bgr{118.9, 114.5, 116.2};
  double y_min = 140.0;   ///< luminance gate: rejects wood, whose chroma overlaps skin but is darker
  double cr_min = 138.0, cr_max = 165.0;
  double cb_min = 100.0, cb_max = 125.0;
  int open_kernel = 5;     ///< removes specks (ellipse, pixels)
  int close_kernel = 15;   ///< closes gaps between fingers (ellipse, pixels)
  double min_area = 15000.0;        ///< smallest hand blob, pixels
  double min_defect_depth = 10.0;   ///< deepest convexity defect (between fingers), pixels; 0 disables
  /// Larger images are shrunk (area averaging) to about this many pixels before segmenting: a
  /// hand is large, and half resolution gives the same boxes on the thesis images at a quarter
  /// of the cost. Results are reported in the input image's pixels. 0 disables.
  double max_working_pixels = 400000.0;
};

/// Default detector: skin-colour segmentation with shape checks (area, finger gaps).
class SkinHandDetector : public HandDetector {
public:
  explicit SkinHandDetector(const SkinHandParams& params = SkinHandParams());
  std::vector<HandDetection> detect(const cv::Mat& bgr) const override;
  /// The binary skin mask (after grey-world, colour gate and morphology) at the image's own
  /// size, for inspection.
  cv::Mat skin_mask(const cv::Mat& bgr) const;
  const SkinHandParams& params() const { return params_; }

private:
  cv::Mat skin_mask_at_size(const cv::Mat& bgr) const;
  SkinHandParams params_;
};

/// The detection a hand frame is made from (the most confident), if any.
std::optional<HandDetection> most_confident(const std::vector<HandDetection>& detections);

/// Sizes of a hand on the work plane, metres. The defaults are the thesis's pixel thresholds
/// (SkinHandParams) converted with the thesis camera's 0.364 mm per pixel.
struct HandSizes {
  static constexpr double kThesisMetresPerPixel = 0.00036369287121409516;
  double hand_area_m2 = 15000 * kThesisMetresPerPixel * kThesisMetresPerPixel;  ///< smallest hand
  double gap_depth_m = 10 * kThesisMetresPerPixel;  ///< deepest gap between fingers
  double open_m = 5 * kThesisMetresPerPixel;        ///< speck removal kernel
  double close_m = 15 * kThesisMetresPerPixel;      ///< finger-gap closing kernel
};

/// Thresholds for a camera that sees the table at another scale than the thesis camera (a
/// simulator's 640 x 480 camera sees 1.7 mm per pixel, the thesis camera 0.36 mm): the pixel
/// thresholds otherwise scale with the image size only. @p colour supplies the colour gates.
/// @throws InvalidInput if the camera's scale on its work plane is not positive
SkinHandParams skin_hand_params_for_camera(const Camera& camera, const HandSizes& sizes = {},
                                           SkinHandParams colour = {});

}  // namespace genlfd
