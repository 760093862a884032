// The task model file (docs/task-model-format.md): magic, header length, JSON header, arrays.
// Everything a localiser needs is in the one file, so a model is replaced by one rename.
#include "genlfd/errors.hpp"
#include "genlfd/model_io.hpp"
#include "genlfd/task_model.hpp"

#include "../json_reader.hpp"

#include <sys/stat.h>

#include <array>
#include <cstdint>
#include <cstring>

namespace genlfd {
namespace {

using json = nlohmann::json;
using Reader = detail::JsonReader;

constexpr char kMagic[8] = {'G', 'E', 'N', 'L', 'F', 'D', 'T', 'M'};
constexpr std::size_t kPrefix = 16;  // magic + u64 header length
constexpr std::uint64_t kMaxHeader = 64ull << 20;

// CRC-32 (IEEE 802.3, as zlib.crc32): detects an edited or damaged array section.
std::uint32_t crc32(const std::string& data) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// --- the array section: C-order little-endian arrays, each starting on an 8-byte boundary ----
class ArrayWriter {
public:
  template <typename T>
  void add(const std::string& name, const char* dtype, std::vector<long long> shape, const std::vector<T>& values) {
    while (data_.size() % 8) data_.push_back('\0');
    table_[name] = {{"dtype", dtype}, {"shape", shape}, {"offset", data_.size()}, {"bytes", values.size() * sizeof(T)}};
    data_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  const std::string& data() const { return data_; }
  const json& table() const { return table_; }

private:
  std::string data_;
  json table_ = json::object();
};

class ArrayReader {
public:
  ArrayReader(const Reader& r, const json& table, const std::string& data) : r_(r), table_(table), data_(data) {}

  template <typename T>
  std::vector<T> get(const std::string& name, const char* dtype, const std::vector<long long>& shape) const {
    const std::string where = "arrays." + name;
    const json& a = r_.key(table_, "arrays", name.c_str());
    if (r_.string(r_.key(a, where, "dtype"), where + ".dtype") != dtype)
      r_.fail(where + ".dtype", std::string("expected ") + dtype + ", got " + a["dtype"].dump());
    const json& s = r_.array(r_.key(a, where, "shape"), where + ".shape", static_cast<long long>(shape.size()));
    std::size_t count = 1;
    for (size_t i = 0; i < shape.size(); ++i) {
      if (r_.integer(s[i], where + ".shape", 0) != shape[i])
        r_.fail(where + ".shape", "expected " + json(shape).dump() + ", got " + s.dump());
      count *= static_cast<std::size_t>(shape[i]);
    }
    const auto offset = static_cast<std::size_t>(r_.integer(r_.key(a, where, "offset"), where + ".offset", 0));
    const auto bytes = static_cast<std::size_t>(r_.integer(r_.key(a, where, "bytes"), where + ".bytes", 0));
    if (bytes != count * sizeof(T) || offset % 8 || offset > data_.size() || bytes > data_.size() - offset)
      r_.fail(where, "offset/bytes do not fit the array section (" + std::to_string(data_.size()) + " bytes)");
    std::vector<T> out(count);
    if (bytes) std::memcpy(out.data(), data_.data() + offset, bytes);
    return out;
  }

