#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <algorithm>
#include <limits>
#include <random>

#include "genlfd/errors.hpp"
#include "genlfd/relevance.hpp"

using namespace genlfd;

namespace {

// A task whose path depends on two frames only: it starts at a local curve of frame `a`, blends
// into a local curve of frame `b`, and the remaining frames sit at random poses per demonstration.
struct Task {
  std::vector<Demonstration> demos;
  int a, b;
};

Task make_task(int P, int a, int b, int M, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.003);
  const int T = 100;
  Task task{{}, a, b};
  for (int m = 0; m < M; ++m) {
    std::vector<Frame> frames;
    for (int p = 0; p < P; ++p) frames.push_back(Frame::planar(u(rng), u(rng), 3.0 * u(rng)));
    // The end frame sits 0.8 m from the start frame, in a random direction.
    const double dir = 3.0 * u(rng);
    frames[b] = Frame::planar(frames[a].b()(0) + 0.8 * std::cos(dir), frames[a].b()(1) + 0.8 * std::sin(dir),
                              dir + 0.4 * u(rng));
    Eigen::MatrixXd path(3, T);
    for (int t = 0; t < T; ++t) {
      const double s = (t + 1.0) / T, w = s * s * (3 - 2 * s);
      const Eigen::Vector2d la(0.5 * s, 0.1 * std::sin(3 * s)), lb(-0.5 * (1 - s), 0.1 * (1 - s));
      const Eigen::Vector2d xa = frames[a].A() * la + frames[a].b(), xb = frames[b].A() * lb + frames[b].b();
      path(0, t) = 2.0 * s;
      path.block<2, 1>(1, t) = (1 - w) * xa + w * xb + Eigen::Vector2d(noise(rng), noise(rng));
    }
    task.demos.emplace_back(path, frames);
  }
  return task;
}

TPGMM fitted(const Task& task) {
  TPGMMOptions o;
  o.n_components = 4;
  TPGMM model(o);
  model.fit(task.demos, DataLayout::planar());
  return model;
}

std::vector<int> sorted_pair(int a, int b) { return a < b ? std::vector<int>{a, b} : std::vector<int>{b, a}; }

}  // namespace

TEST_CASE("RL search finds the two true frames among five and agrees with the exhaustive search") {
  const Task task = make_task(5, 3, 1, 5, 7);
  const TPGMM model = fitted(task);
  RelevanceOptions o;
  o.update = RelevanceUpdate::Original;
  o.random_state = 3;
  const RelevanceResult rl = search_relevant_rl(model, task.demos, o);
  const RelevanceResult ex = search_relevant_exhaustive(model, task.demos, 2);
  CHECK(rl.relevant == sorted_pair(task.a, task.b));
  CHECK(ex.relevant == sorted_pair(task.a, task.b));
  CHECK(rl.cost == Approx(ex.cost).epsilon(1e-12));
  CHECK(rl.cost_history.size() == 100u);  // 10 P nbRelev
  CHECK(rl.n_reproductions == 100);
  CHECK(rl.policy_history.cols() == 21);  // initial policy + one per period of P
  // The true pair reproduces far better than any pair missing a true frame.
  for (size_t i = 0; i < ex.subsets.size(); ++i)
    if (ex.subsets[i] != ex.relevant) CHECK(ex.subset_costs[i] > 1.4 * ex.cost);
}

TEST_CASE("the policy stays a distribution and the search is seeded") {
  const Task task = make_task(6, 0, 4, 4, 11);
  const TPGMM model = fitted(task);
  const SubsetReproducer rep(model, task.demos);
  for (auto update : {RelevanceUpdate::Original, RelevanceUpdate::Thesis}) {
    RelevanceOptions o;
    o.update = update;
    o.random_state = 42;
    const RelevanceResult r1 = search_relevant_rl(rep, o), r2 = search_relevant_rl(rep, o);
    for (Eigen::Index c = 0; c < r1.policy_history.cols(); ++c) {
      CHECK(r1.policy_history.col(c).minCoeff() >= 0.0);
      CHECK(r1.policy_history.col(c).sum() == Approx(1.0).epsilon(1e-12));
    }
    CHECK(r1.policy == r2.policy);
    CHECK(r1.cost_history == r2.cost_history);
    CHECK(r1.demo_history == r2.demo_history);
    o.random_state = 43;
    CHECK(search_relevant_rl(rep, o).delta_history != r1.delta_history);
  }
}

