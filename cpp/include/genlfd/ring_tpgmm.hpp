#pragma once
/// @file ring_tpgmm.hpp
/// TP-GMM/TP-GMR with ring Gaussians for orientation-less frames (GENLFD.md sections 5-7).
///
/// Composes the core TPGMM: fit() trains a reproduction TP-GMM (unsmoothed, converged), a
/// classifying TP-GMM (smoothed, by default) whose components feed the thesis OLF criteria, runs
/// the turns test on the demonstrations (RingFrames), and fits one radius model per frame. reproduce() runs TP-GMR in which, at every time step, every OLF's ring
/// is replaced by one Gaussian (ring_geometry.hpp) before the product of the frames.
///
/// Frames with a scaled matrix A = s R map a local radius r to a world radius s r, with
/// s = sqrt(|det A_xy|); rings are exact for such (similarity) frames only.

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "genlfd/olf.hpp"
#include "genlfd/ring_direction.hpp"
#include "genlfd/ring_geometry.hpp"
#include "genlfd/ring_model.hpp"
#include "genlfd/tpgmm.hpp"

namespace genlfd {

/// How an OLF ring chooses between the two points where it crosses another OLF's ring.
enum class SideRule {
  NearestPlain,  ///< the point nearer the plain (ring-free) TP-GMR estimate at that t (GENLFD.md 7)
  LowerIndex,    ///< the original's rule: +90 degrees from the lower-index frame's centre line
  MajorityVote,  ///< the side most training demonstrations passed at that t (GENLFD.md 7)
  /// The point nearer the path's previous step (the plain estimate at the first step): keeps the
  /// path on one side instead of flipping whenever the plain estimate crosses the centre line.
  /// Assumes ascending query times. The default: measured better than NearestPlain on every
  /// metric of ring-vs-plain (docs/rings.md).
  NearestPrevious,
};
std::string to_string(SideRule r);  ///< "nearest-plain" | "lower-index" | "majority-vote" | "nearest-previous"
SideRule side_rule_from_string(const std::string& s);  ///< @throws InvalidInput

/// Which point of an OLF ring stands for an OF neighbour (GENLFD.md 7.1).
enum class OFPoint {
  /// The ring point nearest the OF's regressed mean (GENLFD.md 7.1 as written).
  NearestMean,
  /// The ring point nearest the path's previous step (the OF's mean at the first step): the path
  /// moves radially with mu_r(t) instead of jumping to the ray towards a far OF's mean, and the
  /// OF still pulls the path through the product. Measured better on every metric of
  /// ring-vs-plain (docs/rings.md). Assumes ascending query times.
  NearestPrevious,
};
std::string to_string(OFPoint r);  ///< "nearest-mean" | "nearest-previous"
OFPoint of_point_from_string(const std::string& s);  ///< @throws InvalidInput

/// How an OLF's ring becomes one Gaussian at each time step.
enum class RingRule {
  /// GENLFD.md 7 as the thesis has it: the ring point chosen against the other frames (circle
  /// intersections and OF points, side_rule and of_point), covariance sigma_r^2 I. It models the
  /// distance only, so the path can run out and back along a ray (docs/rings.md).
  Point,
  /// The direction model's Gaussian (ring_direction.hpp): the radius and the direction of the
  /// path seen from the OLF relative to another frame, regressed together, give a full position
  /// per step. With several other frames, the reference is the one the demonstrations' direction
  /// is most concentrated about (mean length of the regressed direction over the training grid;
  /// the next one if it sits on the OLF's origin in the scene). An OLF without a usable other
  /// frame falls back on Point. The default: measured closer to the ground truth than Point and
  /// plain (docs/rings.md).
  Directed,
};
std::string to_string(RingRule r);  ///< "point" | "directed"
RingRule ring_rule_from_string(const std::string& s);  ///< @throws InvalidInput

/// Which frames get rings (docs/rings.md "Which frames get rings").
enum class RingFrames {
  /// Where the thesis criteria (identify_olf on the classifying fit) call the frame an OLF.
  Thesis,
  /// Also where the turns test (identify_olf_turns) has held-out evidence against the frame's
  /// axes: gain G < 0. The two tests miss different OLFs (the thesis criteria one whose chance
  /// narrow component stretches along the path, the turns test one where the others' chance
  /// agreement in its axes survives), and the two errors do not cost the same: a ring on an OF
  /// still shrinks to the frame, an OLF kept oriented can end off it. G = 0 means no held-out
  /// demonstration was scored (the others never found steps where the frame's axes win, as with
  /// three demonstrations, where each inner judge is predicted from one other): no evidence, so
  /// it does not overturn the thesis criteria. The test needs three demonstrations of equal
  /// length in a planar layout; otherwise only the thesis criteria decide. The default.
  ThesisOrTurns,
};
std::string to_string(RingFrames r);                        ///< "thesis" | "thesis-or-turns"
RingFrames ring_frames_from_string(const std::string& s);  ///< @throws InvalidInput

/// Floor (world units squared, added on the diagonal) of a directed ring's covariance: keeps the
/// precision finite where both the radius and the direction have collapsed (a micrometre).
inline constexpr double kDirectedCovarianceFloor = 1e-12;

struct RingTPGMMOptions {
  TPGMMOptions tpgmm;              ///< the reproduction fit (and the radius models)
  bool classify_smoothing = true;  ///< fit the classifying TP-GMM with the demonstration-aware smoothing
  OLFOptions olf;
  RingFrames ring_frames = RingFrames::ThesisOrTurns;
  SideRule side_rule = SideRule::NearestPrevious;
  OFPoint of_point = OFPoint::NearestPrevious;
  RingRule ring_rule = RingRule::Directed;
  /// How RingRule::Directed takes the direction from the training demonstrations. Demonstrated
  /// by default; `genlfd train` chooses by held-out error (docs/rings.md "Chance agreement").
  DirectionEstimate direction_estimate = DirectionEstimate::Demonstrated;
  /// Components of each radius GMM; 0 means 2 * tpgmm.n_components. Measured on the synthetic
  /// tasks: with K components EM sometimes spreads one over most of t and the GMR radius misses
  /// 0 at the frame (end error 5 cm); 2K follows r(t) through both slit kinks.
  int ring_components = 0;

