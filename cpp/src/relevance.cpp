// Relevant-frame searches (GENLFD.md section 8): the original's RL policy search, the exhaustive
// reference and the importance-score baseline, all over one SubsetReproducer.
#include "genlfd/relevance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "genlfd/errors.hpp"

namespace genlfd {
namespace {

// Uniform [0, 1) from the top 53 bits: std::uniform_real_distribution differs between standard
// libraries, and the same seed must give the same search everywhere.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

int uniform_index(std::mt19937_64& rng, int n) {
  return std::min(n - 1, static_cast<int>(uniform01(rng) * n));
}

void check_n_relevant(int n_relevant, int P, const char* what) {
  if (n_relevant < 1 || n_relevant > P)
    throw InvalidInput(std::string(what) + ": n_relevant must be between 1 and the number of frames (" +
                       std::to_string(P) + "), got " + std::to_string(n_relevant));
}

// Indices of the k largest entries, ascending; ties go to the lower index.
std::vector<int> top_k(const Eigen::VectorXd& v, int k) {
  std::vector<int> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return v(a) > v(b); });
  idx.resize(k);
  std::sort(idx.begin(), idx.end());
  return idx;
}

// Clip at 0 and renormalise; a policy that collapsed to all zeros restarts uniform rather than
// dividing by zero.
void renormalise(Eigen::VectorXd& policy) {
  policy = policy.cwiseMax(0.0);
  const double s = policy.sum();
  if (s > 0.0 && std::isfinite(s))
    policy /= s;
  else
    policy.setConstant(1.0 / policy.size());
}

// One period's policy update from its iterations' perturbations, subsets and costs.
void update_policy(Eigen::VectorXd& policy, const std::vector<Eigen::VectorXd>& deltas,
                   const std::vector<std::vector<int>>& chosen, const std::vector<double>& costs,
                   const RelevanceOptions& o) {
  const int n = static_cast<int>(costs.size());
  const auto [lo, hi] = std::minmax_element(costs.begin(), costs.end());
  const double span = *hi - *lo;
  std::vector<double> reward(n);
  for (int j = 0; j < n; ++j) {
    // Constant costs carry no information: every iteration is scored as the best one.
    const double c = span > 0.0 ? (costs[j] - *lo) / span : 0.0;
    reward[j] = 1.0 / (1.0 + std::exp(o.reward_slope * c));
  }
  const int P = static_cast<int>(policy.size());
  if (o.update == RelevanceUpdate::Thesis) {
    for (int j = 0; j < n; ++j) policy += reward[j] * deltas[j];
  } else {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(P);
    Eigen::VectorXi count = Eigen::VectorXi::Zero(P);
    for (int j = 0; j < n; ++j)
      for (int f : chosen[j]) {
        sum(f) += reward[j] * deltas[j](f);
        ++count(f);
      }
    for (int f = 0; f < P; ++f)
      if (count(f) > 0) policy(f) += sum(f) / count(f);
  }
  renormalise(policy);
}

// Every subset of size k of `frames` (ascending), ranked by mean cost over all demonstrations;
// appended to r.subsets / r.subset_costs in lexicographic order; ties go to the first. Returns the
// best subset and sets *best_cost. For each frame f, r.policy(f) becomes the lowest cost of a
// subset containing it (when r.policy has P entries).
std::vector<int> exact_over(const SubsetReproducer& rep, const std::vector<int>& frames, int k, RelevanceResult& r,
                            double* best_cost) {
  const int n = static_cast<int>(frames.size());
  std::vector<int> idx(k), s(k), best;
  std::iota(idx.begin(), idx.end(), 0);
  *best_cost = std::numeric_limits<double>::infinity();
  while (true) {
    for (int i = 0; i < k; ++i) s[i] = frames[idx[i]];
    const double c = rep.mean_cost(s);
    r.n_reproductions += rep.n_demos();
    r.subsets.push_back(s);
    r.subset_costs.push_back(c);
    if (r.policy.size() == rep.n_frames())
      for (int f : s) r.policy(f) = std::min(r.policy(f), c);
    if (c < *best_cost) {
      *best_cost = c;
      best = s;
    }
    // Next combination in lexicographic order.
    int i = k - 1;
    while (i >= 0 && idx[i] == n - k + i) --i;
    if (i < 0) break;
    ++idx[i];
    for (int j = i + 1; j < k; ++j) idx[j] = idx[j - 1] + 1;
  }
  return best;
}

