// genlfd::TaskModel: the file (round trip, damage refused by name), frames to task parameters,
// reproduction against the TP-GMM it wraps, and concurrent use from several threads.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>
#include <unistd.h>

#include "genlfd/errors.hpp"
#include "genlfd/keypoints.hpp"
#include "genlfd/model_io.hpp"
#include "genlfd/task_model.hpp"
#include "synthetic.hpp"

using namespace genlfd;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {

// The two-frame task with a height and a gripper column: (t, x, y, z, g).
TPGMM fitted_five_column_model(int K = 4) {
  auto demos = testing::two_frame_demos(5, 7);
  std::vector<Demonstration> five;
  for (const auto& d : demos) {
    Eigen::MatrixXd p(5, d.path.cols());
    p.topRows(3) = d.path;
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      p(3, i) = 0.1 + 0.05 * d.path(0, i);
      p(4, i) = d.path(0, i) < 1.0 ? 1.0 : 0.0;
    }
    five.emplace_back(p, d.frames);
  }
  TPGMMOptions o;
  o.n_components = K;
  o.reg = 1e-6;
  TPGMM m(o);
  m.fit(five, TaskModel::layout(0));
  return m;
}

TaskModel known_model() {
  FrameSpec a{"start", FrameSpec::Kind::Known, true, -1, Eigen::Vector2d::Zero()};
  FrameSpec b{"goal", FrameSpec::Kind::Known, false, -1, Eigen::Vector2d(0.01, -0.02)};
  return TaskModel(fitted_five_column_model(), {a, b}, 0, std::nullopt, "two-frame", R"({"note": "test"})");
}

std::string bytes_of(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Header JSON and array section of a file's bytes (the documented layout, read independently).
std::pair<nlohmann::json, std::string> split(const std::string& bytes) {
  REQUIRE(bytes.compare(0, 8, "GENLFDTM") == 0);
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
  return {nlohmann::json::parse(bytes.substr(16, n)), bytes.substr(16 + n)};
}

std::string join(const nlohmann::json& header, const std::string& arrays) {
  const std::string h = header.dump();
  std::string out = "GENLFDTM";
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((std::uint64_t(h.size()) >> (8 * i)) & 0xFF));
  return out + h + arrays;
}

}  // namespace

TEST_CASE("task parameters: anchors in the lead's frame, orientation-less frames world-aligned, yaw turned n times") {
  const FrameSpec of{"a", FrameSpec::Kind::Known, true, -1, Eigen::Vector2d(0.1, 0.0)};
  const FrameSpec olf{"b", FrameSpec::Kind::Known, false, -1, Eigen::Vector2d(0.0, 0.2)};
  Eigen::MatrixX3d leads(2, 3);
  leads << 1.0, 2.0, kPi / 2, -1.0, 0.5, kPi;
  // By hand: R(pi/2) (0.1, 0) = (0, 0.1); R(pi) (0, 0.2) = (0, -0.2).
  auto frames = task_parameters({of, olf}, 0, leads);
  CHECK(frames[0].b().isApprox(Eigen::Vector2d(1.0, 2.1), 1e-12));
  CHECK(frames[0].angle() == Approx(kPi / 2));
  CHECK(frames[1].b().isApprox(Eigen::Vector2d(-1.0, 0.3), 1e-12));
  CHECK(frames[1].A().isApprox(Eigen::Matrix2d::Identity(), 1e-12));
  frames = task_parameters({of, olf}, 4, leads);
  REQUIRE(frames[1].dim() == 4);
  // The orientation-less frame's yaw block still turns: 4 * pi = 0 (mod 2 pi) -> identity; the
  // oriented one's 4 * pi/2 = 2 pi -> identity too; with n = 3: 3 pi/2 -> [[0, 1], [-1, 0]].
  CHECK(frames[1].A().bottomRightCorner<2, 2>().isApprox(Eigen::Matrix2d::Identity(), 1e-12));
  frames = task_parameters({of, olf}, 3, leads);
  Eigen::Matrix2d r3;
  r3 << 0.0, 1.0, -1.0, 0.0;
  CHECK(frames[0].A().bottomRightCorner<2, 2>().isApprox(r3, 1e-12));
  CHECK(frames[0].A().topLeftCorner<2, 2>().isApprox(Eigen::Rotation2Dd(kPi / 2).toRotationMatrix(), 1e-12));
  CHECK_THROWS_AS(task_parameters({of}, 0, leads), InvalidInput);
}

