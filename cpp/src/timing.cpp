#include "genlfd/timing.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "genlfd/errors.hpp"

namespace genlfd {
namespace {

// The sample times (evenly spaced when none are given), checked to ascend.
Eigen::VectorXd sample_times(const Eigen::Ref<const Eigen::VectorXd>& t, Eigen::Index T, const char* what) {
  Eigen::VectorXd when = t.size() ? Eigen::VectorXd(t) : Eigen::VectorXd::LinSpaced(T, 0.0, static_cast<double>(T - 1));
  for (Eigen::Index i = 0; i + 1 < T; ++i)
    if (!(when(i + 1) > when(i))) throw InvalidInput(std::string(what) + ": the times must ascend");
  return when;
}

// @p path (T, D) whose sample i is reached at tau(i) (ascending, same ends as @p when), read at
// the times @p when, linearly between its samples.
Eigen::MatrixXd read_at(const Eigen::VectorXd& tau, const Eigen::Ref<const Eigen::MatrixXd>& path,
                        const Eigen::VectorXd& when) {
  const Eigen::Index T = path.rows();
  Eigen::MatrixXd out(T, path.cols());
  Eigen::Index i = 0;
  for (Eigen::Index j = 0; j < T; ++j) {
    while (i + 2 < T && tau(i + 1) <= when(j)) ++i;
    const double span = tau(i + 1) - tau(i);
    const double f = span > 0 ? std::clamp((when(j) - tau(i)) / span, 0.0, 1.0) : 0.0;
    out.row(j) = (1 - f) * path.row(i) + f * path.row(i + 1);
  }
  return out;
}

}  // namespace

std::string to_string(Timing timing) { return timing == Timing::AsRegressed ? "as-regressed" : "constant-speed"; }

Timing timing_from_string(const std::string& name) {
  if (name == "as-regressed") return Timing::AsRegressed;
  if (name == "constant-speed") return Timing::ConstantSpeed;
  throw InvalidInput("timing must be \"as-regressed\" or \"constant-speed\", got \"" + name + "\"");
}

Eigen::MatrixXd retime_reshaped(const Eigen::Ref<const Eigen::MatrixXd>& before,
                                const Eigen::Ref<const Eigen::MatrixXd>& after, const Eigen::Ref<const Eigen::VectorXd>& t) {
  const Eigen::Index T = before.rows();
  if (before.cols() != 3 || after.cols() < 3 || after.rows() != T || T < 2 || (t.size() != 0 && t.size() != T))
    throw InvalidInput("retime_reshaped: needs before (T, 3), after (T, D >= 3) and T or no times, T >= 2; got (" +
                       std::to_string(T) + ", " + std::to_string(before.cols()) + "), (" +
                       std::to_string(after.rows()) + ", " + std::to_string(after.cols()) + ") and " +
                       std::to_string(t.size()) + " times");
  if (!before.allFinite() || !after.allFinite() || !t.allFinite())
    throw InvalidInput("retime_reshaped: a value is not finite");
  const Eigen::VectorXd when = sample_times(t, T, "retime_reshaped");
  // A step shorter than this did not move: a hold (the teacher's holds repeat the sample exactly).
  constexpr double kStill = 1e-12;
  Eigen::VectorXd ratio(T - 1);
  std::vector<char> moving(T - 1);
  double moving_time = 0, new_moving_time = 0;
  for (Eigen::Index i = 0; i + 1 < T; ++i) {
    moving[i] = (before.row(i + 1) - before.row(i)).norm() > kStill;
    // Both edits move x-y only (z is kept), so a step's share of time follows its x-y length; a
    // step that moved in z alone (a descent, a lift) keeps its share.
    const double old_xy = (before.row(i + 1).head<2>() - before.row(i).head<2>()).norm();
    ratio(i) = old_xy > kStill ? (after.row(i + 1).head<2>() - after.row(i).head<2>()).norm() / old_xy : 1.0;
    const double dt = when(i + 1) - when(i);
    if (moving[i]) moving_time += dt, new_moving_time += ratio(i) * dt;
  }
  if (!(new_moving_time > 0) || (ratio.array() - 1.0).abs().maxCoeff() < 1e-12) return after;
  // tau(i): the new time of sample i; the moving steps scaled so the path ends when it did.
  const double scale = moving_time / new_moving_time;
  Eigen::VectorXd tau(T);
  tau(0) = when(0);
  for (Eigen::Index i = 0; i + 1 < T; ++i)
    tau(i + 1) = tau(i) + (moving[i] ? scale * ratio(i) : 1.0) * (when(i + 1) - when(i));
  // Rounding aside, tau already ends at when(T - 1); pin it there.
  tau = when(0) + (tau.array() - when(0)) * ((when(T - 1) - when(0)) / (tau(T - 1) - when(0)));
  return read_at(tau, after, when);
}

Eigen::MatrixXd retime_constant_speed(const Eigen::Ref<const Eigen::MatrixXd>& path,
                                      const Eigen::Ref<const Eigen::VectorXd>& t) {
  const Eigen::Index T = path.rows();
  if (path.cols() < 3 || T < 2 || (t.size() != 0 && t.size() != T))
    throw InvalidInput("retime_constant_speed: needs a path (T, D >= 3) and T or no times, T >= 2; got (" +
                       std::to_string(T) + ", " + std::to_string(path.cols()) + ") and " + std::to_string(t.size()) +
                       " times");
  if (!path.allFinite() || !t.allFinite()) throw InvalidInput("retime_constant_speed: a value is not finite");
  const Eigen::VectorXd when = sample_times(t, T, "retime_constant_speed");
  // tau(i): when sample i is reached at constant speed, its share of the time its share of the
  // 3-D length.
  Eigen::VectorXd tau(T);
  tau(0) = 0;
  for (Eigen::Index i = 0; i + 1 < T; ++i) tau(i + 1) = tau(i) + (path.row(i + 1).head<3>() - path.row(i).head<3>()).norm();
  if (!(tau(T - 1) > 0)) return path;
  tau = when(0) + tau.array() * ((when(T - 1) - when(0)) / tau(T - 1));
  tau(T - 1) = when(T - 1);
  return read_at(tau, path, when);
}

}  // namespace genlfd
