// Fitting and assembling a RingTPGMM (GENLFD.md sections 5-6).
#include "genlfd/ring_tpgmm.hpp"

#include <algorithm>
#include <string>

#include "genlfd/errors.hpp"

namespace genlfd {

std::string to_string(SideRule r) {
  switch (r) {
    case SideRule::NearestPlain: return "nearest-plain";
    case SideRule::LowerIndex: return "lower-index";
    case SideRule::MajorityVote: return "majority-vote";
    case SideRule::NearestPrevious: return "nearest-previous";
  }
  return "nearest-plain";
}

SideRule side_rule_from_string(const std::string& s) {
  if (s == "nearest-plain") return SideRule::NearestPlain;
  if (s == "lower-index") return SideRule::LowerIndex;
  if (s == "majority-vote") return SideRule::MajorityVote;
  if (s == "nearest-previous") return SideRule::NearestPrevious;
  throw InvalidInput("side_rule must be 'nearest-plain', 'nearest-previous', 'lower-index' or 'majority-vote', got '" +
                     s + "'");
}

std::string to_string(OFPoint r) {
  return r == OFPoint::NearestMean ? "nearest-mean" : "nearest-previous";
}

OFPoint of_point_from_string(const std::string& s) {
  if (s == "nearest-mean") return OFPoint::NearestMean;
  if (s == "nearest-previous") return OFPoint::NearestPrevious;
  throw InvalidInput("of_point must be 'nearest-mean' or 'nearest-previous', got '" + s + "'");
}

std::string to_string(RingRule r) { return r == RingRule::Point ? "point" : "directed"; }

RingRule ring_rule_from_string(const std::string& s) {
  if (s == "point") return RingRule::Point;
  if (s == "directed") return RingRule::Directed;
  throw InvalidInput("ring_rule must be 'directed' or 'point', got '" + s + "'");
}

std::string to_string(RingFrames r) { return r == RingFrames::Thesis ? "thesis" : "thesis-or-turns"; }

RingFrames ring_frames_from_string(const std::string& s) {
  if (s == "thesis") return RingFrames::Thesis;
  if (s == "thesis-or-turns") return RingFrames::ThesisOrTurns;
  throw InvalidInput("ring_frames must be 'thesis-or-turns' or 'thesis', got '" + s + "'");
}

void RingTPGMMOptions::validate() const {
  tpgmm.validate();
  olf.validate();
  if (ring_components < 0)
    throw InvalidInput("ring_components must be >= 1 (or 0 for twice n_components), got " + std::to_string(ring_components));
}

RingTPGMM::RingTPGMM(RingTPGMMOptions options) : options_(std::move(options)) { options_.validate(); }

void RingTPGMM::require_fitted(const char* what) const {
  if (!fitted())
    throw NotFittedError(std::string("RingTPGMM.") + what + ": the model is not fitted yet; call fit() or load()");
}

namespace {

SideVotes training_votes(const std::vector<Demonstration>& demos, const DataLayout& layout) {
  SideVotes votes;
  if (layout.n_spatial() != 2) return votes;
  const int T = demos[0].n_steps();
  for (const Demonstration& d : demos)
    if (d.n_steps() != T) return votes;  // no common time index: the vote rule is unavailable
  const int P = demos[0].n_frames();
  const int ix = layout.spatial_indices()[0], iy = layout.spatial_indices()[1];
  for (int p = 0; p < P; ++p)
    for (int q = p + 1; q < P; ++q) {
      Eigen::VectorXi sum = Eigen::VectorXi::Zero(T);
      for (const Demonstration& d : demos) {
        const Eigen::Vector2d bp = d.frames[p].b().head<2>(), bq = d.frames[q].b().head<2>();
        const Eigen::Vector2d u = bq - bp;
        for (int t = 0; t < T; ++t) {
          const Eigen::Vector2d w(d.path(ix, t) - bp.x(), d.path(iy, t) - bp.y());
          const double c = u.x() * w.y() - u.y() * w.x();
          sum(t) += (c > 0) - (c < 0);
        }
      }
      votes[{p, q}] = sum.unaryExpr([](int s) { return (s > 0) - (s < 0); });
    }
  return votes;
}

// True when frames p and q are apart in every demonstration (a direction between them exists).
bool origins_apart(const std::vector<Demonstration>& demos, int p, int q) {
  for (const Demonstration& d : demos)
    if (!((d.frames[q].b().head<2>() - d.frames[p].b().head<2>()).norm() >= kDirectionMinDistance)) return false;
  return true;
}

// The turns test's evidence, when it can be run on these demonstrations (RingFrames::ThesisOrTurns).
std::vector<TurnEvidence> turns_test(const std::vector<Demonstration>& demos, const DataLayout& layout) {
  if (demos.size() < 3 || layout.n_spatial() != 2) return {};
  for (const Demonstration& d : demos)
    if (d.n_steps() != demos[0].n_steps()) return {};
  return identify_olf_turns(layout, demos);
}

}  // namespace

RingTPGMM& RingTPGMM::fit(const std::vector<Demonstration>& demos, const DataLayout& layout,
                          const std::map<int, bool>& overrides) {
  options_.validate();
  validate_demonstrations(demos, layout, 2, options_.tpgmm.smoothing || options_.classify_smoothing);
  const int P = demos[0].n_frames();
  // Check the overrides before the expensive part, so a typo fails fast.
  genlfd::olf_flags(std::vector<FrameDiagnostics>(P), overrides);

  TPGMM model(options_.tpgmm);
  model.fit(demos, layout);
  TPGMMOptions co = options_.tpgmm;
  co.smoothing = options_.classify_smoothing;
  TPGMM classifier = model;
  if (co.smoothing != options_.tpgmm.smoothing) {
    classifier = TPGMM(co);
    classifier.fit(demos, layout);
  }
  std::vector<int> lengths;
  for (const Demonstration& d : demos) lengths.push_back(d.n_steps());
  std::vector<FrameDiagnostics> diag =
      identify_olf(classifier, classifier.responsibilities(demos), lengths, options_.olf);
  std::vector<bool> flags = genlfd::olf_flags(diag, overrides);
  std::vector<TurnEvidence> turns;
  if (options_.ring_frames == RingFrames::ThesisOrTurns) turns = turns_test(demos, layout);
  for (int p = 0; p < static_cast<int>(turns.size()); ++p)
    if (!overrides.count(p) && turns[p].gain < 0.0) flags[p] = true;

  // A radius model for every planar frame, so a flag can be overridden without refitting.
  std::map<int, RingModel> rings;
  TPGMMOptions ro = options_.tpgmm;
  ro.n_components = options_.radius_components();
  if (layout.n_spatial() == 2)
    for (int p = 0; p < P; ++p) rings.emplace(p, RingModel::fit(demos, layout, p, ro));
  // A direction model for every frame flagged OLF towards every other frame apart from it. Not
  // for every frame (unlike the radius models): each costs P - 1 fits, so with P = 25 frames
  // that would be 600; a flag turned on later without refitting reproduces by the point rule.
  DirectionModels directions;
  if (layout.n_spatial() == 2)
    for (int p = 0; p < P; ++p)
      for (int q = 0; q < P; ++q)
        if (flags[p] && q != p && origins_apart(demos, p, q))
          directions.emplace(std::make_pair(p, q), DirectionModel::fit(demos, layout, p, q, ro));

  model_ = std::move(model);
  olf_ = std::move(flags);
  diagnostics_ = std::move(diag);
  turns_ = std::move(turns);
  rings_ = std::move(rings);
  directions_ = std::move(directions);
  n_demonstrations_ = static_cast<int>(demos.size());
  votes_ = training_votes(demos, layout);
  prepare();
  return *this;
}

RingTPGMM RingTPGMM::from_parts(RingTPGMMOptions options, TPGMM model, std::vector<bool> olf_flags,
                                std::map<int, RingModel> ring_models, std::vector<FrameDiagnostics> diagnostics,
                                SideVotes votes, DirectionModels directions, int n_demonstrations) {
  RingTPGMM out(std::move(options));
  if (!model.fitted()) throw InvalidInput("RingTPGMM: the TP-GMM part is not fitted");
  const int P = model.n_frames();
  if (static_cast<int>(olf_flags.size()) != P)
    throw InvalidInput("RingTPGMM: " + std::to_string(olf_flags.size()) + " OLF flags for a model with " +
                       std::to_string(P) + " frames");
  for (int p = 0; p < P; ++p) {
    if (!olf_flags[p]) continue;
    if (model.layout().n_spatial() != 2)
      throw InvalidInput("RingTPGMM: frame " + std::to_string(p) + " is flagged OLF but the layout is not planar");
    auto it = ring_models.find(p);
    if (it == ring_models.end() || !it->second.fitted())
      throw InvalidInput("RingTPGMM: frame " + std::to_string(p) + " is flagged OLF but has no ring model");
  }
  for (const auto& [p, r] : ring_models)
    if (p < 0 || p >= P) throw InvalidInput("RingTPGMM: a ring model names frame " + std::to_string(p) + ", which does not exist");
  if (!diagnostics.empty() && static_cast<int>(diagnostics.size()) != P)
    throw InvalidInput("RingTPGMM: diagnostics for " + std::to_string(diagnostics.size()) + " frames, model has " +
                       std::to_string(P));
  for (const auto& [pq, v] : votes)
    if (pq.first < 0 || pq.second >= P || pq.first >= pq.second || v.size() != model.time_grid().size())
      throw InvalidInput("RingTPGMM: side votes must be for frame pairs p < q of the model, one per training time");
  for (const auto& [pq, d] : directions) {
    if (pq.first < 0 || pq.first >= P || pq.second < 0 || pq.second >= P || pq.first == pq.second)
      throw InvalidInput("RingTPGMM: a direction model names frames (" + std::to_string(pq.first) + ", " +
                         std::to_string(pq.second) + "); both must exist and differ");
    if (!d.fitted()) throw InvalidInput("RingTPGMM: the direction model of frames (" + std::to_string(pq.first) + ", " +
                                        std::to_string(pq.second) + ") is empty");
    if (model.layout().n_spatial() != 2)
      throw InvalidInput("RingTPGMM: direction models need a planar layout");
  }
  if (n_demonstrations < 0)
    throw InvalidInput("RingTPGMM: n_demonstrations must be >= 0 (0 if unknown), got " + std::to_string(n_demonstrations));
  out.model_ = std::move(model);
  out.n_demonstrations_ = n_demonstrations;
  out.set_direction_estimate(out.options_.direction_estimate);
  out.olf_ = std::move(olf_flags);
  out.directions_ = std::move(directions);
  out.rings_ = std::move(ring_models);
  out.diagnostics_ = std::move(diagnostics);
  out.votes_ = std::move(votes);
  out.set_side_rule(out.options_.side_rule);
  out.prepare();
  return out;
}

void RingTPGMM::set_side_rule(SideRule rule) {
  if (rule == SideRule::MajorityVote && fitted()) {
    const int P = model_.n_frames();
    for (int p = 0; p < P; ++p)
      for (int q = p + 1; q < P; ++q)
        if (olf_[p] && olf_[q] && !votes_.count({p, q}))
          throw InvalidInput("RingTPGMM: the majority-vote side rule needs the training votes of frames " +
                             std::to_string(p) + " and " + std::to_string(q) +
                             " (fit on equal-length demonstrations)");
  }
  options_.side_rule = rule;
}

void RingTPGMM::set_direction_estimate(DirectionEstimate estimate) {
  if (estimate == DirectionEstimate::ChanceCorrected && fitted() && n_demonstrations_ < 2)
    throw InvalidInput("RingTPGMM: the chance-corrected direction needs the number of training demonstrations (>= 2), "
                       "which this model does not record (" + std::to_string(n_demonstrations_) +
                       "); refit it, or keep direction_estimate 'demonstrated'");
  options_.direction_estimate = estimate;
}

void RingTPGMM::prepare() {
  conditioners_.clear();
  grid_mus_.assign(model_.n_frames(), Eigen::MatrixXd());
  grid_covs_.assign(model_.n_frames(), Eigen::MatrixXd());
  grid_rings_.clear();
  const Eigen::RowVectorXd& grid = model_.time_grid();
  for (int p = 0; p < model_.n_frames(); ++p) {
    conditioners_.emplace_back(model_.frame_gmm(p), model_.layout().time_index());
    conditioners_.back().predict(grid, grid_mus_[p], grid_covs_[p]);
  }
  for (const auto& [p, ring] : rings_) {
    auto& [mu, var] = grid_rings_[p];
    ring.predict(grid, mu, var);
  }
  grid_directions_.clear();
  reference_order_.clear();
  std::map<int, std::vector<std::pair<double, int>>> order;
  for (const auto& [pq, d] : directions_) {
    auto& [mu, cov] = grid_directions_[pq];
    d.predict(grid, mu, cov);
    // Concentration: the mean length of the regressed direction over the training grid (1: every
    // demonstration keeps the same angle to that frame; near 0: no relation). Frames unrelated to
    // where the path is round the OLF (distractors, far objects) have broad direction models;
    // averaging them with the relevant one in precision widened it and lost to the point rule on
    // cubeinbox3 with every lead frame (docs/rings.md), so one reference is used.
    const double conc = mu.bottomRows<2>().colwise().norm().array().min(1.0).mean();
    order[pq.first].emplace_back(-conc, pq.second);  // ascending: most concentrated, then lower index
  }
  for (auto& [p, refs] : order) {
    std::sort(refs.begin(), refs.end());
    for (const auto& r : refs) reference_order_[p].push_back(r.second);
  }
}

}  // namespace genlfd