TEST_CASE("known-frame task model: reproduce is the TP-GMR of its frames, outside times refused") {
  const TaskModel tm = known_model();
  const LocatedFrames f = tm.given({{"start", {0.02, -0.01, 0.3}}, {"goal", {1.0, 0.05, -0.2}}});
  const TaskPath path = tm.reproduce(f);
  const auto frames = task_parameters(tm.frames(), 0, f.poses);
  const Reproduction r = std::get<TPGMM>(tm.model()).reproduce(frames, tm.tpgmm().time_grid());
  REQUIRE(path.values.rows() == tm.tpgmm().time_grid().size());
  CHECK(path.columns == std::vector<std::string>{"t", "x", "y", "z", "g"});
  CHECK(path.values.col(0).transpose().isApprox(tm.tpgmm().time_grid()));
  CHECK(path.values.middleCols(1, 3).transpose().isApprox(r.means.topRows(3), 1e-12));
  CHECK(path.values.col(4).minCoeff() >= 0.0);
  CHECK(path.values.col(4).maxCoeff() <= 1.0);
  CHECK(path.covariances.isApprox(r.covariances));
  Eigen::RowVectorXd late(1);
  late << 1000.0;
  CHECK_THROWS_WITH(tm.reproduce(f, late), Contains("trained time range"));
  CHECK_THROWS_WITH(tm.given({{"start", {0, 0, 0}}}), Contains("goal"));
  CHECK_THROWS_AS(tm.given({{"start", {0, 0, 0}}}), FrameNotFound);
  CHECK_THROWS_WITH(tm.given({{"start", {0, 0, 0}}, {"goal", {0, 0, 0}}, {"cube", {0, 0, 0}}}),
                    Contains("unknown frame name 'cube'"));
  CHECK_THROWS_WITH(tm.locate(cv::Mat(10, 10, CV_8UC3)), Contains("known frames"));
}

TEST_CASE("a task model with a workspace refuses a path far beyond it, and keeps it in its file") {
  const TaskModel plain = known_model();
  const LocatedFrames near = plain.given({{"start", {0.02, -0.01, 0.3}}, {"goal", {1.0, 0.05, -0.2}}});
  const TaskPath path = plain.reproduce(near);
  // The box of this path itself: its reproduction lies inside, 100 m away lies far outside.
  const Eigen::MatrixXd xyz = path.values.middleCols(1, 3);
  const Workspace box{xyz.colwise().minCoeff().transpose(), xyz.colwise().maxCoeff().transpose()};
  const TaskModel tm(std::get<TPGMM>(plain.model()), plain.frames(), 0, std::nullopt, "two-frame", "{}", box);
  CHECK(tm.reproduce(near).values.isApprox(path.values));
  // By hand: the margin is max(0.25, extent) per axis.
  CHECK(box.reach_margin().isApprox((box.hi - box.lo).cwiseMax(Eigen::Vector3d::Constant(0.25))));
  const LocatedFrames far = tm.given({{"start", {100.02, -0.01, 0.3}}, {"goal", {101.0, 0.05, -0.2}}});
  CHECK_THROWS_AS(tm.reproduce(far), InvalidInput);
  CHECK_THROWS_WITH(tm.reproduce(far), Contains("beyond where the demonstrated paths ran") && Contains("metres"));
  const TaskModel back = TaskModel::from_bytes(tm.to_bytes());
  REQUIRE(back.workspace().has_value());
  CHECK(back.workspace()->lo == box.lo);
  CHECK(back.workspace()->hi == box.hi);
  CHECK_THROWS_AS(back.reproduce(far), InvalidInput);
  CHECK_FALSE(TaskModel::from_bytes(plain.to_bytes()).workspace().has_value());  // files without one: no check
  auto [header, arrays] = split(tm.to_bytes());
  header["workspace"]["lo"][0] = 5.0;  // lo above hi
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(header, arrays)), Contains("workspace"));
}

