#include "genlfd/matching.hpp"

#include "genlfd/errors.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <memory>
#include <string>

namespace genlfd::vision {
namespace {

constexpr int kFlannMinRows = 1000;

int norm_for(const cv::Mat& descriptors) { return descriptors.depth() == CV_8U ? cv::NORM_HAMMING : cv::NORM_L2; }

void check_compatible(const cv::Mat& a, const cv::Mat& b) {
  if (a.cols != b.cols || a.type() != b.type())
    throw InvalidInput("descriptors of different kinds (" + std::to_string(a.cols) + " vs " + std::to_string(b.cols) +
                       " columns): use one detector for every image");
}

}  // namespace

DescriptorIndex::DescriptorIndex(const cv::Mat& train, bool use_flann, unsigned seed)
    : rows_(train.rows), cols_(train.cols), type_(train.type()) {
  // Below ~1000 rows exact brute force is as fast as building the KD-trees (measured on the thesis
  // images: 542 SIFT keypoints 170 vs 188 ms for the 5-image match, 1271: 1018 vs 453 ms).
  if (use_flann && train.depth() == CV_32F && train.rows > kFlannMinRows) {
    cvflann::seed_random(seed);  // the KD-trees choose split dimensions at random
    matcher_ = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                                                  cv::makePtr<cv::flann::SearchParams>(64));
  } else {
    matcher_ = cv::makePtr<cv::BFMatcher>(norm_for(train));
  }
  if (train.rows > 0) {
    matcher_->add(std::vector<cv::Mat>{train});
    matcher_->train();
  }
}

std::vector<std::vector<cv::DMatch>> DescriptorIndex::knn(const cv::Mat& query, int k) const {
  std::vector<std::vector<cv::DMatch>> out;
  if (query.rows == 0 || rows_ == 0) {
    out.resize(query.rows);
    return out;
  }
  if (query.cols != cols_ || query.type() != type_)
    throw InvalidInput("descriptors of different kinds (" + std::to_string(query.cols) + " vs " + std::to_string(cols_) +
                       " columns): use one detector for every image");
  matcher_->knnMatch(query, out, k);
  return out;
}

Eigen::VectorXi DescriptorIndex::ratio_matches(const cv::Mat& query, double ratio) const {
  if (!(ratio > 0.0 && ratio <= 1.0)) throw InvalidInput("ratio must be in (0, 1], got " + std::to_string(ratio));
  Eigen::VectorXi out = Eigen::VectorXi::Constant(query.rows, -1);
  const auto knn_matches = knn(query, 2);
  for (const auto& m : knn_matches) {
    if (m.empty()) continue;
    // A single train row has no second neighbour: nothing to be ambiguous with, accept it.
    if (m.size() == 1 || m[0].distance < ratio * m[1].distance) out[m[0].queryIdx] = m[0].trainIdx;
  }
  return out;
}

Eigen::VectorXi DescriptorIndex::nearest(const cv::Mat& query) const {
  Eigen::VectorXi out = Eigen::VectorXi::Constant(query.rows, -1);
  const auto knn_matches = knn(query, 1);
  for (const auto& m : knn_matches)
    if (!m.empty()) out[m[0].queryIdx] = m[0].trainIdx;
  return out;
}

Eigen::VectorXi ratio_matches(const cv::Mat& query, const cv::Mat& train, double ratio) {
  if (!(ratio > 0.0 && ratio <= 1.0)) throw InvalidInput("ratio must be in (0, 1], got " + std::to_string(ratio));
  Eigen::VectorXi out = Eigen::VectorXi::Constant(query.rows, -1);
  if (query.rows == 0 || train.rows == 0) return out;
  check_compatible(query, train);
  cv::BFMatcher matcher(norm_for(query));
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(query, train, knn, 2);
  for (const auto& m : knn) {
    if (m.empty()) continue;
    // A single train row has no second neighbour: nothing to be ambiguous with, accept it.
    if (m.size() == 1 || m[0].distance < ratio * m[1].distance) out[m[0].queryIdx] = m[0].trainIdx;
  }
  return out;
}

Eigen::VectorXi nearest_neighbours(const cv::Mat& query, const cv::Mat& train) {
  Eigen::VectorXi out = Eigen::VectorXi::Constant(query.rows, -1);
  if (query.rows == 0 || train.rows == 0) return out;
  check_compatible(query, train);
  cv::BFMatcher matcher(norm_for(query));
  std::vector<cv::DMatch> matches;
  matcher.match(query, train, matches);
  for (const auto& m : matches) out[m.queryIdx] = m.trainIdx;
  return out;
}

int refine_candidate_frames(CandidateFrames& frames, std::vector<Keypoints>& keypoints,
                            const std::vector<cv::Mat>& images, const KeypointDetector& detector) {
  const int M = frames.n_images();
  if (static_cast<int>(keypoints.size()) != M || static_cast<int>(images.size()) != M)
    throw InvalidInput("refine_candidate_frames: " + std::to_string(M) + " images of frames, " +
                       std::to_string(keypoints.size()) + " keypoint sets and " + std::to_string(images.size()) +
                       " images");
  int moved = 0;
  for (int m = 0; m < M; ++m) {
    const Eigen::VectorXi index = frames.keypoint_index.row(m).transpose();
    moved += detector.refine(images[static_cast<size_t>(m)], keypoints[static_cast<size_t>(m)], index);
    for (int i = 0; i < frames.n_frames(); ++i)
      frames.pixels[static_cast<size_t>(m)].row(i) = keypoints[static_cast<size_t>(m)].pixels.row(index[i]);
  }
  return moved;
}

