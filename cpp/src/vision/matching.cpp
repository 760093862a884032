#include "genlfd/matching.hpp"

#include "genlfd/errors.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <limits>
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
    std::vector<int> seen;  // the frames seen in image m
    for (int i = 0; i < frames.n_frames(); ++i)
      if (frames.seen(m, i)) seen.push_back(i);
    Eigen::VectorXi index(static_cast<int>(seen.size()));
    for (size_t s = 0; s < seen.size(); ++s) index[int(s)] = frames.keypoint_index(m, seen[s]);
    moved += detector.refine(images[static_cast<size_t>(m)], keypoints[static_cast<size_t>(m)], index);
    for (size_t s = 0; s < seen.size(); ++s)
      frames.pixels[static_cast<size_t>(m)].row(seen[s]) = keypoints[static_cast<size_t>(m)].pixels.row(index[int(s)]);
  }
  return moved;
}

Eigen::VectorXd CandidateFrames::mean_responses() const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n_frames());
  for (int i = 0; i < n_frames(); ++i) {
    int seen_in = 0;
    for (int m = 0; m < n_images(); ++m)
      if (seen(m, i)) {
        out[i] += responses(m, i);
        ++seen_in;
      }
    out[i] = seen_in ? out[i] / seen_in : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

namespace {

// partner(m, i): keypoint of image m matched to keypoint i of image r under rules 1-2, -1 if
// none (row r holds i itself). Counts the matches per image into @p matches when given.
Eigen::MatrixXi match_to(const std::vector<Keypoints>& keypoints, int r, const MatchOptions& options,
                         const std::vector<std::unique_ptr<DescriptorIndex>>& index, std::vector<int>* matches) {
  const int M = static_cast<int>(keypoints.size()), n_ref = keypoints[r].size();
  Eigen::MatrixXi partner = Eigen::MatrixXi::Constant(M, n_ref, -1);
  for (int i = 0; i < n_ref; ++i) partner(r, i) = i;
  if (matches) (*matches)[r] = n_ref;
  for (int m = 0; m < M; ++m) {
    if (m == r) continue;
    const Eigen::VectorXi forward = index[m]->ratio_matches(keypoints[r].descriptors, options.ratio);
    Eigen::VectorXi backward;
    if (options.mutual) backward = index[r]->nearest(keypoints[m].descriptors);
    for (int i = 0; i < n_ref; ++i) {
      const int j = forward[i];
      if (j < 0 || (options.mutual && backward[j] != i)) continue;
      partner(m, i) = j;
      if (matches) ++(*matches)[m];
    }
  }
  return partner;
}

// Rule 3 over the tracks (columns of @p partner named by @p tracks) of reference image r: for
// every pair (j, k) of other images a track is seen in, the nearest neighbour in image k of its
// image-j keypoint is its image-k keypoint. Returns the tracks that pass, in order.
std::vector<int> cycle_consistent(const std::vector<Keypoints>& keypoints, int r, const Eigen::MatrixXi& partner,
                                  const std::vector<int>& tracks,
                                  const std::vector<std::unique_ptr<DescriptorIndex>>& index) {
  const int M = static_cast<int>(keypoints.size());
  std::vector<char> ok(tracks.size(), 1);
  for (int j = 0; j < M; ++j) {
    if (j == r) continue;
    std::vector<size_t> in_j;
    for (size_t c = 0; c < tracks.size(); ++c)
      if (partner(j, tracks[c]) >= 0) in_j.push_back(c);
    if (in_j.empty()) continue;
    cv::Mat query(static_cast<int>(in_j.size()), keypoints[j].descriptors.cols, keypoints[j].descriptors.type());
    for (size_t q = 0; q < in_j.size(); ++q)
      keypoints[j].descriptors.row(partner(j, tracks[in_j[q]])).copyTo(query.row(int(q)));
    for (int k = 0; k < M; ++k) {
      if (k == r || k == j) continue;
      const Eigen::VectorXi nn = index[k]->nearest(query);
      for (size_t q = 0; q < in_j.size(); ++q) {
        const int want = partner(k, tracks[in_j[q]]);
        if (want >= 0 && nn[int(q)] != want) ok[in_j[q]] = 0;
      }
    }
  }
  std::vector<int> out;
  for (size_t c = 0; c < tracks.size(); ++c)
    if (ok[c]) out.push_back(tracks[c]);
  return out;
}

}  // namespace

CandidateFrames find_candidate_frames(const std::vector<Keypoints>& keypoints, const MatchOptions& options) {
  const int M = static_cast<int>(keypoints.size());
  if (M < 2) throw InvalidInput("need at least 2 images to find frames present in all of them, got " + std::to_string(M));
  if (options.reference < 0 || options.reference >= M)
    throw InvalidInput("reference image " + std::to_string(options.reference) + " out of range for " +
                       std::to_string(M) + " images");
  if (options.max_missing < 0 || options.max_missing > M - 2)
    throw InvalidInput("max_missing must be in 0.." + std::to_string(M - 2) + " for " + std::to_string(M) +
                       " images (a frame must be seen in two at least), got " + std::to_string(options.max_missing));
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
  std::vector<std::unique_ptr<DescriptorIndex>> index(M);
  for (int m = 0; m < M; ++m) index[m] = std::make_unique<DescriptorIndex>(keypoints[m].descriptors, options.use_flann, options.seed);

  // The accepted tracks: per frame, its keypoint in every image (-1: not seen). Complete frames
  // first (reference image, rules 1-3), then the partly seen ones by reference image.
  std::vector<Eigen::VectorXi> tracks;
  std::vector<int> references{options.reference};
  for (int m = 0; m < M && static_cast<int>(references.size()) <= options.max_missing; ++m)
    if (m != options.reference) references.push_back(m);
  std::vector<std::vector<char>> taken(M);  // a keypoint belongs to one frame at most
  for (int m = 0; m < M; ++m) taken[m].assign(keypoints[m].size(), 0);
  std::vector<Eigen::VectorXi> partial;
  for (size_t ri = 0; ri < references.size(); ++ri) {
    const int r = references[ri];
    const Eigen::MatrixXi partner = match_to(keypoints, r, options, index, ri == 0 ? &out.matches_per_image : nullptr);
    std::vector<int> complete, part;
    for (int i = 0; i < partner.cols(); ++i) {
      const int seen = static_cast<int>((partner.col(i).array() >= 0).count());
      if (seen == M && ri == 0) complete.push_back(i);
      else if (seen < M && seen >= M - options.max_missing) part.push_back(i);
    }
    if (options.cycle_check && M > 2) {
      complete = cycle_consistent(keypoints, r, partner, complete, index);
      part = cycle_consistent(keypoints, r, partner, part, index);
    }
    for (int i : complete) {
      tracks.push_back(partner.col(i));
      for (int m = 0; m < M; ++m) taken[m][partner(m, i)] = 1;
    }
    for (int i : part) partial.push_back(partner.col(i));
  }
  for (const Eigen::VectorXi& t : partial) {  // in reference order; a keypoint already used makes it a duplicate
    bool free = true;
    for (int m = 0; m < M && free; ++m) free = t[m] < 0 || !taken[m][t[m]];
    if (!free) continue;
    tracks.push_back(t);
    for (int m = 0; m < M; ++m)
      if (t[m] >= 0) taken[m][t[m]] = 1;
  }

  const int n = static_cast<int>(tracks.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.keypoint_index.resize(M, n);
  out.angles_deg.setConstant(M, n, nan);
  out.responses.setConstant(M, n, nan);
  out.pixels.assign(M, Eigen::MatrixX2d::Constant(n, 2, nan));
  out.descriptors.resize(M);
  for (int m = 0; m < M; ++m) {
    const Keypoints& k = keypoints[m];
    out.descriptors[m] = cv::Mat::zeros(n, k.descriptors.cols, k.descriptors.type());
    for (int c = 0; c < n; ++c) {
      const int j = tracks[c][m];
      out.keypoint_index(m, c) = j;
      if (j < 0) continue;
      out.pixels[m].row(c) = k.pixels.row(j);
      out.angles_deg(m, c) = k.angles_deg[j];
      out.responses(m, c) = k.responses[j];
      k.descriptors.row(j).copyTo(out.descriptors[m].row(c));
    }
  }
  return out;
}

}  // namespace genlfd::vision