TEST_CASE("a task model keeps its paths out of its obstacles where they are found, and keeps them in its file") {
  const TaskModel plain = known_model();
  const std::map<std::string, Eigen::Vector3d> frames{{"start", {0.02, -0.01, 0.3}}, {"goal", {1.0, 0.05, -0.2}}};
  const TaskPath free = plain.reproduce(plain.given(frames));
  // An obstacle whose lead stands at the middle of the free path, its centre 1 cm off the lead in
  // the lead's own frame (turned by pi/2: 1 cm along world y).
  const Eigen::Index mid = free.values.rows() / 2;
  const Eigen::Vector3d lead(free.values(mid, 1), free.values(mid, 2) - 0.01, M_PI / 2);
  const Obstacle post{FrameSpec{"post", FrameSpec::Kind::Known, true, -1, Eigen::Vector2d::Zero()},
                      KeepOut{Eigen::Vector2d(0.01, 0.0), 0.05}};
  const TaskModel tm(std::get<TPGMM>(plain.model()), plain.frames(), 0, std::nullopt, "two-frame", "{}", std::nullopt,
                     {post});
  auto with = frames;
  with["post"] = lead;
  const LocatedFrames found = tm.given(with);
  REQUIRE(found.obstacles.rows() == 1);
  const TaskPath kept = tm.reproduce(found);
  const Eigen::Vector2d centre(lead.x(), lead.y() + 0.01);
  const Eigen::VectorXd d = (kept.values.middleCols(1, 2).rowwise() - centre.transpose()).rowwise().norm();
  CHECK(d.minCoeff() >= 0.05 - 1e-9);
  const Eigen::VectorXd d_free = (free.values.middleCols(1, 2).rowwise() - centre.transpose()).rowwise().norm();
  REQUIRE(d_free.minCoeff() < 0.02);  // the free path ran through it
  // The times and the ends stay: the way round runs from the path's own samples. It is the
  // keep-out's way round (keep_out()), re-timed (retime_reshaped(): tested in test_keep_out.cpp).
  CHECK(kept.values.col(0) == free.values.col(0));
  CHECK(kept.values.topRows(1) == free.values.topRows(1));
  CHECK(kept.values.bottomRows(1).isApprox(free.values.bottomRows(1), 1e-12));
  Eigen::MatrixXd alone = free.values.middleCols(1, 4);
  REQUIRE(keep_out(alone.leftCols(3), centre, 0.05) > 0);
  const Eigen::MatrixXd retimed = retime_reshaped(free.values.middleCols(1, 3), alone, free.values.col(0));
  CHECK(kept.values.middleCols(1, 4).isApprox(retimed, 1e-12));
  // Not in the scene (not given): the path is the free one.
  CHECK(tm.reproduce(tm.given(frames)).values == free.values);
  LocatedFrames wrong = found;
  wrong.obstacles = Eigen::MatrixX3d::Zero(2, 3);
  CHECK_THROWS_WITH(tm.reproduce(wrong), Contains("obstacle poses"));
  // The file keeps it; an edited radius is refused by name.
  const TaskModel back = TaskModel::from_bytes(tm.to_bytes());
  REQUIRE(back.obstacles().size() == 1);
  CHECK(back.obstacles()[0].frame.name == "post");
  CHECK(back.obstacles()[0].keep_out.centre == post.keep_out.centre);
  CHECK(std::isinf(back.obstacles()[0].keep_out.top));
  CHECK(back.reproduce(back.given(with)).values == kept.values);
  auto [header, arrays] = split(tm.to_bytes());
  CHECK(header["obstacles"][0]["top"].is_null());
  header["obstacles"][0]["radius"] = -1.0;
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(header, arrays)), Contains("obstacle 'post'"));
  CHECK(TaskModel::from_bytes(plain.to_bytes()).obstacles().empty());  // files without any
  const Obstacle clash{FrameSpec{"goal", FrameSpec::Kind::Known, true, -1, Eigen::Vector2d::Zero()}, KeepOut{}};
  CHECK_THROWS_WITH(TaskModel(std::get<TPGMM>(plain.model()), plain.frames(), 0, std::nullopt, "x", "{}",
                              std::nullopt, {clash}),
                    Contains("appears twice"));
}