  int radius_components() const { return ring_components > 0 ? ring_components : 2 * tpgmm.n_components; }
  void validate() const;  ///< @throws InvalidInput
};

/// Per-pair training votes for SideRule::MajorityVote: for frames p < q, at each training time
/// index, the sign (+1, -1, 0 for a tie) of the sum over demonstrations of
/// sign((b_q - b_p) x (xi_t - b_p)).
using SideVotes = std::map<std::pair<int, int>, Eigen::VectorXi>;

/// Direction models keyed by (OLF frame, reference frame).
using DirectionModels = std::map<std::pair<int, int>, DirectionModel>;

class RingTPGMM {
public:
  explicit RingTPGMM(RingTPGMMOptions options = {});

  /// Fits everything on the demonstrations; `overrides` (frame index -> OLF flag) replace the
  /// identifier's verdicts. @throws InvalidInput for bad demonstrations or an override naming a
  /// frame that does not exist
  RingTPGMM& fit(const std::vector<Demonstration>& demos, const DataLayout& layout,
                 const std::map<int, bool>& overrides = {});

  /// A model from parts (file loading, tests). ring_models maps frame index -> radius model and
  /// must hold every frame flagged OLF; directions (frame, reference) -> direction model may miss
  /// pairs (an OLF without any reproduces by RingRule::Point). @throws InvalidInput if a flagged
  /// frame has no ring model, sizes disagree, a direction model names a frame that does not exist
  /// or itself, or the side rule needs votes that are missing
  /// `n_demonstrations` is how many the model was fitted on (0: unknown, which
  /// DirectionEstimate::ChanceCorrected cannot use).
  static RingTPGMM from_parts(RingTPGMMOptions options, TPGMM model, std::vector<bool> olf_flags,
                              std::map<int, RingModel> ring_models, std::vector<FrameDiagnostics> diagnostics = {},
                              SideVotes votes = {}, DirectionModels directions = {}, int n_demonstrations = 0);

