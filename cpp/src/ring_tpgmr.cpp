// TP-GMR with rings (GENLFD.md section 7): per time step, plain product -> hint, every OLF ring
// -> one Gaussian, product again.
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <map>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/ring_tpgmm.hpp"

namespace genlfd {
namespace {

// One direction model of an OLF at the query times: the reference frame and the GMR outputs.
struct DirectionInput {
  int reference = 0;
  const Eigen::MatrixXd* means = nullptr;  // (3 x T) r, c, s
  const Eigen::MatrixXd* covs = nullptr;   // (9 x T)
};

struct StepInputs {
  int P = 0, O = 0, ox = 0, oy = 0;
  const std::vector<Eigen::MatrixXd>* mus;   // per frame (O x T) local GMR means
  const std::vector<Eigen::MatrixXd>* covs;  // per frame (O*O x T) local GMR covariances
  const std::vector<Eigen::MatrixXd>* As;    // per frame (O x O) lifted frame matrix
  const std::vector<Eigen::VectorXd>* bs;    // per frame (O) lifted origin
  std::vector<char> olf;                     // ring applied to this frame
  std::vector<Eigen::RowVectorXd> ring_mu, ring_var;  // world radius and variance per frame (OLF only)
  SideRule rule = SideRule::NearestPlain;
  OFPoint of_point = OFPoint::NearestMean;
  const SideVotes* votes = nullptr;
  std::vector<int> grid_index;  // nearest training time index of each query (majority vote)
  RingRule ring_rule = RingRule::Point;
  std::vector<std::vector<DirectionInput>> directions;  // per frame (OLF only, RingRule::Directed)
  std::vector<double> scale;                            // per frame: sqrt(|det A_xy|)
  int chance_correction = 0;  // M for DirectionEstimate::ChanceCorrected, 0 for Demonstrated
};

// The directed ring of OLF p at step t (RingRule::Directed): the Gaussian of its first direction
// model (most concentrated reference first) whose reference frame is apart from p in this scene.
// False when none is.
bool directed_ring(const StepInputs& in, int p, Eigen::Index t, const Eigen::Vector2d& bp,
                   const std::vector<Eigen::Vector2d>& origins, Eigen::Matrix2d& precision, Eigen::Vector2d& info) {
  Eigen::Vector2d mean;
  Eigen::Matrix2d cov;
  for (const DirectionInput& d : in.directions[p]) {
    const Eigen::Vector2d& bq = origins[d.reference];
    if (!((bq - bp).norm() >= kDirectionMinDistance)) continue;  // no direction between them in this scene
    DirectionStep step = DirectionModel::step(*d.means, *d.covs, t);
    if (in.chance_correction > 0) step = chance_corrected(step, in.chance_correction);
    directed_gaussian(step, bp, bq, in.scale[p], mean, cov);
    cov.diagonal().array() += kDirectedCovarianceFloor;
    precision = cov.inverse();  // 2 x 2 SPD (floored): the closed form is exact enough
    info = precision * mean;
    return true;
  }
  return false;
}

int side_for(const StepInputs& in, int p, int q, Eigen::Index t) {
  if (in.rule == SideRule::LowerIndex) return p < q ? +1 : -1;
  if (in.rule == SideRule::MajorityVote) {
    auto it = in.votes->find({std::min(p, q), std::max(p, q)});
    if (it == in.votes->end()) return 0;
    const int v = it->second(in.grid_index[t]);
    return p < q ? v : -v;  // the vote is antisymmetric in (p, q)
  }
  return 0;
}

template <int O>
void ring_steps(const StepInputs& in, bool rings, Reproduction& out) {
  using Mat = Eigen::Matrix<double, O, O>;
  using Vec = Eigen::Matrix<double, O, 1>;
  const int P = in.P, o = in.O;
  const Eigen::Index T = (*in.mus)[0].cols();
  std::vector<Mat> A(P), prec(P), world(P);
  std::vector<Vec> b(P), m(P);
  for (int p = 0; p < P; ++p) {
    A[p] = (*in.As)[p];
    b[p] = (*in.bs)[p];
  }
  bool any_olf = false;
  for (int p = 0; p < P; ++p) any_olf = any_olf || in.olf[p];
  rings = rings && any_olf;
  const Mat I = Mat::Identity(o, o);
  Eigen::LLT<Mat> llt(o);
  Mat lam(o, o), S(o, o), sig(o, o);
  Vec eta(o), mu(o);
  std::vector<Circle> circle(P);
  std::vector<Eigen::Vector2d> origins(P);
  Eigen::Matrix2d dir_prec;
  Eigen::Vector2d dir_info;
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  std::vector<RingPoint> cand;
  cand.reserve(P);
  auto precision = [&](const Mat& cov, int p, Eigen::Index t) -> Mat {
    llt.compute(cov);
    if (llt.info() != Eigen::Success)
      throw NumericalError("TP-GMR with rings: covariance of frame " + std::to_string(p) + " at step " +
                           std::to_string(t) + " is not positive definite");
    return llt.solve(I);
  };
  auto fuse = [&](Eigen::Index t) {
    llt.compute(lam);
    if (llt.info() != Eigen::Success)
      throw NumericalError("TP-GMR with rings: fused precision at step " + std::to_string(t) + " is not positive definite");
    sig = llt.solve(I);
    mu.noalias() = sig * eta;
  };
  for (Eigen::Index t = 0; t < T; ++t) {
    lam.setZero();
    eta.setZero();
    for (int p = 0; p < P; ++p) {
      Eigen::Map<const Mat> Sl((*in.covs)[p].col(t).data(), o, o);
      Eigen::Map<const Vec> ml((*in.mus)[p].col(t).data(), o);
      world[p].noalias() = A[p] * Sl * A[p].transpose();
      m[p].noalias() = A[p] * ml;
      m[p] += b[p];
      prec[p] = precision(world[p], p, t);
      lam += prec[p];
      eta.noalias() += prec[p] * m[p];
    }
    fuse(t);
    if (rings) {
      const Eigen::Vector2d plain(mu(in.ox), mu(in.oy));
      const bool hint_is_previous = in.rule == SideRule::NearestPrevious && t > 0;
      const Eigen::Vector2d hint = hint_is_previous ? previous : plain;
      for (int p = 0; p < P; ++p) {
        origins[p] = Eigen::Vector2d(b[p](in.ox), b[p](in.oy));
        if (in.olf[p]) circle[p] = Circle{origins[p], in.ring_mu[p](t)};
      }
      lam.setZero();
      eta.setZero();
      for (int p = 0; p < P; ++p) {
        if (!in.olf[p]) {
          lam += prec[p];
          eta.noalias() += prec[p] * m[p];
          continue;
        }
        if (in.ring_rule == RingRule::Directed && directed_ring(in, p, t, origins[p], origins, dir_prec, dir_info)) {
          if (o == 2) {  // x-y only (element-wise: lam and eta are O-sized at compile time)
            const int ix[2] = {in.ox, in.oy};
            for (int i = 0; i < 2; ++i) {
              eta(ix[i]) += dir_info(i);
              for (int j = 0; j < 2; ++j) lam(ix[i], ix[j]) += dir_prec(i, j);
            }
            continue;
          }
          const Eigen::Matrix2d C = dir_prec.inverse();
          const Eigen::Vector2d c = C * dir_info;
          Vec mp = m[p];
          mp(in.ox) = c.x();
          mp(in.oy) = c.y();
          S = world[p];
          S.row(in.ox).setZero();
          S.row(in.oy).setZero();
          S.col(in.ox).setZero();
          S.col(in.oy).setZero();
          S(in.ox, in.ox) = C(0, 0);
          S(in.ox, in.oy) = C(0, 1);
          S(in.oy, in.ox) = C(1, 0);
          S(in.oy, in.oy) = C(1, 1);
          const Mat pr = precision(S, p, t);
          lam += pr;
          eta.noalias() += pr * mp;
          continue;
        }
        cand.clear();
        for (int q = 0; q < P; ++q) {
          if (q == p) continue;
          if (in.olf[q]) {
            SidePick pick{hint, side_for(in, p, q, t), hint_is_previous, plain};
            cand.push_back(nearest_on_ring_to_circle(circle[p], circle[q], pick));
          } else {
            const Eigen::Vector2d target = in.of_point == OFPoint::NearestPrevious && t > 0
                                               ? previous
                                               : Eigen::Vector2d(m[q](in.ox), m[q](in.oy));
            cand.push_back(nearest_on_ring_to_point(circle[p], target, hint));
          }
        }
        const Eigen::Vector2d centre = ring_centre(circle[p], cand, plain);
        // The frame's own Gaussian with its x-y replaced by the ring's; cross terms dropped.
        const double var = std::max(in.ring_var[p](t), 1e-300);
        Vec mp = m[p];
        mp(in.ox) = centre.x();
        mp(in.oy) = centre.y();
        if (o == 2) {  // x-y only: the precision is I / var
          lam(0, 0) += 1.0 / var;
          lam(1, 1) += 1.0 / var;
          eta += mp / var;
          continue;
        }
        S = world[p];
        S.row(in.ox).setZero();
        S.row(in.oy).setZero();
        S.col(in.ox).setZero();
        S.col(in.oy).setZero();
        S(in.ox, in.ox) = var;
        S(in.oy, in.oy) = var;
        const Mat pr = precision(S, p, t);
        lam += pr;
        eta.noalias() += pr * mp;
      }
      fuse(t);
      previous = Eigen::Vector2d(mu(in.ox), mu(in.oy));
    }
    Eigen::Map<Vec>(out.means.col(t).data(), o) = mu;
    Eigen::Map<Mat>(out.covariances.col(t).data(), o, o) = 0.5 * (sig + sig.transpose());
  }
}

}  // namespace

Reproduction RingTPGMM::reproduce(const std::vector<Frame>& frames, const Eigen::RowVectorXd& t, bool rings) const {
  require_fitted("reproduce");
  const int P = model_.n_frames();
  if (static_cast<int>(frames.size()) != P)
    throw InvalidInput("reproduce: got " + std::to_string(frames.size()) + " frames but the model has " +
                       std::to_string(P) + " (one per training frame, same order)");
  if (t.size() < 1) throw InvalidInput("reproduce: t must hold at least one time");
  if (!t.allFinite()) throw InvalidInput("reproduce: t contains NaN or inf");
  const DataLayout& layout = model_.layout();
  const int O = model_.n_dims() - 1;
  StepInputs in;
  in.P = P;
  in.O = O;
  const bool on_grid = t.size() == model_.time_grid().size() && t == model_.time_grid();
  std::vector<Eigen::MatrixXd> mus, covs, As(P);
  std::map<std::pair<int, int>, std::pair<Eigen::MatrixXd, Eigen::MatrixXd>> dir_off_grid;
  std::vector<Eigen::VectorXd> bs(P);
  if (!on_grid) {
    mus.resize(P);
    covs.resize(P);
  }
  for (int p = 0; p < P; ++p) {
    if (frames[p].dim() != layout.n_spatial())
      throw InvalidInput("reproduce: frames[" + std::to_string(p) + "] is " + std::to_string(frames[p].dim()) +
                         "-D but the layout has " + std::to_string(layout.n_spatial()) + " spatial dims");
    frames[p].lift_outputs(layout, As[p], bs[p]);
    if (!on_grid) conditioners_[p].predict(t, mus[p], covs[p]);
  }
  in.mus = on_grid ? &grid_mus_ : &mus;
  in.covs = on_grid ? &grid_covs_ : &covs;
  in.As = &As;
  in.bs = &bs;
  in.olf.assign(P, 0);
  in.ring_mu.resize(P);
  in.ring_var.resize(P);
  in.rule = options_.side_rule;
  in.of_point = options_.of_point;
  in.votes = &votes_;
  if (rings && layout.n_spatial() == 2) {
    const auto& slot = layout.output_spatial_slot();
    for (int i = 0; i < O; ++i) {
      if (slot[i] == 0) in.ox = i;
      if (slot[i] == 1) in.oy = i;
    }
    for (int p = 0; p < P; ++p) {
      if (!olf_[p]) continue;
      in.olf[p] = 1;
      if (on_grid) {
        in.ring_mu[p] = grid_rings_.at(p).first;
        in.ring_var[p] = grid_rings_.at(p).second;
      } else {
        rings_.at(p).predict(t, in.ring_mu[p], in.ring_var[p]);
      }
      // Local radius -> world radius for A = s R: s = sqrt(|det A|).
      const double s2 = std::abs(frames[p].A().topLeftCorner<2, 2>().determinant());
      in.ring_mu[p] *= std::sqrt(s2);
      in.ring_var[p] *= s2;
    }
    in.ring_rule = options_.ring_rule;
    if (options_.direction_estimate == DirectionEstimate::ChanceCorrected) in.chance_correction = n_demonstrations_;
    in.directions.assign(P, {});
    in.scale.assign(P, 1.0);
    if (in.ring_rule == RingRule::Directed) {
      for (const auto& [p, refs] : reference_order_) {
        if (!olf_[p]) continue;
        in.scale[p] = std::sqrt(std::abs(frames[p].A().topLeftCorner<2, 2>().determinant()));
        for (const int q : refs) {
          const std::pair<int, int> pq{p, q};
          const std::pair<Eigen::MatrixXd, Eigen::MatrixXd>* out;
          if (on_grid) {
            out = &grid_directions_.at(pq);
          } else {
            auto& slot = dir_off_grid[pq];
            directions_.at(pq).predict(t, slot.first, slot.second);
            out = &slot;
          }
          in.directions[p].push_back(DirectionInput{q, &out->first, &out->second});
        }
      }
    }
    if (options_.side_rule == SideRule::MajorityVote) {
      const Eigen::RowVectorXd& grid = model_.time_grid();
      in.grid_index.resize(t.size());
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        Eigen::Index best = 0;
        (grid.array() - t(i)).abs().minCoeff(&best);
        in.grid_index[i] = static_cast<int>(best);
      }
    }
  }
  Reproduction out;
  out.means.resize(O, t.size());
  out.covariances.resize(O * O, t.size());
  switch (O) {
    case 2: ring_steps<2>(in, rings, out); break;
    case 3: ring_steps<3>(in, rings, out); break;
    case 4: ring_steps<4>(in, rings, out); break;
    case 5: ring_steps<5>(in, rings, out); break;
    default: ring_steps<Eigen::Dynamic>(in, rings, out); break;
  }
  return out;
}

}  // namespace genlfd