namespace {

// The two-frame task with a gripper yaw that turns from the start frame's angle to the goal's, as
// (cos 4 yaw, sin 4 yaw): layout(4), frames from lead poses (task_parameters).
TaskModel yaw_model(YawFusion yaw_fusion) {
  const FrameSpec a{"start", FrameSpec::Kind::Known, true, -1, Eigen::Vector2d::Zero()};
  const FrameSpec b{"goal", FrameSpec::Kind::Known, true, -1, Eigen::Vector2d::Zero()};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Demonstration> demos;
  for (int m = 0; m < 6; ++m) {
    Eigen::MatrixX3d leads(2, 3);
    leads << 0.1 * u(rng), 0.1 * u(rng), 0.3 * u(rng), 1.0 + 0.1 * u(rng), 0.1 * u(rng), 0.3 * u(rng);
    const int T = 60;
    Eigen::MatrixXd p(7, T);
    for (int i = 0; i < T; ++i) {
      const double s = i / (T - 1.0), yaw = (1 - s) * leads(0, 2) + s * leads(1, 2);
      p.col(i) << s * 2.0, (1 - s) * leads(0, 0) + s * leads(1, 0) + 0.1 * std::sin(3.0 * s),
          (1 - s) * leads(0, 1) + s * leads(1, 1) + 0.05 * s * (1 - s), 0.1 + 0.2 * s * (1 - s), s < 0.5 ? 1.0 : 0.0,
          std::cos(4 * yaw), std::sin(4 * yaw);
    }
    demos.emplace_back(p, genlfd::task_parameters({a, b}, 4, leads));
  }
  TPGMMOptions o;
  o.n_components = 3;
  o.reg = 1e-6;
  TPGMM m(o);
  m.fit(demos, TaskModel::layout(4));
  return TaskModel(m, {a, b}, 4, std::nullopt, "yaw", "{}", std::nullopt, {}, yaw_fusion);
}

}  // namespace

TEST_CASE("a yaw fused apart does not move the position; files keep the fusion, older ones fuse it with it") {
  const TaskModel apart = yaw_model(YawFusion::Apart), joint = yaw_model(YawFusion::WithPosition);
  // A scene turned beyond the demonstrations (0.3 rad at most), where the frames disagree on the yaw.
  const std::map<std::string, Eigen::Vector3d> scene{{"start", {0.05, -0.02, 0.9}}, {"goal", {0.95, 0.08, -0.8}}};
  const TaskPath a = apart.reproduce(apart.given(scene)), j = joint.reproduce(joint.given(scene));
  CHECK((a.values.middleCols(1, 4) - j.values.middleCols(1, 4)).cwiseAbs().maxCoeff() > 1e-4);
  // Apart, how the frames settle the yaw leaves the position alone: turning the start frame's
  // yaw Gaussians (rows 5-6 of its means) by 1 rad changes the yaw and nothing else. Fused with
  // the position, it moves the position too.
  auto turned = [](const TaskModel& tm) {
    const TPGMM& m = tm.tpgmm();
    Eigen::MatrixXd means = m.means();
    for (int k = 0; k < m.n_components(); ++k)
      means.block<2, 1>(5, k) = Eigen::Rotation2Dd(1.0) * Eigen::Vector2d(means.block<2, 1>(5, k));
    const TPGMM moved = TPGMM::from_parameters(m.layout(), m.options(), m.n_frames(), m.priors(), means,
                                               m.covariances(), m.time_grid());
    return TaskModel(moved, tm.frames(), 4, std::nullopt, "yaw", "{}", std::nullopt, {}, tm.yaw_fusion());
  };
  const TaskModel apart2 = turned(apart), joint2 = turned(joint);
  const TaskPath a2 = apart2.reproduce(apart2.given(scene)), j2 = joint2.reproduce(joint2.given(scene));
  CHECK((a2.values.middleCols(1, 4) - a.values.middleCols(1, 4)).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((a2.values.col(5) - a.values.col(5)).cwiseAbs().maxCoeff() > 1e-3);
  CHECK((j2.values.middleCols(1, 4) - j.values.middleCols(1, 4)).cwiseAbs().maxCoeff() > 1e-6);
  // Apart is the core's TP-GMR with the outputs in two blocks; a model without a yaw is one product.
  const Reproduction r = TPGMM(apart.tpgmm()).reproduce(apart.task_parameters(apart.given(scene).poses),
                                                        apart.tpgmm().time_grid(), ReproductionOrder::GmrThenProduct,
                                                        {0, 0, 0, 0, 1, 1});
  CHECK((a.values.middleCols(1, 3).transpose() - r.means.topRows(3)).cwiseAbs().maxCoeff() < 1e-12);
  // The file keeps it; a file without it (written before) fuses the yaw with the position; a
  // value it does not know is refused by name.
  const TaskModel back = TaskModel::from_bytes(apart.to_bytes());
  CHECK(back.yaw_fusion() == YawFusion::Apart);
  CHECK(back.reproduce(back.given(scene)).values == a.values);
  auto [header, arrays] = split(apart.to_bytes());
  CHECK(header["yaw_fusion"] == "apart");
  header.erase("yaw_fusion");
  const TaskModel old = TaskModel::from_bytes(join(header, arrays));
  CHECK(old.yaw_fusion() == YawFusion::WithPosition);
  CHECK(old.reproduce(old.given(scene)).values == j.values);
  header["yaw_fusion"] = "average";
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(header, arrays)), Contains("yaw_fusion"));
  CHECK_THROWS_AS(yaw_fusion_from_string("joint"), InvalidInput);
  CHECK(to_string(YawFusion::WithPosition) == "with-position");
}

