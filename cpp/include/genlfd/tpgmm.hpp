#pragma once
/// @file tpgmm.hpp
/// Task-parametrised GMM (GENLFD.md section 3) and its reproduction by TP-GMR (section 4).
///
/// Parameter storage: frame p's GMM is a column block of two matrices, so a frame is a GMMView
/// without copies and the memory order equals numpy's (P, K, D) / (P, K, D, D) C order:
///   means        (D x K*P),   component k of frame p is column p*K + k
///   covariances  (D x D*K*P), its covariance is columns (p*K + k)*D .. + D - 1
///
/// A TPGMM reuses scratch buffers in reproduce(): use one model object from one thread at a time
/// (copies are cheap and independent).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "genlfd/demonstration.hpp"
#include "genlfd/frame.hpp"
#include "genlfd/gmm.hpp"
#include "genlfd/gmr.hpp"
#include "genlfd/layout.hpp"

namespace genlfd {

namespace detail {
struct EMParams;
class EMEngine;
}

enum class InitMethod { TimeBins, KMeans };
enum class ReproductionOrder { GmrThenProduct, ProductThenGmr };

std::string to_string(InitMethod m);           ///< "time" | "kmeans"
std::string to_string(ReproductionOrder o);    ///< "gmr-then-product" | "product-then-gmr"
InitMethod init_method_from_string(const std::string& s);           ///< @throws InvalidInput
ReproductionOrder reproduction_order_from_string(const std::string& s);  ///< @throws InvalidInput

/// Hyper-parameters, defaults of GENLFD.md section 3. Smoothing is off by default because the
/// smoothed fit is good for classifying frames and bad for reproducing paths.
struct TPGMMOptions {
  int n_components = 4;
  double reg = 1e-8;            ///< lambda added to every covariance diagonal after the M-step
  double tol = 1e-5;            ///< stop when |delta mean per-point log-likelihood| < tol
  int min_iter = 5;
  int max_iter = 100;
  InitMethod init = InitMethod::TimeBins;
  bool smoothing = false;       ///< demonstration-aware smoothing of the E-step likelihoods
  int smoothing_window = 3;     ///< S: kernel half-width in time steps
  double smoothing_weight = 0.5;  ///< omega in [0, 1]
  ReproductionOrder order = ReproductionOrder::GmrThenProduct;
  std::uint64_t random_state = 0;  ///< seeds the k-means initialisation

  /// @throws InvalidInput naming the first out-of-range option
  void validate() const;
};

/// Parameters EM started from and how it went.
struct FitInfo {
  int n_iter = 0;        ///< number of M-steps run
  bool converged = false;
  /// Mean per-point log-likelihood (unsmoothed) of the parameters each E-step saw: entry i is
  /// the model before M-step i+1 (entry 0: the initial parameters).
  std::vector<double> log_likelihood_history;
  Eigen::VectorXd initial_priors;
  Eigen::MatrixXd initial_means;        ///< same layout as TPGMM::means()
  Eigen::MatrixXd initial_covariances;  ///< same layout as TPGMM::covariances()
};

/// TP-GMR output: O = D - 1 outputs in DataLayout::output_names() order, world coordinates.
struct Reproduction {
  Eigen::MatrixXd means;        ///< (O x T)
  Eigen::MatrixXd covariances;  ///< (O*O x T), column t = (O x O) covariance, column-major
};

class TPGMM {
public:
  explicit TPGMM(TPGMMOptions options = {});

  /// A model from given parameters (tests, hand-made models, file loading).
  /// @throws InvalidInput on inconsistent sizes, bad priors or non-SPD covariances
  static TPGMM from_parameters(const DataLayout& layout, const TPGMMOptions& options,
                               int n_frames, Eigen::VectorXd priors, Eigen::MatrixXd means,
                               Eigen::MatrixXd covariances, Eigen::RowVectorXd time_grid,
                               FitInfo info = {});

  /// EM on the demonstrations. Initialises from options().init unless `initial` is given
  /// (priors, means, covariances in the storage layout).
  /// @throws InvalidInput on bad demonstrations (fewer than 2, mismatched dims or frame counts,
  ///         NaN, unequal lengths with smoothing, more components than the data support);
  ///         NumericalError if a covariance stops being positive definite
  TPGMM& fit(const std::vector<Demonstration>& demos, const DataLayout& layout);
  TPGMM& fit_from(const std::vector<Demonstration>& demos, const DataLayout& layout,
                  const Eigen::VectorXd& priors, const Eigen::MatrixXd& means,
                  const Eigen::MatrixXd& covariances);

  bool fitted() const { return fitted_; }
  const TPGMMOptions& options() const { return options_; }
  void set_options(const TPGMMOptions& o);
  const DataLayout& layout() const;
  int n_frames() const { return n_frames_; }
  int n_components() const { return options_.n_components; }
  int n_dims() const { return layout_.n_dims(); }
  const Eigen::VectorXd& priors() const { return priors_; }
  const Eigen::MatrixXd& means() const { return means_; }
  const Eigen::MatrixXd& covariances() const { return covs_; }
  /// Frame p's GMM (local coordinates). @throws InvalidInput if p is out of range
  GMMView frame_gmm(int p) const;
  const FitInfo& fit_info() const { return info_; }
  /// Time values of the first training demonstration: the default reproduction grid.
  const Eigen::RowVectorXd& time_grid() const { return time_grid_; }

  /// Per-point responsibilities (N x K, N in demonstration-major order). smoothing: -1 uses
  /// options().smoothing, 0 off, 1 on.
  Eigen::MatrixXd responsibilities(const std::vector<Demonstration>& demos,
                                   int smoothing = -1) const;
  /// Mean per-point log-likelihood (unsmoothed).
  double score(const std::vector<Demonstration>& demos) const;

  /// TP-GMR for new frames (one per model frame, same order as in training).
  /// @param t (T) query times, seconds
  Reproduction reproduce(const std::vector<Frame>& frames, const Eigen::RowVectorXd& t,
                         ReproductionOrder order) const;
  Reproduction reproduce(const std::vector<Frame>& frames, const Eigen::RowVectorXd& t) const {
    return reproduce(frames, t, options_.order);
  }
  /// TP-GMR with the outputs fused in blocks: output i (output_names() order) belongs to block
  /// @p blocks[i], and every frame's world covariance between outputs of different blocks is
  /// dropped before the product, so how the frames settle one block does not move another (the
  /// task model's gripper yaw: genlfd/task_model.hpp). Empty: one block, as above.
  /// @throws InvalidInput when @p blocks is neither empty nor one entry per output, or splits the
  ///         outputs in the product-then-GMR order (a component so split need not be positive
  ///         definite)
  Reproduction reproduce(const std::vector<Frame>& frames, const Eigen::RowVectorXd& t, ReproductionOrder order,
                         const std::vector<int>& blocks) const;

private:
  void require_fitted(const char* what) const;
  void prepare_conditioners();
  void check_demos(const std::vector<Demonstration>& demos, int min_count, bool smoothing) const;
  void run_em(const std::vector<Demonstration>& demos, detail::EMEngine& em, detail::EMParams prm);

  TPGMMOptions options_;
  DataLayout layout_ = DataLayout::planar();
  bool fitted_ = false;
  int n_frames_ = 0;
  Eigen::VectorXd priors_;
  Eigen::MatrixXd means_, covs_;
  Eigen::RowVectorXd time_grid_;
  FitInfo info_;
  std::vector<GMRConditioner> conditioners_;  // one per frame, for the default order
};

}  // namespace genlfd