// Successive elimination (RelevanceUpdate::Elimination). The budget B (reproductions) is split
// into an exact stage over the n_final survivors, the largest n with M C(n, k) <= B / 2 (at once
// when M C(P, k) <= B), and equal shares for the halving stages P -> P/2 -> ... -> n_final. A stage
// runs rounds; a round shuffles the survivors, cuts them into groups of k (the last group filled up
// with other survivors) and reproduces one randomly drawn demonstration with every group: all
// frames of a round are judged on the same demonstration, so its difficulty cancels in the
// comparison. A frame's score is the mean cost of all groups it was in (over every stage it
// survived, which all survivors share). A true frame paired with a distractor reproduces far
// better than two distractors, so its score is low from the first round on, whatever its partner;
// and nothing ever stops it from being tried, unlike a policy that can starve it.
RelevanceResult search_elimination(const SubsetReproducer& rep, const RelevanceOptions& o) {
  const int P = rep.n_frames(), k = o.n_relevant, M = rep.n_demos();
  const long long budget = o.n_iter > 0 ? o.n_iter : 10LL * P * k;
  std::mt19937_64 rng(o.random_state);
  auto exact_cost = [&](int n) -> long double { return static_cast<long double>(n_subsets(n, k)) * M; };

  RelevanceResult r;
  r.delta_history.resize(P, 0);
  r.frame_scores = Eigen::VectorXd::Constant(P, std::numeric_limits<double>::quiet_NaN());
  std::vector<int> alive(P);
  std::iota(alive.begin(), alive.end(), 0);
  std::vector<Eigen::VectorXd> histo;
  auto record_policy = [&]() {
    Eigen::VectorXd pol = Eigen::VectorXd::Zero(P);
    for (int f : alive) pol(f) = 1.0 / static_cast<double>(alive.size());
    histo.push_back(pol);
  };
  record_policy();

  if (exact_cost(P) > budget) {
    int n_final = k;
    while (n_final < P && exact_cost(n_final + 1) <= budget / 2.0L) ++n_final;
    int stages = 0;
    for (int n = P; n > n_final; n = std::max(n_final, (n + 1) / 2)) ++stages;
    const long long stage_budget = (budget - static_cast<long long>(exact_cost(n_final))) / stages;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(P), count = Eigen::VectorXd::Zero(P);
    std::vector<int> order, group(k);
    while (static_cast<int>(alive.size()) > n_final) {
      const int n = static_cast<int>(alive.size());
      const int groups = (n + k - 1) / k;
      const long long rounds = std::max<long long>(1, stage_budget / groups);
      for (long long round = 0; round < rounds; ++round) {
        order = alive;
        for (int i = n - 1; i > 0; --i) std::swap(order[i], order[uniform_index(rng, i + 1)]);
        const int m = uniform_index(rng, M);
        for (int g = 0; g < groups; ++g) {
          int filled = 0;
          for (int i = g * k; i < std::min(n, (g + 1) * k); ++i) group[filled++] = order[i];
          // Fill the last group with distinct survivors from the front of this round's order.
          for (int i = 0; filled < k; ++i)
            if (std::find(group.begin(), group.begin() + filled, order[i]) == group.begin() + filled)
              group[filled++] = order[i];
          std::vector<int> subset(group);
          std::sort(subset.begin(), subset.end());
          const double c = rep.cost(m, subset);
          ++r.n_reproductions;
          for (int f : subset) {
            sum(f) += c;
            count(f) += 1.0;
          }
          r.cost_history.push_back(c);
          r.chosen_history.push_back(subset);
          r.demo_history.push_back(m);
        }
      }
      for (int f : alive) r.frame_scores(f) = sum(f) / count(f);
      // Keep the better half (lower score; ties to the lower index), never fewer than n_final.
      std::stable_sort(alive.begin(), alive.end(),
                       [&](int a, int b) { return r.frame_scores(a) < r.frame_scores(b); });
      alive.resize(std::max(n_final, (n + 1) / 2));
      std::sort(alive.begin(), alive.end());
      record_policy();
    }
  }
  double best = 0.0;
  r.relevant = exact_over(rep, alive, k, r, &best);  // r.policy is still empty: not touched
  r.cost = best;
  r.policy = Eigen::VectorXd::Zero(P);
  for (int f : r.relevant) r.policy(f) = 1.0 / k;
  histo.push_back(r.policy);
  r.policy_history.resize(P, static_cast<Eigen::Index>(histo.size()));
  for (size_t i = 0; i < histo.size(); ++i) r.policy_history.col(static_cast<Eigen::Index>(i)) = histo[i];
  return r;
}

}  // namespace

