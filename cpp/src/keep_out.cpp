#include "genlfd/keep_out.hpp"
#include "genlfd/pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "genlfd/errors.hpp"
#include "genlfd/metrics.hpp"

namespace genlfd {
namespace {

// The learnt side is taken where its way round is at most this much longer than the other: a
// much longer way must be covered in the stretch's few samples, faster than an arm follows
// (measured with arcs alone: the tracking error of the workcell's arm reached decimetres).
constexpr double kFarSide = 1.5;

void check_path(const Eigen::Ref<const Eigen::MatrixXd>& xy, const char* what) {
  if (xy.rows() == 0 || xy.cols() < 3) throw InvalidInput(std::string(what) + ": needs at least one x, y, z row");
  if (!xy.leftCols(3).allFinite()) throw InvalidInput(std::string(what) + ": x, y, z must be finite");
}

// x-y of sample i.
Eigen::Vector2d xy_of(const Eigen::Ref<const Eigen::MatrixXd>& xyz, Eigen::Index i) {
  return xyz.row(i).head<2>().transpose();
}

// Does the segment a-b come within radius of c?
bool blocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, double radius) {
  const Eigen::Vector2d d = b - a;
  const double s = d.squaredNorm() > 0 ? std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + s * d - c).norm() < radius;
}

// The way a path went round (or would go round) a circle: the longest stretch of samples about
// [first, last] whose chord the circle blocks and whose samples all run along that chord (each
// within the radius of its ends, as seen along it). A detour bulges sideways but keeps heading
// for where it rejoins its way; a leg that goes back the way it came does not, and is no part of
// it. The teacher's first waypoint round a block 13 cm away lies 16-30 cm from it, so the detour
// begins beyond any fixed reach of the circle (measured on the workcell's obstacle task).
// Returns [first, last] unchanged when no longer stretch qualifies.
std::pair<Eigen::Index, Eigen::Index> detour_stretch(const Eigen::Ref<const Eigen::MatrixXd>& xyz,
                                                     const Eigen::Vector2d& c, double radius, Eigen::Index first,
                                                     Eigen::Index last) {
  const Eigen::Index T = xyz.rows();
  auto along_chord = [&](Eigen::Index i, Eigen::Index j) {
    const Eigen::Vector2d a = xy_of(xyz, i), d = xy_of(xyz, j) - a;
    const double length = d.norm();
    if (length <= 0) return false;
    for (Eigen::Index k = i + 1; k < j; ++k) {
      const double s = (xy_of(xyz, k) - a).dot(d) / length;
      if (s < -radius || s > length + radius) return false;
    }
    return true;
  };
  for (Eigen::Index span = T - 1; span > last - first; --span)
    for (Eigen::Index i = std::max<Eigen::Index>(0, last - span); i <= first && i + span < T; ++i)
      if (blocked(xy_of(xyz, i), xy_of(xyz, i + span), c, radius) && along_chord(i, i + span)) return {i, i + span};
  return {first, last};
}

// A way from P to Q: straight, or along the tangent to a circle, round its arc (from the angle
// `from`, turning by `sweep`) and along the tangent on to Q.
struct Way {
  Eigen::Vector2d P, Q, c = Eigen::Vector2d::Zero();
  double r = 0.0, from = 0.0, sweep = 0.0;
  bool round = false;

  Eigen::Vector2d on_circle(double angle) const { return c + r * Eigen::Vector2d(std::cos(angle), std::sin(angle)); }
  double in() const { return round ? (on_circle(from) - P).norm() : 0.0; }
  double arc() const { return round ? r * std::abs(sweep) : 0.0; }
  double length() const { return round ? in() + arc() + (Q - on_circle(from + sweep)).norm() : (Q - P).norm(); }
  Eigen::Vector2d at(double d) const {  // d in [0, length()] along the way
    if (!round) {
      const double L = length();
      return L > 0 ? P + std::clamp(d / L, 0.0, 1.0) * (Q - P) : P;
    }
    const double a = in(), b = arc();
    if (d <= a) return a > 0 ? P + (d / a) * (on_circle(from) - P) : P;
    if (d <= a + b) return on_circle(from + (b > 0 ? (d - a) / b : 0.0) * sweep);
    const Eigen::Vector2d t2 = on_circle(from + sweep);
    const double rest = (Q - t2).norm();
    return rest > 0 ? t2 + std::min(1.0, (d - a - b) / rest) * (Q - t2) : Q;
  }
};