TEST_CASE("the first period's update follows GENLFD.md section 8, rebuilt from the recorded history") {
  const Task task = make_task(5, 2, 0, 4, 5);
  const TPGMM model = fitted(task);
  const SubsetReproducer rep(model, task.demos);
  for (auto update : {RelevanceUpdate::Original, RelevanceUpdate::Thesis}) {
    RelevanceOptions o;
    o.update = update;
    o.random_state = 9;
    const RelevanceResult r = search_relevant_rl(rep, o);
    const int P = 5;
    Eigen::VectorXd policy = Eigen::VectorXd::Constant(P, 0.2);
    const auto& c = r.cost_history;
    const double lo = *std::min_element(c.begin(), c.begin() + P), hi = *std::max_element(c.begin(), c.begin() + P);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(P), count = Eigen::VectorXd::Zero(P);
    for (int j = 0; j < P; ++j) {
      const Eigen::VectorXd d = r.delta_history.col(j);
      // Perturbations are 0.05 (rand - policy) with rand in [0, 1).
      CHECK(((d.array() / 0.05 + policy.array()) >= 0.0).all());
      CHECK(((d.array() / 0.05 + policy.array()) < 1.0).all());
      // The chosen pair is the top two of policy + delta, and its cost is that reproduction's.
      Eigen::VectorXd l = policy + d;
      int i1 = 0;
      l.maxCoeff(&i1);
      l(i1) = -1e9;
      int i2 = 0;
      l.maxCoeff(&i2);
      CHECK(r.chosen_history[j] == sorted_pair(i1, i2));
      CHECK(c[j] == rep.cost(r.demo_history[j], r.chosen_history[j]));
      const double reward = 1.0 / (1.0 + std::exp(5.0 * (c[j] - lo) / (hi - lo)));
      for (int f = 0; f < P; ++f) {
        const bool chosen = f == i1 || f == i2;
        if (update == RelevanceUpdate::Thesis || chosen) sum(f) += reward * d(f);
        if (chosen) count(f) += 1;
      }
    }
    for (int f = 0; f < P; ++f)
      policy(f) += update == RelevanceUpdate::Thesis ? sum(f) : (count(f) > 0 ? sum(f) / count(f) : 0.0);
    policy = policy.cwiseMax(0.0) / policy.cwiseMax(0.0).sum();
    CHECK((r.policy_history.col(1) - policy).cwiseAbs().maxCoeff() < 1e-14);
  }
}

TEST_CASE("elimination is the default rule, finds the true pair within 10 P nbRelev and repeats exactly") {
  CHECK(RelevanceOptions{}.update == RelevanceUpdate::Elimination);
  CHECK(relevance_update_from_string("elimination") == RelevanceUpdate::Elimination);
  CHECK(to_string(RelevanceUpdate::Elimination) == "elimination");
  for (const int P : {5, 12, 40}) {
    const Task task = make_task(P, P - 2, 1, 5, 100 + P);
    const SubsetReproducer rep(fitted(task), task.demos);
    RelevanceOptions o;
    o.random_state = 7;
    const RelevanceResult r1 = search_relevant_rl(rep, o), r2 = search_relevant_rl(rep, o);
    CHECK(r1.relevant == sorted_pair(task.a, task.b));
    CHECK(r1.cost == rep.mean_cost(r1.relevant));
    CHECK(r1.n_reproductions <= 10LL * P * 2);
    // Bit for bit the same search from the same seed.
    CHECK(r1.chosen_history == r2.chosen_history);
    CHECK(r1.demo_history == r2.demo_history);
    CHECK(r1.cost_history == r2.cost_history);
    CHECK(r1.subsets == r2.subsets);
    CHECK(r1.policy == r2.policy);
    // Every recorded group cost is that reproduction's, and the counts add up.
    long long count = static_cast<long long>(r1.cost_history.size());
    for (size_t j = 0; j < r1.cost_history.size(); ++j)
      CHECK(r1.cost_history[j] == rep.cost(r1.demo_history[j], r1.chosen_history[j]));
    for (size_t j = 0; j < r1.subsets.size(); ++j) CHECK(r1.subset_costs[j] == rep.mean_cost(r1.subsets[j]));
    count += static_cast<long long>(r1.subsets.size()) * rep.n_demos();
    CHECK(r1.n_reproductions == count);
    for (Eigen::Index c = 0; c < r1.policy_history.cols(); ++c)
      CHECK(r1.policy_history.col(c).sum() == Approx(1.0).epsilon(1e-12));
    if (P == 5) {
      // M C(5, 2) = 50 <= 100: the budget affords the exact search at once.
      CHECK(r1.cost_history.empty());
      CHECK(r1.subsets.size() == 10u);
    } else {
      CHECK(!r1.cost_history.empty());
      o.random_state = 8;
      CHECK(search_relevant_rl(rep, o).chosen_history != r1.chosen_history);
    }
  }
}