TEST_CASE("a model timed at constant speed moves at constant speed, files keep the timing, older ones regress it") {
  const TaskModel plain = known_model();
  const TaskModel timed(plain.model(), plain.frames(), 0, std::nullopt, "two-frame", "{}", std::nullopt, {},
                        YawFusion::Apart, Timing::ConstantSpeed);
  const std::map<std::string, Eigen::Vector3d> scene{{"start", {0.02, -0.01, 0.3}}, {"goal", {1.0, 0.05, -0.2}}};
  const TaskPath a = plain.reproduce(plain.given(scene)), c = timed.reproduce(timed.given(scene));
  // Independently of retime_constant_speed: every 3-D step of the timed path is as long as the
  // next (the regressed one's are not), the ends and the times are the regressed path's.
  auto steps = [](const Eigen::MatrixXd& v) {
    Eigen::VectorXd s(v.rows() - 1);
    for (Eigen::Index i = 0; i + 1 < v.rows(); ++i) s(i) = (v.row(i + 1).segment(1, 3) - v.row(i).segment(1, 3)).norm();
    return s;
  };
  const Eigen::VectorXd sa = steps(a.values), sc = steps(c.values);
  CHECK(sa.maxCoeff() - sa.minCoeff() > 0.2 * sa.mean());
  // Read linearly between samples, a step on a bend is its chord: equal within the bend's sag.
  CHECK(sc.maxCoeff() - sc.minCoeff() < 0.02 * sc.mean());
  CHECK(c.values.col(0) == a.values.col(0));
  CHECK(c.values.row(0) == a.values.row(0));
  CHECK(c.values.bottomRows(1).isApprox(a.values.bottomRows(1), 1e-12));
  CHECK(c.values.leftCols(5).isApprox(
      (Eigen::MatrixXd(a.values.rows(), 5) << a.values.col(0),
       retime_constant_speed(a.values.middleCols(1, 4), a.values.col(0))).finished(), 1e-12));
  CHECK(c.covariances.rows() == a.covariances.rows());
  // Times that do not ascend are left as regressed.
  Eigen::RowVectorXd two(2);
  two << 1.0, 0.5;
  CHECK(timed.reproduce(timed.given(scene), two).values == plain.reproduce(plain.given(scene), two).values);
  const TaskModel back = TaskModel::from_bytes(timed.to_bytes());
  CHECK(back.timing() == Timing::ConstantSpeed);
  CHECK(back.reproduce(back.given(scene)).values == c.values);
  auto [header, arrays] = split(timed.to_bytes());
  CHECK(header["timing"] == "constant-speed");
  header.erase("timing");
  CHECK(TaskModel::from_bytes(join(header, arrays)).timing() == Timing::AsRegressed);
  header["timing"] = "fast";
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(header, arrays)), Contains("timing"));
}

