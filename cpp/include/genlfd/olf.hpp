#pragma once
/// @file olf.hpp
/// Identifying orientation-less frames (GENLFD.md section 5, thesis 4.2.1).
///
/// Frame p is oriented (OF) if at least one of its components, on the x-y block of its local
/// covariance, (1) models points from every demonstration, (2) is narrow and (3) stretches along
/// the path; otherwise it is orientation-less (OLF). Frames with other than two spatial dimensions
/// are always OF (3-D rings are not defined).

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

#include "genlfd/demonstration.hpp"
#include "genlfd/tpgmm.hpp"

namespace genlfd {

struct OLFOptions {
  double eigen_ratio = 10.0;  ///< criterion 2: e_1 / e_2 must exceed this
  double angle = 0.1;         ///< criterion 3: |angle(v_1, C_t)| within this of 0 or pi, radians
  double coverage = 0.5;      ///< criterion 1: each demo holds >= coverage * (total weight / M)

  /// @throws InvalidInput naming the first out-of-range threshold
  void validate() const;
};

/// Why one component of one frame did or did not make the frame oriented.
struct ComponentDiagnostics {
  double eigen_ratio = 0.0;  ///< e_1 / e_2 of the x-y block (inf if e_2 <= 0)
  /// Angle between v_1 and C_t = (C_xt, C_yt), folded into [0, pi/2] radians; NaN when C_t = 0.
  double angle = 0.0;
  bool covers_all = false;   ///< criterion 1
  bool narrow = false;       ///< criterion 2
  bool aligned = false;      ///< criterion 3 (false for a zero C_t)
  bool oriented() const { return covers_all && narrow && aligned; }
};

struct FrameDiagnostics {
  bool olf = true;  ///< the identifier's verdict (before any user override)
  std::vector<ComponentDiagnostics> components;
};

/// Runs the three criteria on a fitted model.
/// @param model fitted TP-GMM (the classifying fit)
/// @param responsibilities (N x K) shared responsibilities of the training points,
///        demonstration-major, as TPGMM::responsibilities returns them
/// @param demo_lengths the number of points of each demonstration (sums to N)
/// @throws InvalidInput on inconsistent sizes, NotFittedError for an unfitted model
std::vector<FrameDiagnostics> identify_olf(const TPGMM& model, const Eigen::MatrixXd& responsibilities,
                                           const std::vector<int>& demo_lengths, const OLFOptions& options = {});

/// Per-frame flags (true = OLF) from the diagnostics, with user overrides applied.
/// @param overrides frame index -> flag; @throws InvalidInput if an index names no frame
std::vector<bool> olf_flags(const std::vector<FrameDiagnostics>& diagnostics,
                            const std::map<int, bool>& overrides = {});

/// Which OLF criterion classifies.
enum class OLFCriterion {
  Thesis,      ///< the three component criteria of GENLFD.md section 5 (identify_olf)
  Likelihood,  ///< held-out likelihood on the fit's windows where the frame is in charge (identify_olf_likelihood)
  Turns,       ///< held-out test of whether the local positions turn with the frame (identify_olf_turns)
};
std::string to_string(OLFCriterion c);                      ///< "thesis" | "likelihood" | "turns"
OLFCriterion olf_criterion_from_string(const std::string& s);  ///< @throws InvalidInput

/// The held-out likelihood criterion's evidence for one frame.
struct FrameEvidence {
  bool olf = true;       ///< the verdict
  bool rotates = false;  ///< the frame's rotation differs between demonstrations (else the
                         ///< orientation-removed model is the local one and is not compared)
  double noise = 0.0;    ///< the noise scale used as the covariance floor, local units (metres)
  /// Per window k (a component of the classifying fit, or a dyadic time window): G_k, the
  /// held-out log-likelihood gain of the oriented model over the best orientation-free one on the
  /// window (nats), and the share of that window the frame is in charge of (0-1).
  std::vector<double> gain, share;
  double threshold = 0.0;  ///< log(number of windows): G_k must exceed it
};

/// Orientation-less frames by held-out likelihood across demonstrations (issue 9; an
/// alternative to the thesis's criteria). For frame p, at every time step t and for every
/// demonstration m held out in turn, the other demonstrations' positions at the same t predict
/// m's (Student-t posterior predictive of a Gaussian, normal-inverse-Wishart prior whose mean
/// covariance is noise^2 I, noise from the second differences of the local paths) under three
/// models: (a) **oriented**, the local positions A_m^-1 (x - b_m); (b) **orientation removed**,
/// (x - b_m) / s_m in world axes (s_m = sqrt|det A_m|), compared only if the frame's rotation
/// varies between demonstrations; (c) **ring**, the radius |local| predicted the same way (1-D)
/// with a uniform angle. Summing over m gives L_a(t), L_b(t), L_c(t) and the gain
/// g_p(t) = L_a - max(L_b, L_c). A frame is *in charge* of t by a softmax over frames of its best
/// model's L (w_p(t)); the classifying fit's mean responsibilities gbar_k(t) cut the path into
/// component windows (or, with `windows` = n > 0, dyadic time windows: the whole path, its
/// halves, quarters, ... down to n equal parts). Frame p is an OF iff some window k with share
/// sum_t gbar_k w_p / sum_t gbar_k >= 1/2 (the frame holds most of the window) has
/// G_k = sum_t gbar_k(t) w_p(t) g_p(t) > log(number of windows): somewhere the frame is in charge
/// of, its orientation predicts held-out demonstrations better than ignoring it, by more than the
/// number of windows tried can give by chance (a likelihood ratio above N_windows, a Bonferroni
/// bound). Else OLF. Frames with other than two spatial dimensions are OF (as identify_olf).
/// @param demos training demonstrations, all with the same number of steps T, M >= 2
/// @param responsibilities (M T x K) of the classifying fit, demonstration-major (used for the
///        windows only when windows == 0)
/// @param windows 0: the fit's components; else a power of 2 <= T
/// @throws InvalidInput (fewer than 2 demonstrations, unequal lengths, sizes, bad windows),
///         NotFittedError
std::vector<FrameEvidence> identify_olf_likelihood(const TPGMM& model, const std::vector<Demonstration>& demos,
                                                   const Eigen::MatrixXd& responsibilities, int windows = 0);

/// The turns criterion's evidence for one frame.
struct TurnEvidence {
  bool olf = true;     ///< the verdict: gain <= 0
  double gain = 0.0;   ///< G, the sum of demo_gain (nats)
  double noise = 0.0;  ///< the noise scale used as the covariance floor, local units (metres)
  /// The orientation-free models compared, in order: "ring", "world" (only if the frame turns in
  /// the world), "toward <q>" for each other frame q whose direction does not turn with p.
  std::vector<std::string> alternatives;
  /// Per held-out demonstration m: the steps [region_start, region_end) the other demonstrations
  /// say the frame's axes explain best (empty when they say nowhere), and the held-out gain there.
  std::vector<int> region_start, region_end;
  std::vector<double> demo_gain;
};

/// Orientation-less frames by a held-out test of whether the local positions turn with the frame
/// (issue 9). No fit is used. An OLF is a frame whose rotation tells nothing about the path that
/// its position and the other frames' positions do not; so for frame p, at every step t, the
/// local positions A_m^-1 (x - b_m) (**oriented**) compete with models that know p's position but
/// not its rotation: the **ring** (radius only, angle uniform), **world** axes (x - b_m) / s_m, and
/// for every other frame q the axes **toward q** (x axis from b_p to b_q). Each is a Student-t
/// posterior predictive of a held-out demonstration from the others at the same t (the
/// predictives of identify_olf_likelihood). The test is honest: for every demonstration m held
/// out in turn, the other M - 1 alone (a leave-one-out among themselves) decide, per step, which
/// orientation-free model is best and where the oriented one beats it: of the runs of consecutive
/// steps where it does, the one with the largest summed gain ("where the frame's orientation
/// matters", a slit). Demonstration m then scores the oriented model against the chosen
/// orientation-free one on that run, so the choice of steps and models costs held-out likelihood
/// when it was chance. Frame p is an OF iff the summed held-out gain G > 0: where the other
/// demonstrations say the frame's axes carry the path, they predict the held-out demonstrations
/// better. A model that equals the oriented one up to a fixed rotation in every demonstration (a
/// frame that never turns, for world axes) is the same model and is not compared. Frames with
/// other than two spatial dimensions are OF.
/// @param demos training demonstrations, all with the same number of steps, M >= 3 (the inner
///        leave-one-out needs two)
/// @throws InvalidInput (fewer than 3 demonstrations, unequal lengths or frame counts)
std::vector<TurnEvidence> identify_olf_turns(const DataLayout& layout, const std::vector<Demonstration>& demos);

}  // namespace genlfd
