#pragma once
/// @file keypoints.hpp
/// Keypoints of one image: pixel position, orientation, response and descriptor (GENLFD.md 1.1).
/// SIFT is the default (the thesis's SURF is not in OpenCV 4.6); ORB and AKAZE are selectable.

#include "genlfd/working_resolution.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>

namespace cv {
class Feature2D;
}

namespace genlfd::vision {

/// Which OpenCV detector/descriptor to use.
enum class Detector { SIFT, ORB, AKAZE };

/// "sift", "orb" or "akaze" (any case). @throws InvalidInput for any other name.
Detector detector_from_name(const std::string& name);
/// Lower-case name of @p detector.
std::string detector_name(Detector detector);

struct DetectorOptions {
  Detector detector = Detector::SIFT;
  /// Keep at most this many keypoints, the strongest by response; 0 = the detector's own default
  /// (SIFT and AKAZE: all; ORB: 5000, since OpenCV's 500 is too few for a 1216-px image).
  int max_keypoints = 0;
  /// SIFT only: re-estimate each angle as the magnitude-weighted circular mean of the gradient
  /// directions near OpenCV's 10-degree-bin peak (same window and scale as SIFT's orientation
  /// step). OpenCV's 36-bin histogram with parabolic interpolation leaves about 1 degree of
  /// jitter per keypoint; averaging the gradients themselves roughly halves it. The descriptor is
  /// still computed by OpenCV at its own angle.
  bool refine_angles = true;
  /// Gaussian pre-smoothing (sigma, pixels) before detection; 0 = none. Thin rendered lines alias
  /// differently at every object rotation, which changes their descriptors more than SIFT's
  /// invariance can absorb; a light blur removes that (on the thesis's cube, 0 -> 3 frames
  /// matched in all five images) and drops table-grain keypoints, which also makes SIFT faster.
  double blur_sigma = 1.0;
  /// Working resolution (working_resolution.hpp): an image whose longer side exceeds
  /// max_working_side is detected reduced to working_side on its longer side; positions and sizes
  /// come back in full-resolution pixels. 0 = always detect at full resolution. blur_sigma is in
  /// working pixels.
  int max_working_side = kMaxWorkingSide;
  int working_side = kWorkingSide;
  /// SIFT on a reduced image: KeypointDetector::refine() re-localises the keypoints it is given
  /// at full resolution (refine_keypoint_positions()); false makes refine() do nothing.
  bool refine_positions = true;
};

/// The refinement of DetectorOptions::refine_angles on keypoints of @p grey (8-bit). @p sigmas
/// are the keypoints' scales (SIFT: size / 2) in pixels; angles in OpenCV degrees, updated in place.
void refine_keypoint_angles(const cv::Mat& grey, const Eigen::MatrixX2d& pixels, const Eigen::VectorXd& sigmas,
                            Eigen::VectorXd& angles_deg);

/// The keypoints of one image. Positions are OpenCV pixels: 0-based (column, row) of the pixel
/// centre. Angles are OpenCV's: degrees in [0, 360), clockwise as seen on screen (from the +column
/// axis towards +row); converting them to a world rotation is the camera's job.
struct Keypoints {
  Eigen::MatrixX2d pixels;     ///< (n, 2) column, row
  Eigen::VectorXd angles_deg;  ///< (n)
  Eigen::VectorXd responses;   ///< (n) detector response ("detection confidence")
  Eigen::VectorXd sizes;       ///< (n) diameter of the keypoint's neighbourhood, pixels
  cv::Mat descriptors;         ///< (n, D): CV_32F for SIFT, CV_8U (binary) for ORB/AKAZE
  Detector detector = Detector::SIFT;
  int image_width = 0;   ///< the image's (full-resolution) size: the pixels' frame
  int image_height = 0;
  int working_width = 0;  ///< size detection ran at (working_resolution.hpp); 0 = not recorded
  int working_height = 0;

  int size() const { return static_cast<int>(pixels.rows()); }
  /// True for binary descriptors, compared with the Hamming distance.
  bool binary() const { return detector != Detector::SIFT; }
  /// The keypoints at @p indices, in that order.
  Keypoints subset(const Eigen::VectorXi& indices) const;
};

/// Detects and describes keypoints. Construct once and reuse: creating the OpenCV detector is not
/// free. detect() is const and safe to call from several threads on different images.
class KeypointDetector {
public:
  explicit KeypointDetector(DetectorOptions options = {});

  /// @param image 8-bit grey, BGR or BGRA image. @throws InvalidInput if it is empty or not 8-bit.
  /// An image without texture gives an empty set, not an error; callers that need keypoints
  /// (matching) say so.
  /// Detection runs at working_resolution(); the keypoints are in @p image's pixels.
  Keypoints detect(const cv::Mat& image) const;

  /// The working resolution of a @p width x @p height image under these options.
  WorkingResolution working_resolution(int width, int height) const;

  /// Re-localises keypoints @p indices of @p keypoints (detected on @p image by detect()) at full
  /// resolution, when they were detected on a reduced image by SIFT and refine_positions is on;
  /// otherwise does nothing. @return how many moved.
  int refine(const cv::Mat& image, Keypoints& keypoints, const Eigen::VectorXi& indices) const;

  const DetectorOptions& options() const { return options_; }

private:
  DetectorOptions options_;
  cv::Ptr<cv::Feature2D> impl_;
};

/// 8-bit single-channel view or copy of @p image; @p what names the image in error messages.
cv::Mat to_grey(const cv::Mat& image, const std::string& what);

}  // namespace genlfd::vision