TEST_CASE("a model with the demonstrations' smoothness reproduces their most probable path, files keep it") {
  const TaskModel plain = known_model();
  const Smoothness smooth{0.01, 0.05};
  const TaskModel smoothed(plain.model(), plain.frames(), 0, std::nullopt, "two-frame", "{}", std::nullopt, {},
                           YawFusion::Apart, Timing::AsRegressed, smooth);
  const std::map<std::string, Eigen::Vector3d> scene{{"start", {0.02, -0.01, 0.3}}, {"goal", {1.0, 0.05, -0.2}}};
  const TaskPath a = plain.reproduce(plain.given(scene)), s = smoothed.reproduce(smoothed.given(scene));
  // Independently of smooth_path's solver: the smoothed x-y-z has less summed squared second
  // difference than GMR's means, and a lower value of the objective it minimises; the gripper and
  // the times are untouched.
  const Eigen::Index T = a.values.rows(), O = static_cast<Eigen::Index>(std::sqrt(a.covariances.rows()));
  const Eigen::RowVectorXd t = a.values.col(0).transpose();
  auto objective = [&](const Eigen::MatrixXd& x) {
    double data = 0, prior = 0, roughness = 0;
    for (Eigen::Index i = 0; i < T; ++i) {
      const Eigen::Matrix3d cov = Eigen::Map<const Eigen::MatrixXd>(a.covariances.col(i).data(), O, O).topLeftCorner<3, 3>();
      const Eigen::Vector3d e = (x.row(i) - a.values.row(i).segment(1, 3)).transpose();
      data += e.dot(cov.ldlt().solve(e));
    }
    for (Eigen::Index i = 1; i + 1 < T; ++i) {
      const double h0 = t(i) - t(i - 1), h1 = t(i + 1) - t(i);
      const Eigen::RowVector3d acc = 2 / (h0 + h1) * ((x.row(i + 1) - x.row(i)) / h1 - (x.row(i) - x.row(i - 1)) / h0);
      prior += (h0 + h1) / 2 * acc.squaredNorm() / smooth.acceleration_rate;
      roughness += acc.squaredNorm();
    }
    return std::pair{data + prior, roughness};
  };
  const auto [obj_a, rough_a] = objective(a.values.middleCols(1, 3));
  const auto [obj_s, rough_s] = objective(s.values.middleCols(1, 3));
  CHECK(obj_s < obj_a);
  CHECK(rough_s < 0.5 * rough_a);
  CHECK(s.values.col(0) == a.values.col(0));
  CHECK(s.values.col(4) == a.values.col(4));
  CHECK(s.covariances == a.covariances);
  CHECK(s.values != a.values);
  const TaskModel back = TaskModel::from_bytes(smoothed.to_bytes());
  REQUIRE(back.smoothness().has_value());
  CHECK(back.smoothness()->acceleration_rate == smooth.acceleration_rate);
  CHECK(back.reproduce(back.given(scene)).values == s.values);
  auto [header, arrays] = split(smoothed.to_bytes());
  CHECK(header["smoothness"]["noise_sd"] == 0.01);
  auto edited = header;
  edited.erase("smoothness");
  const TaskModel old = TaskModel::from_bytes(join(edited, arrays));
  CHECK_FALSE(old.smoothness().has_value());
  CHECK(old.reproduce(old.given(scene)).values == a.values);
  edited = header;
  edited["smoothness"]["acceleration_rate"] = 0;
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(edited, arrays)), Contains("smoothness.acceleration_rate"));
  edited["smoothness"] = "smooth";
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(edited, arrays)), Contains("smoothness"));
  CHECK_THROWS_AS(TaskModel(plain.model(), plain.frames(), 0, std::nullopt, "x", "{}", std::nullopt, {}, YawFusion::Apart,
                            Timing::AsRegressed, Smoothness{0.01, -1.0}),
                  InvalidInput);
}