std::string to_string(RelevanceUpdate u) {
  switch (u) {
    case RelevanceUpdate::Thesis: return "thesis";
    case RelevanceUpdate::Elimination: return "elimination";
    default: return "original";
  }
}

RelevanceUpdate relevance_update_from_string(const std::string& s) {
  if (s == "original") return RelevanceUpdate::Original;
  if (s == "thesis") return RelevanceUpdate::Thesis;
  if (s == "elimination") return RelevanceUpdate::Elimination;
  throw InvalidInput("update must be \"elimination\", \"original\" or \"thesis\", got \"" + s + "\"");
}

void RelevanceOptions::validate() const {
  if (n_relevant < 1) throw InvalidInput("n_relevant must be at least 1, got " + std::to_string(n_relevant));
  // Below 1 the perturbed policy keeps a positive sum (>= 1 - exploration), so normalising it is safe.
  if (!(exploration > 0.0 && exploration < 1.0))
    throw InvalidInput("exploration must be in (0, 1), got " + std::to_string(exploration));
  if (!(reward_slope > 0.0) || !std::isfinite(reward_slope))
    throw InvalidInput("reward_slope must be a positive finite number, got " + std::to_string(reward_slope));
  if (n_iter < 0) throw InvalidInput("n_iter must be >= 0 (0: 10 P n_relevant), got " + std::to_string(n_iter));
  if (period < 0) throw InvalidInput("period must be >= 0 (0: P), got " + std::to_string(period));
}

std::uint64_t n_subsets(int n, int k) {
  if (k < 0 || n < 0 || k > n) return 0;
  k = std::min(k, n - k);
  std::uint64_t c = 1;
  for (int i = 1; i <= k; ++i) {
    const std::uint64_t num = static_cast<std::uint64_t>(n - k + i);
    // c * num / i is exact at every step; saturate instead of overflowing.
    if (c > std::numeric_limits<std::uint64_t>::max() / num) return std::numeric_limits<std::uint64_t>::max();
    c = c * num / i;
  }
  return c;
}

RelevanceResult search_relevant_rl(const TPGMM& model, const std::vector<Demonstration>& demos,
                                   const RelevanceOptions& options) {
  options.validate();
  if (model.fitted()) check_n_relevant(options.n_relevant, model.n_frames(), "search_relevant_rl");
  return search_relevant_rl(SubsetReproducer(model, demos), options);
}

RelevanceResult search_relevant_rl(const SubsetReproducer& rep, const RelevanceOptions& o) {
  o.validate();
  const int P = rep.n_frames(), k = o.n_relevant;
  check_n_relevant(k, P, "search_relevant_rl");
  if (o.update == RelevanceUpdate::Elimination) return search_elimination(rep, o);
  const int n_iter = o.n_iter > 0 ? o.n_iter : 10 * P * k;
  const int period = o.period > 0 ? o.period : P;
  std::mt19937_64 rng(o.random_state);

  RelevanceResult r;
  Eigen::VectorXd policy = Eigen::VectorXd::Constant(P, 1.0 / P);
  std::vector<Eigen::VectorXd> histo{policy};
  std::vector<Eigen::VectorXd> deltas;
  std::vector<std::vector<int>> chosen;
  std::vector<double> costs;
  Eigen::VectorXd delta(P);
  r.delta_history.resize(P, n_iter);
  for (int it = 0; it < n_iter; ++it) {
    for (int p = 0; p < P; ++p) delta(p) = o.exploration * (uniform01(rng) - policy(p));
    // Normalising (policy + delta) keeps its order, so the top-k is taken on the sum directly.
    const Eigen::VectorXd lambda = (policy + delta) / (policy + delta).sum();
    const std::vector<int> subset = top_k(lambda, k);
    const int m = uniform_index(rng, rep.n_demos());
    const double c = rep.cost(m, subset);
    deltas.push_back(delta);
    chosen.push_back(subset);
    costs.push_back(c);
    r.cost_history.push_back(c);
    r.chosen_history.push_back(subset);
    r.demo_history.push_back(m);
    r.delta_history.col(it) = delta;
    if (static_cast<int>(costs.size()) == period || it == n_iter - 1) {
      update_policy(policy, deltas, chosen, costs, o);
      histo.push_back(policy);
      deltas.clear();
      chosen.clear();
      costs.clear();
    }
  }
  r.policy = policy;
  r.policy_history.resize(P, static_cast<Eigen::Index>(histo.size()));
  for (size_t i = 0; i < histo.size(); ++i) r.policy_history.col(static_cast<Eigen::Index>(i)) = histo[i];
  r.relevant = top_k(policy, k);
  r.cost = rep.mean_cost(r.relevant);
  r.n_reproductions = n_iter;  // the final mean_cost only reports the answer, it does not search
  return r;
}

