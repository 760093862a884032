#pragma once
/// @file smoothness.hpp
/// How smoothly the demonstrations move, learnt from them, and the one path that TP-GMR's
/// per-step Gaussians and that smoothness agree on.
///
/// GMR regresses every step on its own: step t's Gaussian knows nothing of step t - 1's. Where the
/// demonstrations agree that is harmless, but where they disagree (an orientation-less frame
/// approached from every side) the per-step mean creeps at a fraction of a millimetre a step and
/// leaves in another direction: a stop and a reversal that a robot would follow (docs/rings.md,
/// "Smoothness"). The demonstrations say how smoothly a teacher moves, so the reproduction asks
/// for the most probable path under both: GMR's Gaussians, and the demonstrations' accelerations.
///
/// Model (a discrete cubic smoothing spline): each recorded position coordinate is a smooth path
/// plus white noise, y_i = x_i + e_i, e_i ~ N(0, noise_sd^2); the path's acceleration is white, so
/// its second divided difference a_i = 2 / (h_{i-1} + h_i) ((x_{i+1} - x_i) / h_i - (x_i - x_{i-1})
/// / h_{i-1}) is N(0, rate / hbar_i), hbar_i = (h_{i-1} + h_i) / 2 (time steps h, seconds): the
/// variance of a white acceleration of intensity `rate` averaged over hbar_i. Both scales are fitted
/// to all demonstrations and coordinates together by restricted maximum likelihood (the likelihood
/// of the second differences, which do not depend on the unknown path's line), so nothing is set
/// by hand: on the synthetic two-frame tasks it recovers the generator's noise of 1.00 cm to
/// within 3% from five demonstrations.

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace genlfd {

struct Smoothness {
  double noise_sd = 0;           ///< metres: the demonstrations' white noise about their smooth path
  double acceleration_rate = 0;  ///< m^2 / s^3: intensity of the path's white acceleration
};

/// The smoothness of recorded paths (restricted maximum likelihood, see the file comment).
/// @param paths each (T_m, 1 + D): time (seconds, ascending), then D position coordinates (metres)
///        that share the noise and the rate; paths shorter than 3 samples carry no second
///        difference and are skipped, and so is a coordinate that never moves in a path (a
///        photo's z that was not recorded)
/// @returns none when nothing can be learnt: no second differences, every path a line in t, or
///          motion that cannot be told from noise (the rate at the bottom of the searched range,
///          10^-12 of the noise per step)
/// @throws InvalidInput for a non-finite value, times that do not ascend, or paths whose number of
///         columns differs or is below 2
std::optional<Smoothness> estimate_smoothness(const std::vector<Eigen::MatrixXd>& paths);

/// The most probable path under per-step Gaussians and a smoothness:
/// argmin_x sum_i (x_i - m_i)^T S_i^-1 (x_i - m_i) + sum_i hbar_i |a_i(x)|^2 / rate.
/// The Gaussians' own precision holds the path where they are tight (the ends, a grasp); where
/// they are wide the smoothness decides. A sparse banded solve, linear in T.
/// @param means (D x T) per-step means
/// @param covariances (D*D x T) per-step covariances, column-major blocks (GMR's layout)
/// @param t (T) ascending times, seconds
/// @returns (D x T); @p means itself when T < 3
/// @throws InvalidInput for mismatched sizes, a non-finite value, times that do not ascend or a rate
///         that is not positive
Eigen::MatrixXd smooth_path(const Eigen::Ref<const Eigen::MatrixXd>& means,
                            const Eigen::Ref<const Eigen::MatrixXd>& covariances,
                            const Eigen::Ref<const Eigen::VectorXd>& t, const Smoothness& smoothness);

}  // namespace genlfd