// Moves samples first+1 .. last-1 onto `way`, each as far along it as it was along the stretch
// (by x-y path length), so a part of the stretch that does not move in x-y (a lift, a descent, a
// pause) stays together; the ends and z are kept.
void place_along(Eigen::Ref<Eigen::MatrixXd> xyz, Eigen::Index first, Eigen::Index last, const Way& way) {
  std::vector<double> along{0.0};
  for (Eigen::Index i = first + 1; i <= last; ++i) along.push_back(along.back() + (xy_of(xyz, i) - xy_of(xyz, i - 1)).norm());
  const double L = way.length();
  for (Eigen::Index i = first + 1; i < last; ++i) {
    const double f = along.back() > 0 ? along[static_cast<size_t>(i - first)] / along.back() : 0.0;
    xyz.row(i).head<2>() = way.at(f * L).transpose();
  }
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
             const Eigen::Vector2d& side, bool whole_way) {
  if (!std::isfinite(radius) || radius < 0)
    throw InvalidInput("keep_out: the radius must be finite and >= 0, got " + std::to_string(radius));
  check_path(xyz, "keep_out");
  const Eigen::Index T = xyz.rows();
  const double ceiling = top + radius;
  auto beside = [&](Eigen::Index i) { return (xy_of(xyz, i) - centre).norm() < radius; };
  auto inside = [&](Eigen::Index i) { return beside(i) && xyz(i, 2) < ceiling; };
  int moved = 0;
  for (Eigen::Index i = 0; i < T;) {
    if (!inside(i)) { ++i; continue; }
    Eigen::Index j = i;
    while (j + 1 < T && inside(j + 1)) ++j;
    const Eigen::Index first = i;
    i = j + 1;
    if (first == 0 || j == T - 1 || beside(first - 1) || beside(j + 1)) continue;
    // The whole way round, as the teacher went: from where the path set off towards the circle
    // (detour_stretch) along the tangent, round the arc, and along the tangent to where it goes
    // on. Pushing only the samples inside onto the arc headed the path at the obstacle and turned
    // it there, low and close, where the arm touched the block (workcell obstacle task, 1 of 40).
    const auto [p, q] = whole_way ? detour_stretch(xyz, centre, radius, first - 1, j + 1)
                                  : std::pair<Eigen::Index, Eigen::Index>{first - 1, j + 1};
    const Eigen::Vector2d P = xy_of(xyz, p), Q = xy_of(xyz, q);
    const double tp = std::atan2(P.y() - centre.y(), P.x() - centre.x());
    const double tq = std::atan2(Q.y() - centre.y(), Q.x() - centre.x());
    const double ap = std::acos(std::min(1.0, radius / std::max((P - centre).norm(), radius)));
    const double aq = std::acos(std::min(1.0, radius / std::max((Q - centre).norm(), radius)));
    // Going round counter-clockwise (s = +1) the path touches the circle at tp + ap and leaves it
    // at tq - aq; clockwise, the mirror. The side learnt (the way whose arc's middle points along
    // side) where it is at most kFarSide times as long as the other way, else the shorter.
    auto way_round = [&](double s) {
      const double from = tp + s * ap, to = tq - s * aq;
      const double sweep = s * std::fmod(std::fmod(s * (to - from), 2 * kPi) + 2 * kPi, 2 * kPi);
      return Way{P, Q, centre, radius, from, sweep, true};
    };
    const Way ccw = way_round(1.0), cw = way_round(-1.0);
    const bool ccw_shorter = ccw.length() <= cw.length();
    Way way = ccw_shorter ? ccw : cw;
    const Way& other = ccw_shorter ? cw : ccw;
    auto middle = [&](const Way& v) { return (v.on_circle(v.from + v.sweep / 2) - centre).dot(side); };
    if (!side.isZero() && middle(other) > middle(way) && other.length() <= kFarSide * way.length()) way = other;
    if (!blocked(P, Q, centre, radius)) way = Way{P, Q};  // the straight way already passes
    place_along(xyz, p, q, way);
    moved += static_cast<int>(q - p - 1);
    i = std::max(i, q);
  }
  return moved;
}