  bool fitted() const { return model_.fitted(); }
  const RingTPGMMOptions& options() const { return options_; }
  const TPGMM& model() const { return model_; }
  const std::vector<bool>& olf_flags() const { return olf_; }
  const std::vector<FrameDiagnostics>& diagnostics() const { return diagnostics_; }
  /// The turns test's evidence per frame, from fit() with RingFrames::ThesisOrTurns; empty when it
  /// was not run (the other rule, too few or unequal demonstrations, not planar, from_parts, a file).
  const std::vector<TurnEvidence>& turns_evidence() const { return turns_; }
  const std::map<int, RingModel>& ring_models() const { return rings_; }
  const SideVotes& side_votes() const { return votes_; }
  const DirectionModels& direction_models() const { return directions_; }
  /// How many demonstrations the model was fitted on (0 if unknown: a file from before version 3).
  int n_demonstrations() const { return n_demonstrations_; }
  /// Changes the side rule of a fitted model (the votes are kept from fit()).
  void set_side_rule(SideRule rule);
  void set_of_point(OFPoint rule) { options_.of_point = rule; }
  void set_ring_rule(RingRule rule) { options_.ring_rule = rule; }
  /// @throws InvalidInput for ChanceCorrected on a fitted model that does not know its number of
  ///         demonstrations
  void set_direction_estimate(DirectionEstimate estimate);

  /// TP-GMR with rings (rings = false: the plain product, as TPGMM::reproduce).
  /// @param frames one per model frame, same order; @param t (T) query times, seconds
  Reproduction reproduce(const std::vector<Frame>& frames, const Eigen::RowVectorXd& t, bool rings = true) const;
  Reproduction reproduce(const std::vector<Frame>& frames) const { return reproduce(frames, model_.time_grid()); }

private:
  void prepare();
  void require_fitted(const char* what) const;

  RingTPGMMOptions options_;
  TPGMM model_;
  std::vector<bool> olf_;
  std::vector<FrameDiagnostics> diagnostics_;
  std::vector<TurnEvidence> turns_;
  std::map<int, RingModel> rings_;
  SideVotes votes_;
  DirectionModels directions_;
  int n_demonstrations_ = 0;
  std::vector<GMRConditioner> conditioners_;
  // GMR outputs on the training time grid, computed once: they depend on t only, not on the
  // frames, so reproducing a new scene on the default grid skips every regression.
  std::vector<Eigen::MatrixXd> grid_mus_, grid_covs_;
  std::map<int, std::pair<Eigen::RowVectorXd, Eigen::RowVectorXd>> grid_rings_;
  std::map<std::pair<int, int>, std::pair<Eigen::MatrixXd, Eigen::MatrixXd>> grid_directions_;
  std::map<int, std::vector<int>> reference_order_;  // per OLF: references, most concentrated first
};

/// The versioned JSON model: the core TP-GMM file (model_io.hpp) with a "rings" section.
constexpr const char* kRingSectionName = "genlfd-rings";
/// Version 2 added "ring_rule" and "direction_models"; version 1 files load with RingRule::Point.
/// Version 3 added "direction_estimate" and "n_demonstrations"; older files load with
/// DirectionEstimate::Demonstrated and 0. Version 4 added "ring_frames"; older files load with
/// RingFrames::Thesis (the rule that chose their flags).
constexpr int kRingSectionVersion = 4;
std::string ring_model_to_json(const RingTPGMM& model);
/// @throws ModelFormatError naming what is missing or invalid (a frame flagged OLF without a ring
///         model, negative or NaN radii, a newer version)
RingTPGMM ring_model_from_json(const std::string& text, const std::string& source = "model");
void save_ring_model(const RingTPGMM& model, const std::string& path);  ///< atomic
RingTPGMM load_ring_model(const std::string& path);

}  // namespace genlfd