TEST_CASE("elimination: each stage keeps the frames of lowest mean group cost") {
  const Task task = make_task(30, 4, 17, 4, 77);
  const SubsetReproducer rep(fitted(task), task.demos);
  RelevanceOptions o;
  o.random_state = 1;
  const RelevanceResult r = search_relevant_rl(rep, o);
  CHECK(r.relevant == sorted_pair(4, 17));
  // Budget 10 P 2 = 600; exact stage over n_final = 12 survivors (M C(12, 2) = 264 <= 300 < M C(13, 2));
  // halving stages 30 -> 15 -> 12 share (600 - 264) / 2 = 168, so stage one is 168 / 15 = 11
  // rounds of 15 groups.
  const size_t j = 11 * 15;
  REQUIRE(r.chosen_history.size() > j);
  const Eigen::VectorXd& after = r.policy_history.col(1);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(30), count = Eigen::VectorXd::Zero(30);
  for (size_t i = 0; i < j; ++i) {
    for (int f : r.chosen_history[i]) {
      sum(f) += r.cost_history[i];
      count(f) += 1;
    }
    // One demonstration per round.
    CHECK(r.demo_history[i] == r.demo_history[i - i % 15]);
  }
  for (size_t i = j; i < r.chosen_history.size(); ++i)
    for (int f : r.chosen_history[i]) CHECK(after(f) > 0);
  const Eigen::VectorXd score = sum.cwiseQuotient(count);
  double worst_kept = -1.0, best_dropped = std::numeric_limits<double>::infinity();
  for (int f = 0; f < 30; ++f) {
    CHECK(count(f) == 11);  // every frame once a round
    if (after(f) > 0) worst_kept = std::max(worst_kept, score(f));
    else best_dropped = std::min(best_dropped, score(f));
  }
  CHECK(worst_kept <= best_dropped);
  CHECK((after.array() > 0).count() == 15);
}

TEST_CASE("elimination finds three frames too") {
  // Frames 2 and 9 carry the path; a third (frame 6) pulls its middle.
  Task task = make_task(14, 2, 9, 5, 5);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& d : task.demos) {
    const Frame c = Frame::planar(u(rng), u(rng), 3.0 * u(rng));
    d.frames[6] = c;
    for (Eigen::Index t = 0; t < d.path.cols(); ++t) {
      const double s = (t + 1.0) / d.path.cols(), bump = std::sin(M_PI * s);
      d.path.block<2, 1>(1, t) = (1 - bump) * d.path.block<2, 1>(1, t) + bump * (c.A() * Eigen::Vector2d(0.3, 0.0) + c.b());
    }
  }
  const SubsetReproducer rep(fitted(task), task.demos);
  RelevanceOptions o;
  o.n_relevant = 3;
  const RelevanceResult ex = search_relevant_exhaustive(rep, 3);
  const RelevanceResult r = search_relevant_rl(rep, o);
  // The bump frame is one of the three; elimination agrees with the exhaustive answer.
  CHECK(std::count(ex.relevant.begin(), ex.relevant.end(), 6) == 1);
  CHECK(r.relevant == ex.relevant);
  CHECK(r.cost == ex.cost);
  CHECK(r.n_reproductions <= 10LL * 14 * 3);
}

TEST_CASE("subset reproduction: all frames equal TPGMM::reproduce, one frame is that frame's GMR") {
  const Task task = make_task(4, 1, 2, 4, 3);
  const TPGMM model = fitted(task);
  const SubsetReproducer rep(model, task.demos);
  const Demonstration& d = task.demos[2];
  const Eigen::RowVectorXd t = d.path.row(0);
  const Reproduction full = model.reproduce(d.frames, t);
  CHECK((rep.reproduce(2, {0, 1, 2, 3}) - full.means).cwiseAbs().maxCoeff() < 1e-10);
  const Reproduction sub = reproduce_subset(model, {3, 0, 2, 1}, {d.frames[3], d.frames[0], d.frames[2], d.frames[1]}, t);
  CHECK((sub.means - full.means).cwiseAbs().maxCoeff() < 1e-10);
  CHECK((sub.covariances - full.covariances).cwiseAbs().maxCoeff() < 1e-12);

  const GMRResult g = gmr(model.frame_gmm(2), t, 0);
  const Eigen::MatrixXd world = (d.frames[2].A() * g.means).colwise() + d.frames[2].b();
  CHECK((rep.reproduce(2, {2}) - world).cwiseAbs().maxCoeff() < 1e-10);
  const Reproduction one = reproduce_subset(model, {2}, {d.frames[2]}, t);
  CHECK((one.means - world).cwiseAbs().maxCoeff() < 1e-10);

  // The cost is the mean x-y distance to the demonstrated path.
  const Eigen::MatrixXd mu = rep.reproduce(2, {1, 2});
  const double cost = (mu - d.path.bottomRows(2)).colwise().norm().mean();
  CHECK(rep.cost(2, {1, 2}) == Approx(cost).epsilon(1e-12));

  const Eigen::VectorXd imp = rep.importance();
  CHECK(imp.sum() == Approx(1.0).epsilon(1e-12));
  CHECK(imp.minCoeff() > 0.0);
}

