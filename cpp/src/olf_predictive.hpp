#pragma once
// Held-out predictive densities of local positions across demonstrations, shared by the two
// held-out OLF criteria (olf_likelihood.cpp, olf_turns.cpp). Internal: not installed.
#include <Eigen/Core>

#include <vector>

namespace genlfd::detail {

/// Held-out log-likelihood of every demonstration m at every step t (M x T) under a bivariate
/// Student-t posterior predictive from the other M - 1 demonstrations at the same t
/// (normal-inverse-Wishart prior, nu0 = 4, prior mean covariance floor2 I).
Eigen::MatrixXd loo_oriented(const std::vector<Eigen::Matrix2Xd>& X, double floor2);

/// The ring's held-out log-likelihood (M x T): the radius by a 1-D Student-t from the others, the
/// angle uniform, so the planar density is f(r) / (2 pi r), r floored at sqrt(floor2).
Eigen::MatrixXd loo_ring(const std::vector<Eigen::Matrix2Xd>& X, double floor2);

/// Noise scale of local paths from a median absolute deviation of their second differences,
/// floored at 1e-3 of their RMS radius.
double noise_scale(const std::vector<Eigen::Matrix2Xd>& X);

/// a wrapped into [-pi, pi].
double wrap_angle(double a);

}  // namespace genlfd::detail
