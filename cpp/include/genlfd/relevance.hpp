#pragma once
/// @file relevance.hpp
/// Choosing the nbRelev relevant frames among the P lead frames of a fitted TP-GMM
/// (GENLFD.md section 8): the original's reinforcement-learning search, an exhaustive search over
/// all subsets (the reference answer when the count is small) and the importance score of
/// Alizadeh et al. as a cheap baseline. All three judge a subset by the same cost: reproduce each
/// training demonstration from its own frame poses with that subset only, and take the mean
/// distance to the demonstrated path over the layout's spatial dimensions (x-y by default), in
/// metres.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "genlfd/demonstration.hpp"
#include "genlfd/frame.hpp"
#include "genlfd/tpgmm.hpp"

namespace genlfd {

/// TP-GMR (GMR in each frame, then the product) over a subset of the model's frames, for given
/// poses of those frames only: the reproduction of a new scene where only the relevant frames
/// were localised. TPGMM::reproduce needs every frame; this needs only the chosen ones.
/// @param subset distinct model frame indices (any order)
/// @param frames one pose per subset entry, same order
/// @param t      (T) query times, seconds
/// @throws NotFittedError, InvalidInput (empty or out-of-range or repeated subset, frame count or
///         dimension mismatch, bad t), NumericalError
Reproduction reproduce_subset(const TPGMM& model, const std::vector<int>& subset,
                              const std::vector<Frame>& frames, const Eigen::RowVectorXd& t);

/// Reproductions of the training demonstrations with any subset of frames, made fast by caching.
/// GMR in frame p does not depend on which other frames are used, so each frame's world Gaussians
/// in each demonstration (precision Lambda = (A S A^T)^-1 and Lambda mu) are computed once; a subset
/// then costs only a sum of precisions and one small solve per time step. Read-only after
/// construction, so several threads may query one reproducer.
class SubsetReproducer {
public:
  /// @param demos the training demonstrations (each with the model's P frames); each is
  ///        reproduced at its own time values
  /// @throws NotFittedError, InvalidInput (no demonstrations, wrong dimension or frame count)
  SubsetReproducer(const TPGMM& model, const std::vector<Demonstration>& demos);

  int n_frames() const { return n_frames_; }
  int n_demos() const { return static_cast<int>(paths_xy_.size()); }
  int n_outputs() const { return n_out_; }

  /// World means (O x T_m) of demonstration m reproduced with `subset` (outputs in
  /// DataLayout::output_names() order). @throws InvalidInput on a bad m or subset
  Eigen::MatrixXd reproduce(int m, const std::vector<int>& subset) const;
  /// Mean over t of the distance between that reproduction and demonstration m over the spatial
  /// dimensions (x-y by default), metres.
  double cost(int m, const std::vector<int>& subset) const;
  /// cost() averaged over all demonstrations.
  double mean_cost(const std::vector<int>& subset) const;
  /// Importance score of Alizadeh et al., F_{t,p} = |S_{p,t}^-1| / sum_i |S_{i,t}^-1| on the
  /// spatial block of each frame's world covariance, averaged over t and demonstrations: (P),
  /// sums to 1. Computed from log-determinants (plain determinants underflow).
  Eigen::VectorXd importance() const;

private:
  void check_subset(const std::vector<int>& subset, const char* what) const;
  // World means (O x T) for (m, subset); throws NumericalError on a singular fused precision.
  Eigen::MatrixXd fuse(int m, const std::vector<int>& subset) const;

  int n_frames_ = 0, n_out_ = 0;
  std::vector<int> xy_rows_;  // positions of the spatial outputs among the O outputs
  // Per demonstration m and frame p (index m * P + p): (O*O x T) precisions, (O x T) Lambda mu,
  // (T) log-determinant of the spatial block of the world covariance.
  std::vector<Eigen::MatrixXd> prec_, eta_;
  std::vector<Eigen::RowVectorXd> logdet_xy_;
  std::vector<Eigen::MatrixXd> paths_xy_;  // (s x T_m) demonstrated spatial coordinates
};

enum class RelevanceUpdate {
  Original,     ///< per chosen frame: the mean of r * Delta over the iterations that chose it
  Thesis,       ///< every frame: the sum of r * Delta over the period (the thesis text)
  /// Successive elimination (a bandit rule, the default): rounds that try every surviving frame
  /// once, in random groups of nbRelev on one demonstration; a frame's score is the mean cost of
  /// the groups it was in; the better half survives each stage; the last few survivors are
  /// searched exactly (every subset, cost averaged over all demonstrations). No perturbation,
  /// no policy to starve: every frame is tried equally often until it is eliminated.
  Elimination,
};
std::string to_string(RelevanceUpdate u);                          ///< "original" | "thesis" | "elimination"
RelevanceUpdate relevance_update_from_string(const std::string& s);  ///< @throws InvalidInput

/// Hyper-parameters of the RL search, defaults of GENLFD.md section 8.
struct RelevanceOptions {
  int n_relevant = 2;           ///< nbRelev
  double exploration = 0.05;    ///< scale of the perturbation Delta = exploration (rand - policy)
  double reward_slope = 5.0;    ///< r = sigmoid(-reward_slope * normalised cost)
  /// Budget in reproductions (one demonstration reproduced with one subset); 0: 10 P nbRelev.
  /// Original/thesis: one reproduction per iteration. Elimination: the stages' reproductions plus
  /// M per subset of the exact stage, never more than the budget (except the exact stage's
  /// minimum, M C(nbRelev, nbRelev) = M, when the budget is smaller still).
  int n_iter = 0;
  int period = 0;               ///< original/thesis: iterations per policy update; 0: P
  RelevanceUpdate update = RelevanceUpdate::Elimination;
  std::uint64_t random_state = 0;  ///< seeds std::mt19937_64