TEST_CASE("task model file: round trip byte for byte; truncation, edits and newer versions refused by name") {
  const TaskModel tm = known_model();
  const fs::path dir = fs::temp_directory_path() / ("genlfd-task-model-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "two.model";
  tm.save(file.string());
  const std::string bytes = bytes_of(file);
  const TaskModel back = TaskModel::load(file.string());
  CHECK(back.to_bytes() == bytes);
  CHECK(back.name() == "two-frame");
  CHECK(nlohmann::json::parse(back.info_json())["note"] == "test");
  CHECK_FALSE(back.frames()[1].oriented);
  CHECK(back.frames()[1].anchor.isApprox(Eigen::Vector2d(0.01, -0.02)));

  CHECK_THROWS_WITH(TaskModel::from_bytes(bytes.substr(0, bytes.size() - 1), "f"), Contains("truncated"));
  CHECK_THROWS_WITH(TaskModel::from_bytes(bytes + "x", "f"), Contains("trailing bytes"));
  CHECK_THROWS_WITH(TaskModel::from_bytes("{\"format\": 1}", "f"), Contains("genlfd upgrade"));
  CHECK_THROWS_WITH(TaskModel::from_bytes("GENLFDTM", "f"), Contains("not a genlfd task model"));
  auto [header, arrays] = split(bytes);
  auto edited = header;
  edited["version"] = 4;
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(edited, arrays), "f"), Contains("newer than this genlfd reads"));
  edited = header;
  edited["model"]["json"]["n_components"] = 4294967302ull;  // 2^32 + 6 must not wrap to 6
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(edited, arrays), "f"), Contains("n_components"));
  edited = header;
  edited["frames"]["list"][0]["kind"] = "wheel";
  CHECK_THROWS_WITH(TaskModel::from_bytes(join(edited, arrays), "f"), Contains("frames.list[0].kind"));
  edited = header;
  edited["yaw_order"] = 2;  // the columns no longer match
  CHECK_THROWS_AS(TaskModel::from_bytes(join(edited, arrays), "f"), ModelFormatError);
  CHECK_THROWS_WITH(tm.save(dir.string()), Contains("is a folder"));
  CHECK_THROWS_AS(TaskModel::load((dir / "none.model").string()), ModelFormatError);
  CHECK_THROWS_WITH(TaskModel::load(dir.string()), Contains("not a regular file"));
  fs::remove_all(dir);
}

TEST_CASE("a model file's integers cannot wrap: n_components 2^32 + 6 in a core model file is refused") {
  nlohmann::json j = nlohmann::json::parse(model_to_json(fitted_five_column_model()));
  j["n_components"] = 4294967302ull;
  j["options"]["n_components"] = 4294967302ull;
  CHECK_THROWS_WITH(model_from_json(j.dump(), "m"), Contains("must be at most"));
}

TEST_CASE("every input the fuzzers once crashed on is refused with a ModelFormatError") {
  // tests/fuzz/crashes/NAME-*: reproducers kept with their fix (make fuzz writes new ones there).
  int n = 0;
  for (const auto& e : fs::directory_iterator(GENLFD_FUZZ_CRASHES)) {
    const std::string name = e.path().filename().string(), bytes = bytes_of(e.path());
    INFO(name);
    if (name.rfind("fuzz_model-", 0) == 0) CHECK_THROWS_AS(model_from_json(bytes, name), ModelFormatError);
    if (name.rfind("fuzz_ring_model-", 0) == 0) CHECK_THROWS_AS(ring_model_from_json(bytes, name), ModelFormatError);
    if (name.rfind("fuzz_task_model-", 0) == 0) CHECK_THROWS_AS(TaskModel::from_bytes(bytes, name), ModelFormatError);
    ++n;
  }
  CHECK(n >= 2);
}