  bool has(const std::string& name) const { return table_.is_object() && table_.contains(name); }

private:
  const Reader& r_;
  const json& table_;
  const std::string& data_;
};

json camera_section(const std::string& text) { return json::parse(text); }

json localiser_json(const vision::LocaliserOptions& o) {
  return {{"ratio", o.ratio}, {"max_members_per_group", o.max_members_per_group},
          {"inlier_distance_m", o.inlier_distance_m}, {"inlier_angle_deg", o.inlier_angle_deg},
          {"min_inliers", o.min_inliers}, {"use_flann", o.use_flann}, {"seed", o.seed}};
}

vision::LocaliserOptions localiser_from(const Reader& r, const json& j) {
  const std::string w = "image.localiser";
  vision::LocaliserOptions o;
  o.ratio = r.number(r.key(j, w, "ratio"), w + ".ratio");
  o.max_members_per_group = r.integer(r.key(j, w, "max_members_per_group"), w + ".max_members_per_group", 0);
  o.inlier_distance_m = r.number(r.key(j, w, "inlier_distance_m"), w + ".inlier_distance_m");
  o.inlier_angle_deg = r.number(r.key(j, w, "inlier_angle_deg"), w + ".inlier_angle_deg");
  o.min_inliers = r.integer(r.key(j, w, "min_inliers"), w + ".min_inliers", 1);
  o.use_flann = r.boolean(r.key(j, w, "use_flann"), w + ".use_flann");
  o.seed = static_cast<unsigned>(r.integer(r.key(j, w, "seed"), w + ".seed", 0));
  return o;
}

template <typename T>
std::vector<T> row_major(const Eigen::MatrixXd& m) {
  std::vector<T> out;
  out.reserve(static_cast<std::size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out.push_back(static_cast<T>(m(i, j)));
  return out;
}

void write_image_frames(const ImageFrameSet& im, json& doc, ArrayWriter& arrays) {
  const auto& f = im.frames;
  const auto& g = im.groups;
  const long long M = f.n_images(), n = f.n_frames();
  const int D = M ? f.descriptors[0].cols : 0;
  std::vector<std::int32_t> index;
  std::vector<double> pixels, angles, responses, poses;
  for (long long m = 0; m < M; ++m)
    for (long long i = 0; i < n; ++i) {
      index.push_back(f.keypoint_index(m, i));
      pixels.push_back(f.pixels[m](i, 0));
      pixels.push_back(f.pixels[m](i, 1));
      angles.push_back(f.angles_deg(m, i));
      responses.push_back(f.responses(m, i));
      poses.insert(poses.end(), {im.poses.x(m, i), im.poses.y(m, i), im.poses.theta(m, i)});
    }
  arrays.add("keypoint_index", "<i4", {M, n}, index);
  arrays.add("pixels", "<f8", {M, n, 2}, pixels);
  arrays.add("angles_deg", "<f8", {M, n}, angles);
  arrays.add("responses", "<f8", {M, n}, responses);
  arrays.add("poses", "<f8", {M, n, 3}, poses);
  const bool binary = M && f.descriptors[0].depth() == CV_8U;
  std::vector<float> dfloat;
  std::vector<std::uint8_t> dbyte;
  for (long long m = 0; m < M; ++m) {
    const cv::Mat d = f.descriptors[m].isContinuous() ? f.descriptors[m] : f.descriptors[m].clone();
    if (binary)
      dbyte.insert(dbyte.end(), d.ptr<std::uint8_t>(), d.ptr<std::uint8_t>() + d.total());
    else
      dfloat.insert(dfloat.end(), d.ptr<float>(), d.ptr<float>() + d.total());
  }
  if (binary)
    arrays.add("descriptors", "|u1", {M, n, D}, dbyte);
  else
    arrays.add("descriptors", "<f4", {M, n, D}, dfloat);
  std::vector<std::int32_t> group_of(g.group_of.data(), g.group_of.data() + g.group_of.size()), members, sizes;
  std::vector<double> offsets, spread, heights;
  for (int k = 0; k < g.n_groups(); ++k) {
    sizes.push_back(static_cast<std::int32_t>(g.members[k].size()));
    members.insert(members.end(), g.members[k].begin(), g.members[k].end());
    for (int f : g.members[k]) heights.push_back(g.heights_m.size() ? g.heights_m[f] : 0.0);
    const auto o = row_major<double>(g.offsets[k]);
    offsets.insert(offsets.end(), o.begin(), o.end());
    spread.insert(spread.end(), g.offset_spread_m[k].data(), g.offset_spread_m[k].data() + g.offset_spread_m[k].size());
  }
  const auto S = static_cast<long long>(members.size());
  arrays.add("group_of", "<i4", {n}, group_of);
  arrays.add("group_sizes", "<i4", {static_cast<long long>(sizes.size())}, sizes);
  arrays.add("members", "<i4", {S}, members);
  arrays.add("offsets", "<f8", {S, 3}, offsets);
  arrays.add("offset_spread_m", "<f8", {S}, spread);
  arrays.add("member_heights_m", "<f8", {S}, heights);
  doc["image"] = {{"camera", camera_section(im.camera_json)},
                  {"detector", vision::detector_name(f.detector)},
                  {"max_keypoints", im.max_keypoints},
                  {"z", im.z},
                  {"use_depth", im.use_depth},
                  {"n_images", M},
                  {"n_frames", n},
                  {"descriptor_size", D},
                  {"reference", f.reference},
                  {"matches_per_image", f.matches_per_image},
                  {"keypoints_per_image", f.keypoints_per_image},
                  {"groups", {{"rule", g.rule == vision::GroupRule::Thesis ? "thesis" : "tolerance"},
                              {"epsilon", g.epsilon},
                              {"truncated", g.truncated},
                              {"n_groups_found", g.n_groups_found},
                              {"n_groups", g.n_groups()},
                              {"parallax", {{"x", g.parallax.x}, {"y", g.parallax.y}, {"height", g.parallax.height}}}}},
                  {"localiser", localiser_json(im.localiser)}};
}

ImageFrameSet read_image_frames(const Reader& r, const json& j, const ArrayReader& arrays) {
  const std::string w = "image";
  ImageFrameSet im;
  im.camera_json = r.key(j, w, "camera").dump();
  auto& f = im.frames;
  try {
    f.detector = vision::detector_from_name(r.string(r.key(j, w, "detector"), w + ".detector"));
  } catch (const InvalidInput& e) {
    r.fail(w + ".detector", e.what());
  }
  im.max_keypoints = r.integer(r.key(j, w, "max_keypoints"), w + ".max_keypoints", 0);
  im.z = r.number(r.key(j, w, "z"), w + ".z");
  im.use_depth = r.boolean(r.key(j, w, "use_depth"), w + ".use_depth");
  const int M = r.integer(r.key(j, w, "n_images"), w + ".n_images", 1, 100000);
  const int n = r.integer(r.key(j, w, "n_frames"), w + ".n_frames", 0, 10000000);
  const int D = r.integer(r.key(j, w, "descriptor_size"), w + ".descriptor_size", 1, 4096);
  f.reference = r.integer(r.key(j, w, "reference"), w + ".reference", 0, M - 1);
  for (const char* k : {"matches_per_image", "keypoints_per_image"}) {
    const json& a = r.array(r.key(j, w, k), w + "." + k, M);
    auto& out = std::string(k) == "matches_per_image" ? f.matches_per_image : f.keypoints_per_image;
    for (int m = 0; m < M; ++m) out.push_back(r.integer(a[m], w + "." + k, 0));
  }
  const Camera camera = camera_from_json(im.camera_json, "image.camera");
  f.image_width = camera.intrinsics().width;
  f.image_height = camera.intrinsics().height;

  const auto index = arrays.get<std::int32_t>("keypoint_index", "<i4", {M, n});
  const auto pixels = arrays.get<double>("pixels", "<f8", {M, n, 2});
  const auto angles = arrays.get<double>("angles_deg", "<f8", {M, n});
  const auto responses = arrays.get<double>("responses", "<f8", {M, n});
  const auto poses = arrays.get<double>("poses", "<f8", {M, n, 3});
  // A frame is seen in image m (keypoint_index >= 0, every value finite) or not (-1, every value
  // NaN: matching.hpp, partly seen frames).
  const auto nan_or_finite = [&](std::size_t c, bool seen) {
    const double v[] = {pixels[2 * c], pixels[2 * c + 1], angles[c], responses[c],
                        poses[3 * c], poses[3 * c + 1], poses[3 * c + 2]};
    for (double x : v)
      if (seen ? !std::isfinite(x) : !std::isnan(x))
        r.fail("arrays", "pixels, angles, responses and poses must be finite where keypoint_index >= 0 and NaN "
                         "where it is -1");
  };
  f.keypoint_index.resize(M, n);
  f.angles_deg.resize(M, n);
  f.responses.resize(M, n);
  im.poses.x.resize(M, n);
  im.poses.y.resize(M, n);
  im.poses.theta.resize(M, n);
  f.pixels.assign(M, Eigen::MatrixX2d(n, 2));
  for (int m = 0; m < M; ++m)
    for (int i = 0; i < n; ++i) {
      const std::size_t c = static_cast<std::size_t>(m) * n + i;
      if (index[c] < -1 || index[c] >= f.keypoints_per_image[m])
        r.fail("arrays.keypoint_index", "entry out of range of the image's keypoints (-1: not seen)");
      nan_or_finite(c, index[c] >= 0);
      f.keypoint_index(m, i) = index[c];
      f.pixels[m].row(i) << pixels[2 * c], pixels[2 * c + 1];
      f.angles_deg(m, i) = angles[c];
      f.responses(m, i) = responses[c];
      im.poses.x(m, i) = poses[3 * c];
      im.poses.y(m, i) = poses[3 * c + 1];
      im.poses.theta(m, i) = poses[3 * c + 2];
    }
  for (int i = 0; i < n; ++i)
    if ((f.keypoint_index.col(i).array() >= 0).count() < std::min(M, 2))
      r.fail("arrays.keypoint_index", "frame " + std::to_string(i) + " is seen in fewer than two images");
  const bool binary = f.detector != vision::Detector::SIFT;
  for (int m = 0; m < M; ++m) f.descriptors.emplace_back(n, D, binary ? CV_8U : CV_32F);
  if (binary) {
    const auto d = arrays.get<std::uint8_t>("descriptors", "|u1", {M, n, D});
    for (int m = 0; m < M; ++m)
      if (n) std::memcpy(f.descriptors[m].data, d.data() + static_cast<std::size_t>(m) * n * D, static_cast<std::size_t>(n) * D);
  } else {
    const auto d = arrays.get<float>("descriptors", "<f4", {M, n, D});
    for (float x : d)
      if (!std::isfinite(x)) r.fail("arrays.descriptors", "must be finite");
    for (int m = 0; m < M; ++m)
      if (n) std::memcpy(f.descriptors[m].data, d.data() + static_cast<std::size_t>(m) * n * D, sizeof(float) * n * D);
  }

  const json& jg = r.key(j, w, "groups");
  auto& g = im.groups;
  const std::string rule = r.string(r.key(jg, w + ".groups", "rule"), w + ".groups.rule");
  if (rule != "tolerance" && rule != "thesis") r.fail(w + ".groups.rule", "expected \"tolerance\" or \"thesis\"");
  g.rule = rule == "thesis" ? vision::GroupRule::Thesis : vision::GroupRule::Tolerance;
  g.epsilon = r.number(r.key(jg, w + ".groups", "epsilon"), w + ".groups.epsilon");
  g.truncated = r.boolean(r.key(jg, w + ".groups", "truncated"), w + ".groups.truncated");
  g.n_groups_found = r.integer(r.key(jg, w + ".groups", "n_groups_found"), w + ".groups.n_groups_found", 0);
  const int G = r.integer(r.key(jg, w + ".groups", "n_groups"), w + ".groups.n_groups", 0, n);
  const auto group_of = arrays.get<std::int32_t>("group_of", "<i4", {n});
  const auto sizes = arrays.get<std::int32_t>("group_sizes", "<i4", {G});
  long long S = 0;
  for (auto s : sizes) {
    if (s < 1 || s > n) r.fail("arrays.group_sizes", "every group needs 1..n_frames members");
    S += s;
  }
  if (S > n) r.fail("arrays.group_sizes", "more members than frames");
  const auto members = arrays.get<std::int32_t>("members", "<i4", {S});
  const auto offsets = arrays.get<double>("offsets", "<f8", {S, 3});
  const auto spread = arrays.get<double>("offset_spread_m", "<f8", {S});
  // Files written before parallax (groups.hpp) have neither: every frame on the plane.
  const auto heights = arrays.has("member_heights_m") ? arrays.get<double>("member_heights_m", "<f8", {S})
                                                      : std::vector<double>(static_cast<std::size_t>(S), 0.0);
  if (jg.contains("parallax")) {
    const std::string wp = w + ".groups.parallax";
    const json& jp = r.key(jg, w + ".groups", "parallax");
    g.parallax.x = r.number(r.key(jp, wp, "x"), wp + ".x");
    g.parallax.y = r.number(r.key(jp, wp, "y"), wp + ".y");
    g.parallax.height = r.number(r.key(jp, wp, "height"), wp + ".height");
    if (!(std::isfinite(g.parallax.x) && std::isfinite(g.parallax.y) && std::isfinite(g.parallax.height) &&
          g.parallax.height >= 0))
      r.fail(wp, "x, y must be finite and height >= 0 (0: no parallax)");
  }
  g.heights_m = Eigen::VectorXd::Zero(n);
  g.group_of = Eigen::Map<const Eigen::VectorXi>(group_of.data(), n);
  std::size_t at = 0;
  for (int k = 0; k < G; ++k) {
    std::vector<int> mem;
    Eigen::MatrixX3d off(sizes[k], 3);
    Eigen::VectorXd spr(sizes[k]);
    for (int i = 0; i < sizes[k]; ++i, ++at) {
      const int fr = members[at];
      if (fr < 0 || fr >= n || group_of[fr] != k)
        r.fail("arrays.members", "group " + std::to_string(k) + " names frame " + std::to_string(fr) +
                                      " that group_of does not put in it");
      mem.push_back(fr);
      off.row(i) << offsets[3 * at], offsets[3 * at + 1], offsets[3 * at + 2];
      spr(i) = spread[at];
      const double h = heights[at];
      if (!std::isfinite(h) || (h != 0 && !(std::abs(h) <= 0.5 * g.parallax.height * (1 + 1e-9))))
        r.fail("arrays.member_heights_m", "must be finite, 0 without parallax and within half the camera's height "
                                          "above the plane with it");
      g.heights_m[fr] = h;
    }
    if (!off.allFinite() || !spr.allFinite()) r.fail("arrays.offsets", "must be finite");
    g.leads.push_back(mem[0]);
    g.members.push_back(std::move(mem));
    g.offsets.push_back(off);
    g.offset_spread_m.push_back(spr);
  }
  for (int i = 0; i < n; ++i)
    if (group_of[i] < -1 || group_of[i] >= G) r.fail("arrays.group_of", "entry out of range");
  im.localiser = localiser_from(r, r.key(j, w, "localiser"));
  return im;
}

FrameSpec frame_from(const Reader& r, const json& j, const std::string& w) {
  FrameSpec f;
  f.name = r.string(r.key(j, w, "name"), w + ".name");
  const std::string kind = r.string(r.key(j, w, "kind"), w + ".kind");
  if (kind == "known")
    f.kind = FrameSpec::Kind::Known;
  else if (kind == "group")
    f.kind = FrameSpec::Kind::Group;
  else if (kind == "hand")
    f.kind = FrameSpec::Kind::Hand;
  else
    r.fail(w + ".kind", "expected \"known\", \"group\" or \"hand\", got \"" + kind + "\"");
  f.oriented = r.boolean(r.key(j, w, "oriented"), w + ".oriented");
  if (f.kind == FrameSpec::Kind::Group) f.group = r.integer(r.key(j, w, "group"), w + ".group", 0);
  f.anchor = r.vector(r.key(j, w, "anchor"), w + ".anchor", 2);
  return f;
}

}  // namespace

std::string TaskModel::to_bytes() const {
  json doc;
  doc["format"] = kTaskModelFormatName;
  doc["version"] = kTaskModelFormatVersion;
  doc["name"] = name_;
  doc["columns"] = columns();
  doc["yaw_order"] = yaw_order_;
  doc["yaw_fusion"] = to_string(yaw_fusion_);
  doc["timing"] = to_string(timing_);
  if (smoothness_)
    doc["smoothness"] = {{"noise_sd", smoothness_->noise_sd}, {"acceleration_rate", smoothness_->acceleration_rate}};
  json frames = json::array();
  for (const auto& f : frames_) {
    json jf = {{"name", f.name}, {"kind", to_string(f.kind)}, {"oriented", f.oriented},
               {"anchor", {f.anchor.x(), f.anchor.y()}}};
    if (f.kind == FrameSpec::Kind::Group) jf["group"] = f.group;
    frames.push_back(jf);
  }
  doc["frames"] = {{"source", image_ ? "image" : "known"}, {"list", frames}};
  if (!obstacles_.empty()) {
    json list = json::array();
    for (const auto& o : obstacles_) {
      json jo = {{"name", o.frame.name}, {"kind", to_string(o.frame.kind)},
                 {"centre", {o.keep_out.centre.x(), o.keep_out.centre.y()}}, {"radius", o.keep_out.radius},
                 {"side", {o.keep_out.side.x(), o.keep_out.side.y()}},
                 {"top", std::isfinite(o.keep_out.top) ? json(o.keep_out.top) : json(nullptr)}};  // null: unknown
      if (o.frame.kind == FrameSpec::Kind::Group) jo["group"] = o.frame.group;
      list.push_back(jo);
    }
    doc["obstacles"] = list;
  }
  const std::string model_text =
      std::visit([](const auto& m) -> std::string {
        if constexpr (std::is_same_v<std::decay_t<decltype(m)>, RingTPGMM>) return ring_model_to_json(m);
        else return model_to_json(m);
      }, model_);
  doc["model"] = {{"kind", ring() ? "ring" : "tpgmm"}, {"json", json::parse(model_text)}};
  ArrayWriter arrays;
  if (image_) write_image_frames(*image_, doc, arrays);
  doc["arrays"] = arrays.table();
  doc["data"] = {{"bytes", arrays.data().size()}, {"crc32", crc32(arrays.data())}};
  doc["training"] = json::parse(info_json_);
  if (workspace_)
    doc["workspace"] = {{"lo", {workspace_->lo.x(), workspace_->lo.y(), workspace_->lo.z()}},
                        {"hi", {workspace_->hi.x(), workspace_->hi.y(), workspace_->hi.z()}}};
  const std::string header = doc.dump();
  std::string out(kMagic, kMagic + 8);
  std::uint64_t h = header.size();
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((h >> (8 * i)) & 0xFFu));
  return out + header + arrays.data();
}

TaskModel TaskModel::from_bytes(const std::string& bytes, const std::string& source) {
  const Reader r(source);
  if (bytes.size() < kPrefix || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    if (!bytes.empty() && bytes.front() == '{')
      throw ModelFormatError(source + ": a version 1 or 2 task model (JSON with a .frames.npz beside it); "
                                      "upgrade it with 'genlfd upgrade " + source + "'");
    throw ModelFormatError(source + ": not a genlfd task model (it does not start with GENLFDTM)");
  }
  std::uint64_t h = 0;
  for (int i = 0; i < 8; ++i) h |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
  if (h > kMaxHeader || h > bytes.size() - kPrefix)
    throw ModelFormatError(source + ": truncated (the header says " + std::to_string(h) + " bytes, the file has " +
                           std::to_string(bytes.size() - kPrefix) + " after the prefix)");
  json doc;
  try {
    doc = json::parse(bytes.begin() + kPrefix, bytes.begin() + kPrefix + static_cast<std::ptrdiff_t>(h));
  } catch (const json::exception& e) {
    throw ModelFormatError(source + ": the header is not valid JSON (" + e.what() + ")");
  }
  const std::string fmt = r.string(r.key(doc, "top level", "format"), "format");
  if (fmt != kTaskModelFormatName) r.fail("format", "expected \"" + std::string(kTaskModelFormatName) + "\", got \"" + fmt + "\"");
  const int version = r.integer(r.key(doc, "top level", "version"), "version", 1);
  if (version > kTaskModelFormatVersion)
    r.fail("version", std::to_string(version) + " is newer than this genlfd reads (" +
                          std::to_string(kTaskModelFormatVersion) + "); upgrade genlfd");
  if (version < kTaskModelFormatVersion) r.fail("version", "versions 1 and 2 are JSON files; upgrade with 'genlfd upgrade'");
  const json& jd = r.key(doc, "top level", "data");
  const auto data_bytes = static_cast<std::uint64_t>(r.integer(r.key(jd, "data", "bytes"), "data.bytes", 0));
  if (bytes.size() - kPrefix - h != data_bytes)
    throw ModelFormatError(source + ": " + (bytes.size() - kPrefix - h < data_bytes ? "truncated" : "has trailing bytes") +
                           " (the array section should be " + std::to_string(data_bytes) + " bytes, it is " +
                           std::to_string(bytes.size() - kPrefix - h) + ")");
  const std::string data = bytes.substr(kPrefix + h);
  const json& crc = r.key(jd, "data", "crc32");
  if (!crc.is_number_unsigned() || crc.get<std::uint64_t>() != crc32(data))
    throw ModelFormatError(source + ": the array section is damaged or was edited (checksum differs); retrain or "
                                    "restore the file");

  const int yaw_order = r.integer(r.key(doc, "top level", "yaw_order"), "yaw_order", 0, 12);
  const auto columns = r.strings(r.key(doc, "top level", "columns"), "columns");
  if (columns != layout(yaw_order).names())
    r.fail("columns", "expected " + json(layout(yaw_order).names()).dump() + " for yaw order " + std::to_string(yaw_order));
  const json& jf = r.key(doc, "top level", "frames");
  const std::string src = r.string(r.key(jf, "frames", "source"), "frames.source");
  if (src != "known" && src != "image") r.fail("frames.source", "expected \"known\" or \"image\", got \"" + src + "\"");
  const json& list = r.array(r.key(jf, "frames", "list"), "frames.list", -1);
  std::vector<FrameSpec> specs;
  for (size_t i = 0; i < list.size(); ++i) specs.push_back(frame_from(r, list[i], "frames.list[" + std::to_string(i) + "]"));
  const json& jm = r.key(doc, "top level", "model");
  const std::string kind = r.string(r.key(jm, "model", "kind"), "model.kind");
  const std::string text = r.key(jm, "model", "json").dump();
  TaskGMM model = TPGMM();
  if (kind == "tpgmm")
    model = model_from_json(text, source + ": model");
  else if (kind == "ring")
    model = ring_model_from_json(text, source + ": model");
  else
    r.fail("model.kind", "expected \"tpgmm\" or \"ring\", got \"" + kind + "\"");
  std::optional<ImageFrameSet> image;
  if (src == "image") {
    const ArrayReader arrays(r, r.key(doc, "top level", "arrays"), data);
    image = read_image_frames(r, r.key(doc, "top level", "image"), arrays);
  }
  const json& training = r.key(doc, "top level", "training");
  if (!training.is_object()) r.fail("training", "expected an object");
  std::optional<Workspace> workspace;  // optional: files written before it have none
  if (doc.contains("workspace")) {
    const json& w = doc["workspace"];
    if (!w.is_object()) r.fail("workspace", "expected an object with lo and hi");
    workspace = Workspace{r.vector(r.key(w, "workspace", "lo"), "workspace.lo", 3),
                          r.vector(r.key(w, "workspace", "hi"), "workspace.hi", 3)};
  }
  std::vector<Obstacle> obstacles;  // optional: files written before them have none
  if (doc.contains("obstacles")) {
    const json& jo = r.array(doc["obstacles"], "obstacles", -1);
    for (size_t i = 0; i < jo.size(); ++i) {
      const std::string w = "obstacles[" + std::to_string(i) + "]";
      Obstacle o;
      o.frame.name = r.string(r.key(jo[i], w, "name"), w + ".name");
      const std::string kind = r.string(r.key(jo[i], w, "kind"), w + ".kind");
      if (kind == "group")
        o.frame.kind = FrameSpec::Kind::Group, o.frame.group = r.integer(r.key(jo[i], w, "group"), w + ".group", 0);
      else if (kind == "known")
        o.frame.kind = FrameSpec::Kind::Known;
      else
        r.fail(w + ".kind", "expected \"group\" or \"known\", got \"" + kind + "\"");
      o.keep_out.centre = r.vector(r.key(jo[i], w, "centre"), w + ".centre", 2);
      o.keep_out.radius = r.number(r.key(jo[i], w, "radius"), w + ".radius");
      o.keep_out.side = r.vector(r.key(jo[i], w, "side"), w + ".side", 2);
      const json& top = r.key(jo[i], w, "top");
      o.keep_out.top = top.is_null() ? INFINITY : r.number(top, w + ".top");
      obstacles.push_back(std::move(o));
    }
  }
  // Optional: files written before it fused the yaw with the position, and reproduce as they did.
  YawFusion yaw_fusion = YawFusion::WithPosition;
  if (doc.contains("yaw_fusion")) {
    const std::string f = r.string(doc["yaw_fusion"], "yaw_fusion");
    if (f != "apart" && f != "with-position") r.fail("yaw_fusion", "expected \"apart\" or \"with-position\", got \"" + f + "\"");
    yaw_fusion = yaw_fusion_from_string(f);
  }
  // Optional: files written before it reproduce at the regression's times, as they did.
  Timing timing = Timing::AsRegressed;
  if (doc.contains("timing")) {
    const std::string f = r.string(doc["timing"], "timing");
    if (f != "as-regressed" && f != "constant-speed")
      r.fail("timing", "expected \"as-regressed\" or \"constant-speed\", got \"" + f + "\"");
    timing = timing_from_string(f);
  }
  // Optional: files written before it reproduce GMR's per-step means, as they did.
  std::optional<Smoothness> smoothness;
  if (doc.contains("smoothness")) {
    const json& s = doc["smoothness"];
    if (!s.is_object()) r.fail("smoothness", "expected an object with noise_sd and acceleration_rate");
    smoothness = Smoothness{r.number(r.key(s, "smoothness", "noise_sd"), "smoothness.noise_sd"),
                            r.number(r.key(s, "smoothness", "acceleration_rate"), "smoothness.acceleration_rate")};
    if (!(smoothness->noise_sd >= 0)) r.fail("smoothness.noise_sd", "expected a number >= 0");
    if (!(smoothness->acceleration_rate > 0)) r.fail("smoothness.acceleration_rate", "expected a number > 0");
  }
  try {
    return TaskModel(std::move(model), std::move(specs), yaw_order, std::move(image),
                     r.string(r.key(doc, "top level", "name"), "name"), training.dump(), std::move(workspace),
                     std::move(obstacles), yaw_fusion, timing, smoothness);
  } catch (const InvalidInput& e) {
    throw ModelFormatError(source + ": " + e.what());
  }
}

void TaskModel::save(const std::string& path) const {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InvalidInput("save: " + path + " is a folder; give a model file name such as " + path + "/task.model");
  write_file_atomically(path, to_bytes());
}

TaskModel TaskModel::load(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw ModelFormatError(path + ": model file does not exist (train one with 'genlfd train DIR -o " + path + "')");
  return from_bytes(read_model_file(path), path);
}

Camera camera_from_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw ModelFormatError(source + ": not valid JSON (" + e.what() + ")");
  }
  const Reader r(source);
  const std::string type = r.string(r.key(j, "camera", "type"), "type");
  try {
    if (type == "downward-ideal") {
      DownwardIdealSpec s;
      s.position_world = r.vector(r.key(j, "camera", "position_world_m"), "position_world_m", 3);
      s.distance_to_plane = r.number(r.key(j, "camera", "distance_to_work_plane_m"), "distance_to_work_plane_m");
      s.perspective_angle = r.number(r.key(j, "camera", "perspective_angle_rad"), "perspective_angle_rad");
      s.width = r.integer(r.key(j, "camera", "image_width_px"), "image_width_px", 1, 1 << 20);
      s.height = r.integer(r.key(j, "camera", "image_height_px"), "image_height_px", 1, 1 << 20);
      return Camera::downward_ideal(s);
    }
    if (type == "pinhole") {
      Intrinsics in;
      in.fx = r.number(r.key(j, "camera", "fx"), "fx");
      in.fy = r.number(r.key(j, "camera", "fy"), "fy");
      in.cx = r.number(r.key(j, "camera", "cx"), "cx");
      in.cy = r.number(r.key(j, "camera", "cy"), "cy");
      in.width = r.integer(r.key(j, "camera", "width"), "width", 1, 1 << 20);
      in.height = r.integer(r.key(j, "camera", "height"), "height", 1, 1 << 20);
      const Eigen::Matrix3d rot = r.matrix(r.key(j, "camera", "rotation"), "rotation", 3, 3);
      const Eigen::Vector3d pos = r.vector(r.key(j, "camera", "position"), "position", 3);
      return Camera(in, rot, pos, r.number(r.key(j, "camera", "plane_z"), "plane_z"));
    }
  } catch (const InvalidInput& e) {
    r.fail("camera", e.what());
  }
  r.fail("type", "expected \"pinhole\" or \"downward-ideal\", got \"" + type + "\"");
}

}  // namespace genlfd