  /// @throws InvalidInput naming the first out-of-range option (n_relevant is checked against P
  ///         by the searches)
  void validate() const;
};

/// What a search found. Fields a method does not produce are left empty.
struct RelevanceResult {
  std::vector<int> relevant;     ///< the chosen frames, ascending indices
  Eigen::VectorXd policy;        ///< (P) final probRelev (RL), importance score, or for the
                                 ///< exhaustive search the best subset cost containing each frame
  double cost = 0.0;             ///< mean training cost of `relevant`, metres
  long long n_reproductions = 0; ///< demonstrations reproduced by the search (its budget used)
  // RL only, one entry per iteration:
  std::vector<double> cost_history;           ///< cost of the iteration's subset, metres
  std::vector<std::vector<int>> chosen_history;  ///< the iteration's subset (ascending)
  std::vector<int> demo_history;              ///< the demonstration it reproduced
  Eigen::MatrixXd delta_history;              ///< (P x n_iter): the iteration's perturbation
                                              ///< (P x 0 for elimination, which has none)
  Eigen::MatrixXd policy_history;             ///< (P x n_updates + 1): policy before/after updates;
                                              ///< elimination: uniform over each stage's survivors,
                                              ///< then 1/nbRelev on the answer
  /// Elimination: each frame's score (mean cost of the groups it was tried in, metres) when it
  /// was eliminated or, for the last survivors, after the last stage; NaN if never tried.
  Eigen::VectorXd frame_scores;
  // Exhaustive (and elimination's exact stage over its survivors), one entry per subset in
  // lexicographic order:
  std::vector<std::vector<int>> subsets;
  std::vector<double> subset_costs;
};

/// Number of subsets of size k among n, saturating at UINT64_MAX.
std::uint64_t n_subsets(int n, int k);

/// The RL search (GENLFD.md section 8) with options.update: the original's or the thesis's policy
/// update, or successive elimination (the default). Seeded: the same options give the same result.
/// @throws NotFittedError, InvalidInput (n_relevant < 1 or > P, bad demonstrations)
RelevanceResult search_relevant_rl(const TPGMM& model, const std::vector<Demonstration>& demos,
                                   const RelevanceOptions& options = {});
RelevanceResult search_relevant_rl(const SubsetReproducer& reproducer,
                                   const RelevanceOptions& options = {});

/// Every subset of size n_relevant, ranked by mean training cost; ties go to the
/// lexicographically first subset.
/// @param max_subsets refuse (InvalidInput) when C(P, n_relevant) exceeds it
RelevanceResult search_relevant_exhaustive(const TPGMM& model,
                                           const std::vector<Demonstration>& demos,
                                           int n_relevant = 2, std::uint64_t max_subsets = 5000);
RelevanceResult search_relevant_exhaustive(const SubsetReproducer& reproducer, int n_relevant = 2,
                                           std::uint64_t max_subsets = 5000);

/// The n_relevant frames of largest importance score.
RelevanceResult search_relevant_importance(const TPGMM& model,
                                           const std::vector<Demonstration>& demos,
                                           int n_relevant = 2);
RelevanceResult search_relevant_importance(const SubsetReproducer& reproducer, int n_relevant = 2);

/// How many relevant frames a task needs (GENLFD.md section 8, improve: choose nbRelev
/// automatically). For k = 1 .. max_relevant, the best subset of size k (exhaustive when
/// C(P, k) <= max_subsets, else the RL search with `rl_options` and n_relevant = k) and its mean
/// training cost c_k; the answer is the smallest k with c_k <= (1 + tolerance) min_j c_j: a frame
/// is worth adding only if it cuts the cost by more than the tolerance. The cost is measured on
/// the demonstrations the model was fitted on, so it falls with every added frame, a random
/// distractor included: by up to 20% in `genlfd experiment relevance` (P = 5..35), against 3-5x for
/// a frame the task needs. Hence the default 0.3; at 0.05 the true pair came out in only 5 of 20
/// runs at P = 20 (a third frame was added).
struct NRelevantChoice {
  int n_relevant = 0;                       ///< the chosen k
  std::vector<int> relevant;                ///< its subset, ascending
  std::vector<double> costs;                ///< c_1 .. c_max_relevant, metres
  std::vector<std::vector<int>> subsets;    ///< the best subset of each size
  std::vector<bool> exhaustive;             ///< whether size k was searched exhaustively
};

/// @throws InvalidInput if max_relevant < 1 or > P, or tolerance < 0 or not finite
NRelevantChoice choose_n_relevant(const SubsetReproducer& reproducer, int max_relevant,
                                  double tolerance = 0.3, std::uint64_t max_subsets = 5000,
                                  const RelevanceOptions& rl_options = {});

}  // namespace genlfd
