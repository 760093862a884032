#pragma once
/// @file ring_direction.hpp
/// Where on its ring the path is: the direction model of an orientation-less frame relative to
/// another frame (issue 9 item 3; docs/rings.md "Directed rings").
///
/// A ring (ring_model.hpp) knows only the distance r(t) to the OLF p, so a reproduction that
/// takes its direction from intersections alone can jump round the ring or run out and back
/// along a ray. The direction of the path point seen from p, measured in the basis
/// (u, u_perp), u = (b_q - b_p) / |b_q - b_p| the unit vector towards another frame q, does not
/// depend on how the scene is rotated or on the OLF's own (meaningless) axes. The model is a
/// K-component GMM on (t, r, c, s): r the local radius as in RingModel, (c, s) the unit direction
/// of xi - b_p in that basis. GMR over t gives mu_r, sigma_r^2, the mean direction e = E[(c, s)]
/// (its length is the concentration: 1 when every demonstration passes the same way, near 0 when
/// they come from all sides) and its covariance S_e.
///
/// At time t this is one Gaussian in world x-y: with x - b_p = s r B e, B = [u u_perp], and r
/// taken independent of e (the moments of a product),
///   mean = b_p + s mu_r B e,   cov = s^2 B ((sigma_r^2 + mu_r^2) S_e + sigma_r^2 e e^T) B^T.
/// Where the demonstrations agree on the side the Gaussian sits on the ring at that angle;
/// where they come from all sides it is centred nearer the frame with a spread of the ring's
/// size; at the frame (mu_r -> 0) it shrinks to sigma_r, which is what makes the path arrive.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "genlfd/demonstration.hpp"
#include "genlfd/gmm.hpp"
#include "genlfd/gmr.hpp"
#include "genlfd/layout.hpp"
#include "genlfd/tpgmm.hpp"

namespace genlfd {

/// Below this world distance between two frame origins there is no direction towards the
/// other frame: the pair is skipped (at fit time if any demonstration has it, at reproduction
/// time per scene).
inline constexpr double kDirectionMinDistance = 1e-9;

/// One step of a direction model, in the frame's local units: (r, c, s) mean and covariance.
struct DirectionStep {
  double radius = 0.0;                                   ///< mu_r, clipped at 0
  double radius_var = 0.0;                               ///< sigma_r^2, clipped at 0
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();   ///< E[(c, s)], length clipped at 1
  Eigen::Matrix2d direction_cov = Eigen::Matrix2d::Zero();  ///< covariance of (c, s)
};

/// The world x-y Gaussian of one directed ring (see the file comment).
/// @param origin b_p, @param towards b_q (world), @param scale s = sqrt(|det A_p|)
/// @throws InvalidInput if the origins are closer than kDirectionMinDistance or inputs are not finite
void directed_gaussian(const DirectionStep& step, const Eigen::Vector2d& origin, const Eigen::Vector2d& towards,
                       double scale, Eigen::Vector2d& mean, Eigen::Matrix2d& cov);

/// How a directed ring takes the direction a new demonstration will leave in from the training
/// ones (docs/rings.md "Chance agreement").
enum class DirectionEstimate {
  /// The regressed mean direction e of the training demonstrations, at face value.
  Demonstrated,
  /// Its posterior mean allowing that the teachers have no preferred side: e shortened to
  /// chance_corrected_length(|e|, M), the second moment E[(c, s)(c, s)^T] = S_e + e e^T kept, so
  /// the spread widens as e shrinks. Five demonstrations leaving towards random sides agree by
  /// chance (|e| about 1/sqrt(5)), and a path that follows that agreement runs out and back; a
  /// direction they all share (|e| near 1) is kept.
  ChanceCorrected,
};
std::string to_string(DirectionEstimate e);  ///< "demonstrated" | "chance-corrected"
DirectionEstimate direction_estimate_from_string(const std::string& s);  ///< @throws InvalidInput

/// The length of the chance-corrected mean direction (DirectionEstimate::ChanceCorrected) given
/// the length R of the mean of M unit directions. Model: the directions are von Mises draws with
/// mean resultant length rho = I1(kappa) / I0(kappa); prior 1/2 on "no preferred side" (rho = 0)
/// and 1/2 on rho uniform in [0, 1]. The result is |E[rho mu | data]|, the posterior mean of the
/// population's mean direction vector, which is what a new demonstration's direction averages
/// to: P(rho > 0 | R) E[rho A(kappa M R) | R, rho > 0], A = I1 / I0. It is 0 at R = 0, 1 at
/// R = 1, increasing, and at most R. Tabulated once per M (257 points, linear in between).
/// @throws InvalidInput if M < 2 or R is not in [0, 1]
double chance_corrected_length(double mean_length, int n_demonstrations);

/// `step` with its direction chance-corrected for M training demonstrations (see
/// DirectionEstimate::ChanceCorrected). @throws InvalidInput if M < 2
DirectionStep chance_corrected(const DirectionStep& step, int n_demonstrations);

class DirectionModel {
public:
  DirectionModel() = default;
  /// From parameters: a GMM on (t, r, c, s) (4 dimensions).
  /// @throws InvalidInput if the mixture is invalid or a component's mean radius is negative or NaN
  explicit DirectionModel(GMM gmm);

  /// Fits the model of OLF `frame` relative to frame `reference` by EM (the options' K, init,
  /// regularisation and smoothing). @throws InvalidInput for bad indices, a non-planar layout, or
  /// a demonstration in which the two origins coincide
  static DirectionModel fit(const std::vector<Demonstration>& demos, const DataLayout& layout, int frame,
                            int reference, const TPGMMOptions& options);

  /// The (t, r, c, s) data of the demonstrations (4 x N, demonstration-major). A point at the
  /// frame's origin has no direction: it gets (c, s) = (0, 0), the mean of a uniform direction.
  static Eigen::Matrix4Xd direction_data(const std::vector<Demonstration>& demos, const DataLayout& layout, int frame,
                                         int reference);

  bool fitted() const { return gmm_.priors.size() > 0; }
  const GMM& gmm() const { return gmm_; }

  /// GMR at every query time: (3 x T) means (r, c, s) and (9 x T) covariances, raw.
  void predict(const Eigen::Ref<const Eigen::RowVectorXd>& t, Eigen::MatrixXd& means, Eigen::MatrixXd& covs) const;
  /// Column `i` of predict()'s output as a clipped step.
  static DirectionStep step(const Eigen::MatrixXd& means, const Eigen::MatrixXd& covs, Eigen::Index i);

private:
  GMM gmm_;
  GMRConditioner conditioner_;
};

}  // namespace genlfd