RelevanceResult search_relevant_exhaustive(const TPGMM& model, const std::vector<Demonstration>& demos,
                                           int n_relevant, std::uint64_t max_subsets) {
  if (model.fitted()) check_n_relevant(n_relevant, model.n_frames(), "search_relevant_exhaustive");
  return search_relevant_exhaustive(SubsetReproducer(model, demos), n_relevant, max_subsets);
}

RelevanceResult search_relevant_exhaustive(const SubsetReproducer& rep, int n_relevant,
                                           std::uint64_t max_subsets) {
  const int P = rep.n_frames();
  check_n_relevant(n_relevant, P, "search_relevant_exhaustive");
  const std::uint64_t count = n_subsets(P, n_relevant);
  if (count > max_subsets)
    throw InvalidInput("search_relevant_exhaustive: C(" + std::to_string(P) + ", " + std::to_string(n_relevant) +
                       ") = " + std::to_string(count) + " subsets exceeds max_subsets = " +
                       std::to_string(max_subsets) + "; use the RL search or raise max_subsets");
  RelevanceResult r;
  r.policy = Eigen::VectorXd::Constant(P, std::numeric_limits<double>::infinity());
  std::vector<int> all(P);
  std::iota(all.begin(), all.end(), 0);
  r.relevant = exact_over(rep, all, n_relevant, r, &r.cost);
  return r;
}

RelevanceResult search_relevant_importance(const TPGMM& model, const std::vector<Demonstration>& demos,
                                           int n_relevant) {
  if (model.fitted()) check_n_relevant(n_relevant, model.n_frames(), "search_relevant_importance");
  return search_relevant_importance(SubsetReproducer(model, demos), n_relevant);
}

RelevanceResult search_relevant_importance(const SubsetReproducer& rep, int n_relevant) {
  check_n_relevant(n_relevant, rep.n_frames(), "search_relevant_importance");
  RelevanceResult r;
  r.policy = rep.importance();
  r.relevant = top_k(r.policy, n_relevant);
  r.cost = rep.mean_cost(r.relevant);
  return r;
}

NRelevantChoice choose_n_relevant(const SubsetReproducer& rep, int max_relevant, double tolerance,
                                  std::uint64_t max_subsets, const RelevanceOptions& rl_options) {
  const int P = rep.n_frames();
  if (max_relevant < 1 || max_relevant > P)
    throw InvalidInput("choose_n_relevant: max_relevant must be between 1 and the number of frames (" +
                       std::to_string(P) + "), got " + std::to_string(max_relevant));
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    throw InvalidInput("choose_n_relevant: tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  NRelevantChoice out;
  for (int k = 1; k <= max_relevant; ++k) {
    const bool ex = n_subsets(P, k) <= max_subsets;
    RelevanceResult r;
    if (ex) {
      r = search_relevant_exhaustive(rep, k, max_subsets);
    } else {
      RelevanceOptions o = rl_options;
      o.n_relevant = k;
      r = search_relevant_rl(rep, o);
    }
    out.costs.push_back(r.cost);
    out.subsets.push_back(r.relevant);
    out.exhaustive.push_back(ex);
  }
  const double best = *std::min_element(out.costs.begin(), out.costs.end());
  for (int k = 1; k <= max_relevant; ++k)
    if (out.costs[k - 1] <= (1.0 + tolerance) * best) {
      out.n_relevant = k;
      out.relevant = out.subsets[k - 1];
      break;
    }
  return out;
}

}  // namespace genlfd