int straighten_detour(Eigen::Ref<Eigen::MatrixXd> xyz, const Eigen::Vector2d& centre, double radius, double top) {
  if (!std::isfinite(radius) || radius < 0)
    throw InvalidInput("straighten_detour: the radius must be finite and >= 0, got " + std::to_string(radius));
  check_path(xyz, "straighten_detour");
  const Eigen::Index T = xyz.rows();
  const double reach = 2 * radius;
  auto distance = [&](Eigen::Index i) { return (xy_of(xyz, i) - centre).norm(); };
  Eigen::Index closest = -1;
  for (Eigen::Index i = 0; i < T; ++i)
    if (xyz(i, 2) < top && (closest < 0 || distance(i) < distance(closest))) closest = i;
  if (closest < 0 || distance(closest) >= reach) return 0;
  Eigen::Index first = closest, last = closest;
  while (first > 0 && distance(first - 1) < reach) --first;
  while (last + 1 < T && distance(last + 1) < reach) ++last;
  // Not the keep-out's detour where the chord of the stretch within reach stays outside the
  // radius: the keep-out would not bend it back (a path round something else, or passing by).
  if (last - first < 2 || !blocked(xy_of(xyz, first), xy_of(xyz, last), centre, radius)) return 0;
  std::tie(first, last) = detour_stretch(xyz, centre, radius, first, last);
  place_along(xyz, first, last, Way{xy_of(xyz, first), xy_of(xyz, last)});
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
  e.extent = extent;
  e.top = top;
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
  // Each fold kept out twice: round the side the other demonstrations went (fold m's side from
  // them only), and the shorter way. The learnt side stays only where it predicts the held-out
  // paths at least as well: a teacher who goes round an obstacle on whichever side is nearer in
  // each scene leaves a mean direction that points nowhere in particular, and held to it the
  // path goes the long way (measured on the thesis's obstacleavoid photos, fold 3: the six
  // teachers' closest approaches point every way; the learnt side made its held-out paths 4.8 mm
  // worse on average, the shorter way 1.9 mm better).
  std::vector<double> with_side(M, nan), with_shorter(M, nan);
  for (size_t m : seen) {
    // The radius of fold m comes from the other demonstrations only.
    double r = INFINITY;
    for (size_t o : seen)
      if (o != m) r = std::min(r, e.demo_approach[o]);
    // Kept out as a reproduction keeps out (TaskModel::reproduce): the way round, re-timed.
    auto kept_out = [&](const Eigen::Vector2d& side) {
      Eigen::MatrixXd xy = held_out[m].leftCols(3);
      if (keep_out(xy, centres[m], r, top, side) && xy.rows() >= 2) xy = retime_reshaped(held_out[m].leftCols(3), xy);
      return metrics::d_total(xy, demos[m].leftCols(2));
    };
    e.error_without[m] = metrics::d_total(held_out[m].leftCols(2), demos[m].leftCols(2));
    with_side[m] = kept_out(side_without(m));
    with_shorter[m] = kept_out(Eigen::Vector2d::Zero());
  }
  const double n = static_cast<double>(seen.size());
  double mean_side = 0, mean_shorter = 0;
  for (size_t m : seen) mean_side += with_side[m] / n, mean_shorter += with_shorter[m] / n;
  if (mean_shorter < mean_side) e.side = Eigen::Vector2d::Zero();
  e.error_with = mean_shorter < mean_side ? with_shorter : with_side;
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
  // The clearance kept is the one the teacher showed where the object was in the way: the mean
  // of those demonstrations' closest approaches (the least of all is the judgement's, above).
  double sum = 0;
  int count = 0;
  for (size_t m : seen)
    if (e.in_the_way[m]) sum += e.demo_approach[m], ++count;
  if (count) e.clearance = sum / count;
  else e.clearance = e.radius;
  // A teacher who came nearer the centre than the object's own keypoints reach went over it, or
  // through a group that is no solid object (the robot's base and the table seen as one: 46
  // keypoints, 2 cm clearance, on the workcell's obstacle task).
  if (e.clearance <= extent) e.kept = false;
  // The height the teacher went round at: an object standing above it is one such a path meets
  // (clearance_like()). !(z >= NaN) takes the first.
  for (size_t m : seen) {
    if (!e.in_the_way[m]) continue;
    Eigen::Index nearest = -1;
    double best = INFINITY;
    for (Eigen::Index i = 0; i < demos[m].rows(); ++i) {
      const double d = (demos[m].row(i).head<2>().transpose() - centres[m]).norm();
      if (demos[m](i, 2) < top && d < best) best = d, nearest = i;
    }
    if (nearest >= 0 && !(demos[m](nearest, 2) >= e.pass_height)) e.pass_height = demos[m](nearest, 2);
  }
  return e;
}

double clearance_like(const KeepOutEvidence& candidate, const KeepOutEvidence& obstacle) {
  if (!obstacle.kept || candidate.kept || !std::isfinite(obstacle.pass_height)) return 0.0;
  // Dropped on evidence (in the way of two held-out paths or more, or a keep-out that made them
  // worse) is dropped; only a want of evidence leaves the question open.
  if (std::count(candidate.in_the_way.begin(), candidate.in_the_way.end(), 1) >= 2 ||
      candidate.mean_with > candidate.mean_without + candidate.standard_error)
    return 0.0;
  // judge_keep_out() leaves the radius at 0 when it could not judge (too few scenes, a path over it).
  if (!(candidate.radius > 0.0) || !std::isfinite(candidate.radius)) return 0.0;
  const double radius = obstacle.clearance - obstacle.extent + candidate.extent;
  if (!(radius > candidate.extent) || candidate.radius < radius) return 0.0;
  if (!(candidate.top > obstacle.pass_height)) return 0.0;
  return radius;
}

}  // namespace genlfd
