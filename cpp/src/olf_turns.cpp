// Orientation-less frames by a held-out test of whether the local positions turn with the frame
// (olf.hpp, identify_olf_turns): where the other demonstrations say the frame's own axes explain
// the path better than its position alone, do they predict the held-out demonstration better?
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/olf.hpp"
#include "olf_predictive.hpp"

namespace genlfd {
namespace {

using detail::loo_oriented;
using detail::loo_ring;

// One model's coordinates of the path in every demonstration: "oriented" ones are scored with the
// bivariate predictive, the ring with the radius predictive.
struct Model {
  std::string name;
  bool ring = false;
  std::vector<Eigen::Matrix2Xd> X;
};

// Held-out scores (M x T) of a model on the demonstrations `keep` (each predicted from the others
// in `keep`).
Eigen::MatrixXd scores(const Model& model, const std::vector<int>& keep, double floor2) {
  std::vector<Eigen::Matrix2Xd> X;
  X.reserve(keep.size());
  for (int m : keep) X.push_back(model.X[m]);
  return model.ring ? loo_ring(X, floor2) : loo_oriented(X, floor2);
}

// True when angle[m] - reference[m] is not the same in every demonstration: the two axes then
// differ by more than one fixed rotation, so they are different models.
bool turns_against(const std::vector<double>& angle, const std::vector<double>& reference) {
  double lo = 0.0, hi = 0.0;
  for (size_t m = 0; m < angle.size(); ++m) {
    const double d = detail::wrap_angle((angle[m] - reference[m]) - (angle[0] - reference[0]));
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return hi - lo > 1e-9;
}

// The run of consecutive steps with g > 0 whose sum is largest: [start, end), empty if g <= 0
// everywhere. A run stops at the first step where the frame's axes do not win, so the region is
// where they do, not a stretch that merely nets out positive.
std::pair<int, int> best_run(const Eigen::RowVectorXd& g) {
  double best = 0.0, run = 0.0;
  int bs = 0, be = 0, start = 0;
  for (int t = 0; t < g.size(); ++t) {
    if (g(t) > 0.0) {
      if (run == 0.0) start = t;
      run += g(t);
      if (run > best) {
        best = run;
        bs = start;
        be = t + 1;
      }
    } else {
      run = 0.0;
    }
  }
  return {bs, be};
}

}  // namespace

std::vector<TurnEvidence> identify_olf_turns(const DataLayout& layout, const std::vector<Demonstration>& demos) {
  const int M = static_cast<int>(demos.size());
  if (M < 3)
    throw InvalidInput("OLF turns criterion: needs at least 3 demonstrations (one is held out and the others judge "
                       "among themselves by leaving one out), got " + std::to_string(M));
  validate_demonstrations(demos, layout, 1, false);
  const int T = demos[0].n_steps(), P = demos[0].n_frames();
  for (int m = 1; m < M; ++m) {
    if (demos[m].n_steps() != T)
      throw InvalidInput("OLF turns criterion: demonstrations are compared at matched steps, so all need the same "
                         "number of steps; demonstration " + std::to_string(m) + " has " +
                         std::to_string(demos[m].n_steps()) + ", demonstration 0 has " + std::to_string(T));
    if (demos[m].n_frames() != P)
      throw InvalidInput("OLF turns criterion: demonstration " + std::to_string(m) + " has " +
                         std::to_string(demos[m].n_frames()) + " frames, demonstration 0 has " + std::to_string(P));
  }
  std::vector<TurnEvidence> out(P);
  if (layout.n_spatial() != 2) {
    for (auto& f : out) f.olf = false;
    return out;
  }
  const int ix = layout.spatial_indices()[0], iy = layout.spatial_indices()[1];
  auto angle_of = [](const Eigen::Matrix2d& A) { return std::atan2(A(1, 0), A(0, 0)); };

  for (int p = 0; p < P; ++p) {
    TurnEvidence& ev = out[p];
    // Offsets from the frame in the world, and the frame's own and world-axis coordinates.
    std::vector<Eigen::Matrix2Xd> d(M);
    std::vector<double> theta(M), scale(M);
    Model oriented{"oriented", false, std::vector<Eigen::Matrix2Xd>(M)};
    Model ring{"ring", true, {}};
    Model world{"world", false, std::vector<Eigen::Matrix2Xd>(M)};
    for (int m = 0; m < M; ++m) {
      const Frame& f = demos[m].frames[p];
      const Eigen::Matrix2d A = f.A().topLeftCorner<2, 2>();
      d[m].resize(2, T);
      d[m].row(0) = demos[m].path.row(ix).array() - f.b()(0);
      d[m].row(1) = demos[m].path.row(iy).array() - f.b()(1);
      oriented.X[m] = A.partialPivLu().solve(d[m]);
      scale[m] = std::sqrt(std::abs(A.determinant()));
      world.X[m] = d[m] / scale[m];
      theta[m] = angle_of(A);
    }
    ring.X = oriented.X;  // the radius in local units, the same in any axes
    std::vector<Model> free{ring};
    if (turns_against(theta, std::vector<double>(M, 0.0))) free.push_back(world);
    for (int q = 0; q < P; ++q) {
      if (q == p) continue;
      std::vector<double> phi(M);
      bool defined = true;
      for (int m = 0; m < M; ++m) {
        const Eigen::Vector2d v = demos[m].frames[q].b().head<2>() - demos[m].frames[p].b().head<2>();
        // Two frames at one point give no direction (several keypoints of one object can).
        if (v.norm() <= 1e-9) defined = false;
        phi[m] = std::atan2(v(1), v(0));
      }
      if (!defined || !turns_against(theta, phi)) continue;
      Model toward{"toward " + std::to_string(q), false, std::vector<Eigen::Matrix2Xd>(M)};
      for (int m = 0; m < M; ++m)
        toward.X[m] = Eigen::Rotation2Dd(-phi[m]).toRotationMatrix() * d[m] / scale[m];
      free.push_back(std::move(toward));
    }
    for (const Model& f : free) ev.alternatives.push_back(f.name);
    ev.noise = detail::noise_scale(oriented.X);
    const double floor2 = ev.noise * ev.noise;
    const int F = static_cast<int>(free.size());

    std::vector<int> all(M);
    for (int m = 0; m < M; ++m) all[m] = m;
    const Eigen::MatrixXd outer_oriented = scores(oriented, all, floor2);
    std::vector<Eigen::MatrixXd> outer_free;
    for (const Model& f : free) outer_free.push_back(scores(f, all, floor2));

    ev.gain = 0.0;
    for (int m = 0; m < M; ++m) {
      std::vector<int> others;
      for (int j = 0; j < M; ++j)
        if (j != m) others.push_back(j);
      // The other demonstrations judge among themselves: per step, the best orientation-free
      // model and by how much the frame's axes beat it.
      const Eigen::RowVectorXd inner_oriented = scores(oriented, others, floor2).colwise().sum();
      Eigen::MatrixXd inner_free(F, T);
      for (int k = 0; k < F; ++k) inner_free.row(k) = scores(free[k], others, floor2).colwise().sum();
      Eigen::RowVectorXd inner_gain(T), held_out_gain(T);
      for (int t = 0; t < T; ++t) {
        Eigen::Index k;
        inner_free.col(t).maxCoeff(&k);
        inner_gain(t) = inner_oriented(t) - inner_free(k, t);
        held_out_gain(t) = outer_oriented(m, t) - outer_free[k](m, t);
      }
      const auto [start, end] = best_run(inner_gain);
      const double g = held_out_gain.segment(start, end - start).sum();
      ev.region_start.push_back(start);
      ev.region_end.push_back(end);
      ev.demo_gain.push_back(g);
      ev.gain += g;
    }
    ev.olf = !(ev.gain > 0.0);
  }
  return out;
}

}  // namespace genlfd
