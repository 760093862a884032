#pragma once
/// @file matching.hpp
/// Candidate frames: keypoints found in every one of the M demonstration images (GENLFD.md 1.2).
///
/// The rule. Image `reference` (default 0) is matched to every other image j:
///  1. ratio test: the reference keypoint's nearest neighbour in j is closer than `ratio` times the
///     second nearest (Lowe's test; the original used 0.7);
///  2. mutual consistency: that neighbour's own nearest neighbour in the reference image is the
///     reference keypoint (so no two reference keypoints share a partner);
///  3. optionally (`cycle_check`, on by default), consistency between the other images: for every
///     pair (j, k) of non-reference images, the nearest neighbour of the image-j partner among the
///     keypoints of image k is the image-k partner.
/// A reference keypoint matched in every image under 1-3 becomes one candidate frame. The
/// original matched every pair but only read the image-1 slice (reference-code 3.4-3.5), which is
/// rule 1 alone with reference 0.
///
/// Partly seen frames (`max_missing` > 0). An object at the image's edge or behind the robot in
/// one demonstration has no keypoint seen in every image, so it has no candidate frame under the
/// rule above. With `max_missing` = k, a keypoint seen in all images but at most k (rules 1-2 to
/// its reference image, rule 3 between the images it is seen in) is a candidate as well, with
/// keypoint_index -1 and NaN pixels, angle and response where it is not seen. Each is found from
/// one of the first k + 1 images as reference (the others in order after `reference`): a
/// keypoint missing from at most k images is seen in one of them. The frames seen in every image
/// come first and are exactly those of `max_missing` = 0, in the same order, so asking for
/// partly seen frames leaves the complete ones as they were.

#include "genlfd/keypoints.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <vector>

namespace genlfd::vision {

struct MatchOptions {
  double ratio = 0.7;      ///< Lowe ratio, in (0, 1]
  bool mutual = true;      ///< rule 2
  bool cycle_check = true; ///< rule 3
  int reference = 0;       ///< index of the reference image
  /// Approximate nearest neighbours (FLANN KD-trees, seeded) for float descriptor tables of more
  /// than 1000 rows: twice as fast as brute force on 1271-keypoint SIFT sets and loses almost no
  /// true matches; smaller tables are searched exactly.
  bool use_flann = true;
  unsigned seed = 0;
  /// Images a candidate may be missing from (see above); 0 = seen in every image. At most M - 2.
  int max_missing = 0;
};

/// Nearest-neighbour search over one descriptor table: FLANN KD-trees (seeded, reproducible) for
/// large float tables when asked, brute force otherwise (Hamming for binary descriptors).
class DescriptorIndex {
public:
  DescriptorIndex(const cv::Mat& train, bool use_flann, unsigned seed = 0);
  /// The k nearest train rows of every query row, nearest first.
  std::vector<std::vector<cv::DMatch>> knn(const cv::Mat& query, int k) const;
  /// For each query row, its nearest train row if it passes the ratio test, else -1.
  Eigen::VectorXi ratio_matches(const cv::Mat& query, double ratio) const;
  /// Nearest train row of every query row (-1 if the table is empty).
  Eigen::VectorXi nearest(const cv::Mat& query) const;
  int size() const { return rows_; }

private:
  cv::Ptr<cv::DescriptorMatcher> matcher_;
  int rows_ = 0, cols_ = 0, type_ = 0;
};

/// Candidate frames across M images. Frame i is keypoint keypoint_index(m, i) of image m, or not
/// seen there when that is -1 (then its pixels, angle and response in image m are NaN and its
/// descriptor row is zero).
struct CandidateFrames {
  Eigen::MatrixXi keypoint_index;         ///< (M, n)
  std::vector<Eigen::MatrixX2d> pixels;   ///< M x (n, 2), OpenCV pixels (column, row)
  Eigen::MatrixXd angles_deg;             ///< (M, n), OpenCV keypoint angles
  Eigen::MatrixXd responses;              ///< (M, n)
  std::vector<cv::Mat> descriptors;       ///< M x (n, D)
  /// Per image: reference keypoints matched to it by rules 1-2 (the reference image: its keypoint
  /// count). Shows which image matches poorly before the all-images requirement.
  std::vector<int> matches_per_image;
  std::vector<int> keypoints_per_image;   ///< keypoints detected in each image
  int reference = 0;
  Detector detector = Detector::SIFT;
  int image_width = 0;
  int image_height = 0;

  int n_images() const { return static_cast<int>(keypoint_index.rows()); }
  int n_frames() const { return static_cast<int>(keypoint_index.cols()); }
  bool seen(int m, int i) const { return keypoint_index(m, i) >= 0; }
  /// Frame i is seen in every image.
  bool complete(int i) const { return (keypoint_index.col(i).array() >= 0).all(); }
  /// Mean response of each frame over the images it is seen in, (n).
  Eigen::VectorXd mean_responses() const;
};

/// Candidate frames of the images whose keypoints are @p keypoints (one set per image).
/// @throws InvalidInput if fewer than 2 sets, if the sets come from images of different sizes or
/// different detectors, or if an image has no keypoints.
CandidateFrames find_candidate_frames(const std::vector<Keypoints>& keypoints, const MatchOptions& options = {});

/// Re-localises the keypoints that became frames at full resolution (KeypointDetector::refine(),
/// working_resolution.hpp) and copies their new positions into @p frames' pixels: the frames, not
/// every keypoint, set the task parameters, so only they pay for the full-resolution window.
/// @param keypoints the sets @p frames was found from (updated in place)
/// @param images the full-resolution images they were detected on, in the same order
/// @return keypoints moved, over all images
/// @throws InvalidInput if the counts or sizes disagree
int refine_candidate_frames(CandidateFrames& frames, std::vector<Keypoints>& keypoints,
                            const std::vector<cv::Mat>& images, const KeypointDetector& detector);

/// One-directional ratio-test matches: for each query row, the index of its nearest train row if
/// it passes the ratio test, else -1. Uses L2 for float descriptors, Hamming for binary ones.
Eigen::VectorXi ratio_matches(const cv::Mat& query, const cv::Mat& train, double ratio);

/// Index of the nearest train row of every query row (-1 if @p train is empty).
Eigen::VectorXi nearest_neighbours(const cv::Mat& query, const cv::Mat& train);

}  // namespace genlfd::vision
