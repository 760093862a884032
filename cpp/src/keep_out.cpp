#include "genlfd/keep_out.hpp"
#include "genlfd/pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/metrics.hpp"

namespace genlfd {
namespace {

// The learnt side is taken where the stretch runs near the centre, so both arcs are alike: a far
// arc much longer than the near one must be covered in the stretch's few samples, faster than an
// arm follows (measured: the tracking error of the workcell's arm reached decimetres).
constexpr double kFarSide = 1.5;

void check_path(const Eigen::Ref<const Eigen::MatrixXd>& xy, const char* what) {
  if (xy.rows() == 0 || xy.cols() < 3) throw InvalidInput(std::string(what) + ": needs at least one x, y, z row");
  if (!xy.leftCols(3).allFinite()) throw InvalidInput(std::string(what) + ": x, y, z must be finite");
}

// Where the segment p -> q (p outside or on the circle, q inside, or the reverse) meets the circle.
Eigen::Vector2d crossing(const Eigen::Vector2d& inside, const Eigen::Vector2d& outside, const Eigen::Vector2d& c,
                         double r) {
  const Eigen::Vector2d d = outside - inside, f = inside - c;
  const double a = d.squaredNorm(), b = 2 * f.dot(d), k = f.squaredNorm() - r * r;  // k < 0
  if (a <= 0) return inside;
  const double s = (-b + std::sqrt(std::max(b * b - 4 * a * k, 0.0))) / (2 * a);  // the root in [0, 1]
  return inside + std::clamp(s, 0.0, 1.0) * d;
}

}  // namespace

Eigen::Vector2d KeepOut::world_centre(const Eigen::Vector3d& lead) const {
  const double c = std::cos(lead.z()), s = std::sin(lead.z());
  return {lead.x() + c * centre.x() - s * centre.y(), lead.y() + s * centre.x() + c * centre.y()};
}

double closest_approach(const Eigen::Ref<const Eigen::MatrixXd>& xyz, const Eigen::Vector2d& centre, double top) {
  check_path(xyz, "closest_approach");
  double best = INFINITY;
  for (Eigen::Index i = 0; i < xyz.rows(); ++i)
    if (xyz(i, 2) < top) best = std::min(best, (xyz.row(i).head<2>().transpose() - centre).norm());
  return best;
}

int keep_out(Eigen::Ref<Eigen::MatrixXd> xyz, const Eigen::Vector2d& centre, double radius, double top,
             const Eigen::Vector2d& side) {
  if (!std::isfinite(radius) || radius < 0)
    throw InvalidInput("keep_out: the radius must be finite and >= 0, got " + std::to_string(radius));
  check_path(xyz, "keep_out");
  const Eigen::Index T = xyz.rows();
  const double ceiling = top + radius;
  auto beside = [&](Eigen::Index i) { return (xyz.row(i).head<2>().transpose() - centre).norm() < radius; };
  auto inside = [&](Eigen::Index i) { return beside(i) && xyz(i, 2) < ceiling; };
  int moved = 0;
  for (Eigen::Index i = 0; i < T;) {
    if (!inside(i)) { ++i; continue; }
    Eigen::Index j = i;
    while (j + 1 < T && inside(j + 1)) ++j;
    const Eigen::Index first = i;
    i = j + 1;
    if (first == 0 || j == T - 1 || beside(first - 1) || beside(j + 1)) continue;
    const Eigen::Vector2d a = crossing(xyz.row(first).head<2>().transpose(), xyz.row(first - 1).head<2>().transpose(),
                                       centre, radius);
    const Eigen::Vector2d b = crossing(xyz.row(j).head<2>().transpose(), xyz.row(j + 1).head<2>().transpose(), centre,
                                       radius);
    // The arc from a to b on the side learnt (the one whose middle points along side) where that
    // is at most kFarSide times as long as the shorter one, else the shorter. Samples go onto it
    // in proportion to how far along the stretch they lie, so a stretch that wanders inside the
    // circle still maps onto the arc in order, without jumps.
    const double ta = std::atan2(a.y() - centre.y(), a.x() - centre.x());
    const double tb = std::atan2(b.y() - centre.y(), b.x() - centre.x());
    double minor = std::remainder(tb - ta, 2 * kPi);  // in [-pi, pi]
    double sweep = minor;
    if (!side.isZero() && std::abs(minor) > 1e-9) {
      const double major = minor - std::copysign(2 * kPi, minor);
      auto middle = [&](double d) { return Eigen::Vector2d(std::cos(ta + d / 2), std::sin(ta + d / 2)).dot(side); };
      if (middle(major) > middle(minor) && std::abs(major) <= kFarSide * std::abs(minor)) sweep = major;
    }
    std::vector<double> along{0.0};
    Eigen::Vector2d last = a;
    for (Eigen::Index k = first; k <= j; ++k) {
      along.push_back(along.back() + (xyz.row(k).head<2>().transpose() - last).norm());
      last = xyz.row(k).head<2>().transpose();
    }
    const double total = along.back() + (b - last).norm();
    for (Eigen::Index k = first; k <= j; ++k) {
      const double f = total > 0 ? along[static_cast<size_t>(k - first + 1)] / total : 0.5;
      const double t = ta + f * sweep;
      xyz.row(k).head<2>() = (centre + radius * Eigen::Vector2d(std::cos(t), std::sin(t))).transpose();
      ++moved;
    }
  }
  return moved;
}

int straighten_detour(Eigen::Ref<Eigen::MatrixXd> xyz, const Eigen::Vector2d& centre, double radius, double top) {
  if (!std::isfinite(radius) || radius < 0)
    throw InvalidInput("straighten_detour: the radius must be finite and >= 0, got " + std::to_string(radius));
  check_path(xyz, "straighten_detour");
  const Eigen::Index T = xyz.rows();
  const double reach = 2 * radius;
  auto distance = [&](Eigen::Index i) { return (xyz.row(i).head<2>().transpose() - centre).norm(); };
  Eigen::Index closest = -1;
  for (Eigen::Index i = 0; i < T; ++i)
    if (xyz(i, 2) < top && (closest < 0 || distance(i) < distance(closest))) closest = i;
  if (closest < 0 || distance(closest) >= reach) return 0;
  Eigen::Index first = closest, last = closest;
  while (first > 0 && distance(first - 1) < reach) --first;
  while (last + 1 < T && distance(last + 1) < reach) ++last;
  const Eigen::Vector2d a = xyz.row(first).head<2>().transpose(), b = xyz.row(last).head<2>().transpose();
  // Does the segment a-b come within the radius?
  const Eigen::Vector2d d = b - a;
  const double s = d.squaredNorm() > 0 ? std::clamp((centre - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  if (last - first < 2 || (a + s * d - centre).norm() >= radius) return 0;
  std::vector<double> along{0.0};
  for (Eigen::Index i = first + 1; i <= last; ++i)
    along.push_back(along.back() + (xyz.row(i).head<2>() - xyz.row(i - 1).head<2>()).norm());
  for (Eigen::Index i = first + 1; i < last; ++i) {
    const double f = along[static_cast<size_t>(i - first)] / along.back();
    xyz.row(i).head<2>() = ((1 - f) * a + f * b).transpose();
  }
  return static_cast<int>(last - first - 1);
}

KeepOutEvidence judge_keep_out(const std::vector<Eigen::MatrixXd>& demos, const std::vector<Eigen::MatrixXd>& held_out,
                               const std::vector<Eigen::Vector2d>& centres, double top, double extent) {
  const size_t M = demos.size();
  if (M < 3) throw InvalidInput("judge_keep_out: needs at least 3 demonstrations, got " + std::to_string(M));
  if (held_out.size() != M || centres.size() != M)
    throw InvalidInput("judge_keep_out: " + std::to_string(M) + " demonstrations but " +
                       std::to_string(held_out.size()) + " held-out reproductions and " +
                       std::to_string(centres.size()) + " centres");
  KeepOutEvidence e;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<size_t> seen;  // the scenes the object is in (a NaN centre: not seen there)
  for (size_t m = 0; m < M; ++m) {
    if (held_out[m].rows() != demos[m].rows())
      throw InvalidInput("judge_keep_out: demonstration " + std::to_string(m) + " has " +
                         std::to_string(demos[m].rows()) + " samples, its held-out reproduction " +
                         std::to_string(held_out[m].rows()));
    const bool here = centres[m].allFinite();
    if (here) seen.push_back(m);
    e.demo_approach.push_back(here ? closest_approach(demos[m], centres[m], top) : nan);
    e.held_out_approach.push_back(here ? closest_approach(held_out[m], centres[m], top) : nan);
  }
  e.in_the_way.assign(M, 0);
  e.error_without.assign(M, nan);
  e.error_with.assign(M, nan);
  // A demonstration that passed over the object shows no clearance beside it: nothing to learn;
  // nor do fewer than three scenes with the object in them.
  if (seen.size() < 3 || std::any_of(seen.begin(), seen.end(), [&](size_t m) { return !std::isfinite(e.demo_approach[m]); }))
    return e;
  e.radius = INFINITY;
  for (size_t m : seen) e.radius = std::min(e.radius, e.demo_approach[m]);
  for (size_t m : seen) e.in_the_way[m] = e.held_out_approach[m] < e.radius;
  // Each in-the-way demonstration's side: the unit direction from the centre to the middle of the
  // stretch that went round (its samples within a quarter more than its closest approach).
  std::vector<Eigen::Vector2d> went(M, Eigen::Vector2d::Zero());
  for (size_t m : seen) {
    if (!e.in_the_way[m]) continue;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (Eigen::Index i = 0; i < demos[m].rows(); ++i) {
      const Eigen::Vector2d v = demos[m].row(i).head<2>().transpose() - centres[m];
      if (demos[m](i, 2) < top && v.norm() < 1.25 * e.demo_approach[m]) sum += v;
    }
    if (sum.norm() > 0) went[m] = sum.normalized();
  }
  auto side_without = [&](size_t skip) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    for (size_t o : seen)
      if (o != skip && e.in_the_way[o]) sum += went[o], ++n;
    return n ? Eigen::Vector2d(sum / n) : Eigen::Vector2d::Zero();
  };
  e.side = side_without(M);
  for (size_t m : seen) {
    // The radius and side of fold m come from the other demonstrations only.
    double r = INFINITY;
    for (size_t o : seen)
      if (o != m) r = std::min(r, e.demo_approach[o]);
    Eigen::MatrixXd xy = held_out[m].leftCols(3);
    keep_out(xy, centres[m], r, top, side_without(m));
    e.error_without[m] = metrics::d_total(held_out[m].leftCols(2), demos[m].leftCols(2));
    e.error_with[m] = metrics::d_total(xy, demos[m].leftCols(2));
  }
  const double n = static_cast<double>(seen.size());
  for (size_t m : seen) e.mean_without += e.error_without[m] / n, e.mean_with += e.error_with[m] / n;
  const double mean_gain = e.mean_without - e.mean_with;
  double ss = 0;
  for (size_t m : seen) ss += (e.error_without[m] - e.mean_without) * (e.error_without[m] - e.mean_without);
  e.standard_error = std::sqrt(ss / (n - 1)) / std::sqrt(n);
  // The evidence for an obstacle is that held-out reproductions enter where no demonstration
  // went: kept when they did so in two folds at least and the keep-out does not make them
  // measurably worse: the mean held-out error with it no more than one standard error of the
  // held-out errors above the mean without it (the uncertainty of the judge itself). A lone fold
  // takes its radius and side from demonstrations the object was not in the way of, so it is no
  // evidence (measured: a flat card beside a handover board, in the way of one demonstration, was
  // kept with a 0.21 m circle). On the thesis's obstacleavoid photos the board stood in the way of
  // every held-out path of folds 1-3 and the keep-out changed their error by -0.49, +0.08 and
  // -0.37 mm: noise beside the folds' spread, and without it two of those paths crossed the board
  // (d_total at equal t hardly sees a path that runs through an object every demonstration went
  // round). The standard error of the per-fold gain was the yardstick before: with one fold
  // changed it equals the mean gain's size whatever the harm, so a 2 cm card in two sorting
  // scenes, whose keep-out tripled the held-out error (8.1 -> 25.7 mm), was kept.
  e.kept = mean_gain >= -e.standard_error && std::count(e.in_the_way.begin(), e.in_the_way.end(), 1) >= 2;
  // A teacher who came nearer the centre than the object's own keypoints reach went over it, or
  // through a group that is no solid object (the robot's base and the table seen as one: 46
  // keypoints, 2 cm clearance, on the workcell's obstacle task).
  e.extent = extent;
  // The clearance kept is the one the teacher showed where the object was in the way: the mean
  // of those demonstrations' closest approaches (the least of all is the judgement's, above).
  double sum = 0;
  int count = 0;
  for (size_t m : seen)
    if (e.in_the_way[m]) sum += e.demo_approach[m], ++count;
  if (count) e.clearance = sum / count;
  else e.clearance = e.radius;
  if (e.clearance <= extent) e.kept = false;
  return e;
}

}  // namespace genlfd