TEST_CASE("exhaustive search visits every subset once") {
  const Task task = make_task(6, 4, 5, 3, 21);
  const SubsetReproducer rep(fitted(task), task.demos);
  const RelevanceResult r = search_relevant_exhaustive(rep, 3);
  REQUIRE(r.subsets.size() == 20u);
  for (size_t i = 1; i < r.subsets.size(); ++i) CHECK(r.subsets[i - 1] < r.subsets[i]);
  for (size_t i = 0; i < r.subsets.size(); ++i) CHECK(r.subset_costs[i] == rep.mean_cost(r.subsets[i]));
  CHECK(r.cost == *std::min_element(r.subset_costs.begin(), r.subset_costs.end()));
  CHECK(n_subsets(35, 2) == 595u);
  CHECK(n_subsets(25, 5) == 53130u);
  CHECK(n_subsets(5, 6) == 0u);
  CHECK(n_subsets(200, 100) == std::numeric_limits<std::uint64_t>::max());
}

TEST_CASE("bad input gets typed errors") {
  const Task task = make_task(5, 0, 1, 3, 1);
  const TPGMM model = fitted(task);
  RelevanceOptions o;
  o.n_relevant = 0;
  CHECK_THROWS_AS(search_relevant_rl(model, task.demos, o), InvalidInput);
  o.n_relevant = 6;
  CHECK_THROWS_AS(search_relevant_rl(model, task.demos, o), InvalidInput);
  o.n_relevant = 2;
  o.exploration = 1.5;
  CHECK_THROWS_AS(search_relevant_rl(model, task.demos, o), InvalidInput);
  CHECK_THROWS_AS(search_relevant_rl(TPGMM(), task.demos, {}), NotFittedError);
  CHECK_THROWS_AS(search_relevant_exhaustive(TPGMM(), task.demos), NotFittedError);
  CHECK_THROWS_AS(reproduce_subset(TPGMM(), {0}, {task.demos[0].frames[0]}, Eigen::RowVectorXd::Ones(3)),
                  NotFittedError);
  const Task other = make_task(4, 0, 1, 3, 1);
  CHECK_THROWS_AS(SubsetReproducer(model, other.demos), InvalidInput);
  CHECK_THROWS_AS(SubsetReproducer(model, {}), InvalidInput);
  CHECK_THROWS_AS(search_relevant_exhaustive(model, task.demos, 2, 5), InvalidInput);
  CHECK_THROWS_AS(search_relevant_importance(model, task.demos, 7), InvalidInput);
  const SubsetReproducer rep(model, task.demos);
  CHECK_THROWS_AS(rep.cost(0, {}), InvalidInput);
  CHECK_THROWS_AS(rep.cost(0, {1, 1}), InvalidInput);
  CHECK_THROWS_AS(rep.cost(0, {5}), InvalidInput);
  CHECK_THROWS_AS(rep.cost(3, {0}), InvalidInput);
  CHECK_THROWS_AS(reproduce_subset(model, {0, 1}, {task.demos[0].frames[0]}, Eigen::RowVectorXd::Ones(3)),
                  InvalidInput);
  CHECK_THROWS_AS(relevance_update_from_string("greedy"), InvalidInput);
}

TEST_CASE("choose_n_relevant: a two-frame task needs two frames") {
  const Task task = make_task(5, 3, 1, 5, 7);
  const SubsetReproducer rep(fitted(task), task.demos);
  const NRelevantChoice c = choose_n_relevant(rep, 3);
  CHECK(c.n_relevant == 2);
  CHECK(c.relevant == sorted_pair(task.a, task.b));
  REQUIRE(c.costs.size() == 3u);
  CHECK(c.costs[0] > 1.3 * c.costs[1]);
  CHECK(c.costs[1] == rep.mean_cost(c.relevant));
  CHECK(c.exhaustive == std::vector<bool>{true, true, true});
  // With max_subsets = 4 the pairs (10 of them) go to the RL search.
  const NRelevantChoice r = choose_n_relevant(rep, 2, 0.05, 4);
  CHECK(r.exhaustive == std::vector<bool>{false, false});
  // The RL search may miss (this seed does at k = 2), but it can never beat the exhaustive answer.
  for (int k = 0; k < 2; ++k) CHECK(r.costs[k] >= c.costs[k] - 1e-15);
  CHECK(static_cast<int>(r.relevant.size()) == r.n_relevant);
  CHECK_THROWS_AS(choose_n_relevant(rep, 0), InvalidInput);
  CHECK_THROWS_AS(choose_n_relevant(rep, 6), InvalidInput);
  CHECK_THROWS_AS(choose_n_relevant(rep, 2, -1.0), InvalidInput);
}