CandidateFrames find_candidate_frames(const std::vector<Keypoints>& keypoints, const MatchOptions& options) {
  const int M = static_cast<int>(keypoints.size());
  if (M < 2) throw InvalidInput("need at least 2 images to find frames present in all of them, got " + std::to_string(M));
  if (options.reference < 0 || options.reference >= M)
    throw InvalidInput("reference image " + std::to_string(options.reference) + " out of range for " +
                       std::to_string(M) + " images");
  const Keypoints& ref = keypoints[options.reference];
  for (int m = 0; m < M; ++m) {
    const Keypoints& k = keypoints[m];
    if (k.image_width != ref.image_width || k.image_height != ref.image_height)
      throw InvalidInput("image " + std::to_string(m) + " is " + std::to_string(k.image_width) + "x" +
                         std::to_string(k.image_height) + " px but image " + std::to_string(options.reference) +
                         " is " + std::to_string(ref.image_width) + "x" + std::to_string(ref.image_height) +
                         ": all demonstration images must come from the same camera at the same size");
    if (k.detector != ref.detector) throw InvalidInput("image " + std::to_string(m) + " was described with another detector");
    if (k.size() == 0)
      throw InvalidInput("image " + std::to_string(m) + " has no keypoints (blank or textureless image?)");
  }

  CandidateFrames out;
  out.reference = options.reference;
  out.detector = ref.detector;
  out.image_width = ref.image_width;
  out.image_height = ref.image_height;
  out.matches_per_image.assign(M, 0);
  out.keypoints_per_image.resize(M);
  for (int m = 0; m < M; ++m) out.keypoints_per_image[m] = keypoints[m].size();

  // partner(m, i): keypoint of image m matched to reference keypoint i, -1 if none.
  const int n_ref = ref.size();
  Eigen::MatrixXi partner = Eigen::MatrixXi::Constant(M, n_ref, -1);
  for (int i = 0; i < n_ref; ++i) partner(options.reference, i) = i;
  out.matches_per_image[options.reference] = n_ref;
  std::vector<std::unique_ptr<DescriptorIndex>> index(M);
  for (int m = 0; m < M; ++m) index[m] = std::make_unique<DescriptorIndex>(keypoints[m].descriptors, options.use_flann, options.seed);
  for (int m = 0; m < M; ++m) {
    if (m == options.reference) continue;
    const Eigen::VectorXi forward = index[m]->ratio_matches(ref.descriptors, options.ratio);
    Eigen::VectorXi backward;
    if (options.mutual) backward = index[options.reference]->nearest(keypoints[m].descriptors);
    for (int i = 0; i < n_ref; ++i) {
      const int j = forward[i];
      if (j < 0 || (options.mutual && backward[j] != i)) continue;
      partner(m, i) = j;
      ++out.matches_per_image[m];
    }
  }

  std::vector<int> kept;
  for (int i = 0; i < n_ref; ++i)
    if ((partner.col(i).array() >= 0).all()) kept.push_back(i);

  if (options.cycle_check && M > 2 && !kept.empty()) {
    std::vector<char> ok(kept.size(), 1);
    for (int j = 0; j < M; ++j) {
      if (j == options.reference) continue;
      cv::Mat query(static_cast<int>(kept.size()), ref.descriptors.cols, ref.descriptors.type());
      for (size_t c = 0; c < kept.size(); ++c) keypoints[j].descriptors.row(partner(j, kept[c])).copyTo(query.row(int(c)));
      for (int k = 0; k < M; ++k) {
        if (k == options.reference || k == j) continue;
        const Eigen::VectorXi nn = index[k]->nearest(query);
        for (size_t c = 0; c < kept.size(); ++c)
          if (nn[int(c)] != partner(k, kept[c])) ok[c] = 0;
      }
    }
    std::vector<int> consistent;
    for (size_t c = 0; c < kept.size(); ++c)
      if (ok[c]) consistent.push_back(kept[c]);
    kept.swap(consistent);
  }

  const int n = static_cast<int>(kept.size());
  out.keypoint_index.resize(M, n);
  out.angles_deg.resize(M, n);
  out.responses.resize(M, n);
  out.pixels.resize(M);
  out.descriptors.resize(M);
  for (int m = 0; m < M; ++m) {
    Eigen::VectorXi idx(n);
    for (int c = 0; c < n; ++c) idx[c] = partner(m, kept[c]);
    out.keypoint_index.row(m) = idx.transpose();
    const Keypoints sub = keypoints[m].subset(idx);
    out.pixels[m] = sub.pixels;
    out.angles_deg.row(m) = sub.angles_deg.transpose();
    out.responses.row(m) = sub.responses.transpose();
    out.descriptors[m] = sub.descriptors;
  }
  return out;
}

}  // namespace genlfd::vision