#ifdef GENLFD_SHARED_DATA
TEST_CASE("image task model on a thesis task: save/load keeps localisation, 8 threads agree with serial") {
  const fs::path task = fs::path(GENLFD_SHARED_DATA) / "thesis-tasks" / "cubeinbox3";
  if (!fs::exists(task / "task.json")) {
    WARN("no shared thesis data; skipped");
    return;
  }
  // OpenCV's own pool at one thread for the whole case: each call then runs on its caller's
  // thread only, which ThreadSanitizer (make sanitize) can follow; OpenCV's uninstrumented TBB
  // workers it cannot, and it reports their hand-offs as races.
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  struct Restore {
    int n;
    ~Restore() { cv::setNumThreads(n); }
  } restore{opencv_threads};
  std::ifstream tf(task / "task.json");
  const nlohmann::json doc = nlohmann::json::parse(tf);
  nlohmann::json cam = doc["camera"];
  cam["type"] = "downward-ideal";
  const Camera camera = camera_from_json(cam.dump());
  std::vector<vision::Keypoints> kps;
  std::vector<cv::Mat> images;
  const vision::KeypointDetector detector;
  for (int m = 1; m <= 4; ++m) {
    images.push_back(read_image((task / ("demo_" + std::to_string(m) + ".jpg")).string()));
    kps.push_back(detector.detect(images.back()));
  }
  ImageFrameSet im;
  im.frames = vision::find_candidate_frames(kps);
  const int M = im.frames.n_images(), n = im.frames.n_frames();
  im.poses = {Eigen::MatrixXd(M, n), Eigen::MatrixXd(M, n), Eigen::MatrixXd(M, n)};
  for (int m = 0; m < M; ++m) {
    vision::Keypoints k;
    k.pixels = im.frames.pixels[m];
    k.angles_deg = im.frames.angles_deg.row(m).transpose();
    const Eigen::MatrixX3d w = vision::keypoint_world_poses(camera, k, camera.plane_z());
    im.poses.x.row(m) = w.col(0).transpose();
    im.poses.y.row(m) = w.col(1).transpose();
    im.poses.theta.row(m) = w.col(2).transpose();
  }
  im.groups = vision::group_frames(im.poses, im.frames.mean_responses());
  im.camera_json = cam.dump();
  im.z = camera.plane_z();
  REQUIRE(im.groups.n_groups() >= 2);
  // The two largest groups; the path runs from the first lead to the second (any fitted model
  // serves here: what is tested is finding the frames and using the model concurrently).
  std::vector<int> order(im.groups.n_groups());
  for (int g = 0; g < im.groups.n_groups(); ++g) order[g] = g;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return im.groups.members[a].size() > im.groups.members[b].size(); });
  // The anchor spelt out: `{}` would value-initialise an Eigen vector, which leaves it
  // uninitialised (the member's `= Zero()` applies only when the initialiser is left out).
  const Eigen::Vector2d at_lead = Eigen::Vector2d::Zero();
  std::vector<FrameSpec> specs = {{"g" + std::to_string(order[0]), FrameSpec::Kind::Group, true, order[0], at_lead},
                                  {"g" + std::to_string(order[1]), FrameSpec::Kind::Group, false, order[1], at_lead}};
  std::vector<Demonstration> demos;
  for (int m = 0; m < M; ++m) {
    Eigen::MatrixX3d leads(2, 3);
    for (int p = 0; p < 2; ++p) {
      const int lead = im.groups.leads[specs[p].group];
      leads.row(p) << im.poses.x(m, lead), im.poses.y(m, lead), im.poses.theta(m, lead);
    }
    const auto frames = task_parameters(specs, 0, leads);
    Eigen::MatrixXd path(5, 50);
    for (int i = 0; i < 50; ++i) {
      const double s = i / 49.0;
      path.col(i) << s, (1 - s) * leads(0, 0) + s * leads(1, 0) + 0.001 * std::sin(7.0 * i + m),
          (1 - s) * leads(0, 1) + s * leads(1, 1) + 0.001 * std::cos(5.0 * i + m), 0.1, s < 0.5;
    }
    demos.emplace_back(path, frames);
  }
  TPGMMOptions o;
  o.n_components = 3;
  o.reg = 1e-5;
  TPGMM model(o);
  model.fit(demos, TaskModel::layout(0));
  const TaskModel tm(model, specs, 0, im, "cubeinbox3-test");

  const cv::Mat scene = read_image((task / "demo_5.jpg").string());
  const TaskPath serial = tm.reproduce(scene);
  CHECK(serial.frames.seen.size() == 2);
  const TaskModel back = TaskModel::from_bytes(tm.to_bytes(), "copy");
  const TaskPath again = back.reproduce(scene);
  CHECK(again.values == serial.values);
  CHECK(again.frames.poses == serial.frames.poses);

  std::vector<TaskPath> results(8);
  std::vector<std::thread> threads;
  for (int k = 0; k < 8; ++k)
    threads.emplace_back([&, k] { results[k] = k % 2 ? tm.reproduce(scene) : tm.reproduce(tm.locate(scene)); });
  for (auto& t : threads) t.join();
  for (const auto& r : results) {
    CHECK(r.values == serial.values);
    CHECK(r.frames.poses == serial.frames.poses);
  }
  cv::Mat small;
  cv::resize(scene, small, cv::Size(), 0.5, 0.5);
  CHECK_THROWS_WITH(tm.locate(small), Contains("but the camera is 912x1216"));
  cv::Mat blank(scene.size(), scene.type(), cv::Scalar(118, 114, 116));
  CHECK_THROWS_AS(tm.locate(blank), FrameNotFound);
  CHECK_THROWS_WITH(tm.locate(blank), Contains("[model frames: "));
}
#endif
