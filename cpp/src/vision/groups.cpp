#include "genlfd/groups.hpp"
#include "genlfd/pose.hpp"

#include "genlfd/errors.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace genlfd::vision {
namespace {


struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

// Pairwise statistics computed once and thresholded per rule / epsilon.
struct PairStats {
  std::vector<int> a, b;
  std::vector<double> d_mean, d_std, abs_mean, abs_std, circ_std;
  std::vector<char> by_height;  // d_std is that of the pair with q at its fitted height
};

struct HeightFit {
  double height = 0;
  double d_std = std::numeric_limits<double>::infinity();
};

// The height of frame q relative to frame j, |h| <= H / 2, that makes their distance steadiest
// over the images both are seen in (groups.hpp, parallax); d_std stays infinite when they share
// fewer than kMinParallaxImages. In u = 1 - h / H the distances are |a_m - u b_m| (a, b: j and q
// from the point under the camera): a coarse grid over u, then golden section around its best.
HeightFit fit_height(const PlanarPoses& p, int j, int q, const Parallax& par) {
  HeightFit out;
  Eigen::Matrix<double, 2, Eigen::Dynamic> a(2, p.n_images()), b(2, p.n_images());
  int k = 0;
  for (int m = 0; m < p.n_images(); ++m) {
    if (!std::isfinite(p.x(m, j)) || !std::isfinite(p.x(m, q))) continue;
    a.col(k) << p.x(m, j) - par.x, p.y(m, j) - par.y;
    b.col(k) << p.x(m, q) - par.x, p.y(m, q) - par.y;
    ++k;
  }
  if (k < kMinParallaxImages) return out;
  const auto spread = [&](double u) {
    const Eigen::ArrayXd d = (a.leftCols(k) - u * b.leftCols(k)).colwise().norm().transpose().array();
    return std::sqrt(std::max(0.0, d.square().mean() - d.mean() * d.mean()));
  };
  constexpr double lo = 0.5, hi = 1.5;
  constexpr int grid = 20;
  double best_u = 1.0, best = spread(1.0);
  for (int i = 0; i <= grid; ++i) {
    const double u = lo + (hi - lo) * i / grid, s = spread(u);
    if (s < best) best = s, best_u = u;
  }
  const double step = (hi - lo) / grid, g = (std::sqrt(5.0) - 1.0) / 2.0;
  double l = std::max(lo, best_u - step), r = std::min(hi, best_u + step);
  double x1 = r - g * (r - l), x2 = l + g * (r - l), f1 = spread(x1), f2 = spread(x2);
  for (int it = 0; it < 30; ++it) {
    if (f1 < f2) {
      r = x2, x2 = x1, f2 = f1, x1 = r - g * (r - l), f1 = spread(x1);
    } else {
      l = x1, x1 = x2, f1 = f2, x2 = l + g * (r - l), f2 = spread(x2);
    }
  }
  const double u = f1 < f2 ? x1 : x2, su = std::min(f1, f2);
  if (su < best) best = su, best_u = u;
  out.height = par.height * (1.0 - best_u);
  out.d_std = best;
  return out;
}

// Only pairs that can pass the loosest threshold of the rule are kept: n can be a few thousand,
// and all n^2/2 pairs would not fit in memory comfortably.
PairStats pair_stats(const PlanarPoses& p, const GroupOptions& o) {
  const int M = p.n_images(), n = p.n_frames();
  const double max_angle = o.max_angle_std_deg * kPi / 180.0;
  PairStats s;
  for (int j = 0; j < n; ++j)
    for (int q = j + 1; q < n; ++q) {
      double sd = 0, sd2 = 0, sa = 0, sa2 = 0, sc = 0, ss = 0;
      for (int m = 0; m < M; ++m) {
        const double d = std::hypot(p.x(m, j) - p.x(m, q), p.y(m, j) - p.y(m, q));
        const double r = wrap_angle(p.theta(m, j) - p.theta(m, q));
        sd += d;
        sd2 += d * d;
        sa += std::abs(r);
        sa2 += r * r;
        sc += std::cos(r);
        ss += std::sin(r);
      }
      const double dm = sd / M, am = sa / M;
      const double R = std::min(1.0, std::hypot(sc, ss) / M);
      const double d_std = std::sqrt(std::max(0.0, sd2 / M - dm * dm));
      const double abs_std = std::sqrt(std::max(0.0, sa2 / M - am * am));
      const double circ_std = R > 0 ? std::sqrt(std::max(0.0, -2.0 * std::log(R))) : kPi;
      bool possible = o.rule == GroupRule::Tolerance ? d_std <= o.max_distance_std_m && circ_std <= max_angle
                                                     : d_std <= o.eps_max * dm && abs_std <= o.eps_max * am;
      double pair_std = d_std;
      bool by_height = false;
      if (!possible && o.rule == GroupRule::Tolerance && o.parallax.active() && circ_std <= max_angle) {
        pair_std = fit_height(p, j, q, o.parallax).d_std;
        possible = by_height = pair_std <= o.max_distance_std_m;
      }
      if (!possible) continue;
      s.a.push_back(j);
      s.b.push_back(q);
      s.d_mean.push_back(dm);
      s.d_std.push_back(pair_std);
      s.by_height.push_back(by_height);
      s.abs_mean.push_back(am);
      s.abs_std.push_back(abs_std);
      s.circ_std.push_back(circ_std);
    }
  return s;
}

// Components of the frames linked by redundant pairs, each sorted with the lead first.
std::vector<std::vector<int>> components(int n, const PairStats& s, const std::vector<char>& redundant,
                                         const Eigen::VectorXd& responses) {
  DisjointSets sets(n);
  for (size_t k = 0; k < redundant.size(); ++k)
    if (redundant[k]) sets.join(s.a[k], s.b[k]);
  std::vector<std::vector<int>> by_root(n);
  for (int i = 0; i < n; ++i) by_root[sets.find(i)].push_back(i);
  std::vector<std::vector<int>> groups;
  for (auto& g : by_root) {
    if (g.empty()) continue;
    // Highest response first; ties by frame id keep the order reproducible.
    std::stable_sort(g.begin(), g.end(), [&](int i, int j) { return responses[i] > responses[j]; });
    groups.push_back(std::move(g));
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [&](const auto& g, const auto& h) { return responses[g[0]] > responses[h[0]]; });
  return groups;
}

}  // namespace


Eigen::Vector3d fit_rigid(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                          const std::vector<int>& use) {
  Eigen::Vector2d cf = Eigen::Vector2d::Zero(), ct = Eigen::Vector2d::Zero();
  for (int i : use) {
    cf += from[i];
    ct += to[i];
  }
  cf /= double(use.size());
  ct /= double(use.size());
  double sdot = 0, scross = 0;
  for (int i : use) {
    const Eigen::Vector2d a = from[i] - cf, b = to[i] - ct;
    sdot += a.dot(b);
    scross += a.x() * b.y() - a.y() * b.x();
  }
  const double theta = std::atan2(scross, sdot);
  const Eigen::Vector2d t = ct - Eigen::Rotation2Dd(theta) * cf;
  return {t.x(), t.y(), theta};
}

PlanarPoses at_heights(const FrameGroups& groups, const PlanarPoses& poses) {
  if (!groups.parallax.active() || groups.heights_m.size() == 0 || (groups.heights_m.array() == 0).all())
    return poses;
  if (groups.heights_m.size() != poses.n_frames())
    throw InvalidInput("at_heights: the groups hold heights of " + std::to_string(groups.heights_m.size()) +
                       " frames, the poses " + std::to_string(poses.n_frames()));
  PlanarPoses out = poses;
  for (int i = 0; i < poses.n_frames(); ++i) {
    if (groups.heights_m[i] == 0) continue;
    for (int m = 0; m < poses.n_images(); ++m) {
      const Eigen::Vector2d xy = groups.parallax.at_height({poses.x(m, i), poses.y(m, i)}, groups.heights_m[i]);
      out.x(m, i) = xy.x();
      out.y(m, i) = xy.y();
    }
  }
  return out;
}

Eigen::MatrixX3d fitted_lead_poses(const FrameGroups& groups, const PlanarPoses& plane_poses, int group) {
  if (group < 0 || group >= groups.n_groups())
    throw InvalidInput("fitted_lead_poses: group " + std::to_string(group) + " out of range (" +
                       std::to_string(groups.n_groups()) + " groups)");
  const std::vector<int>& mem = groups.members[group];
  for (int f : mem)
    if (f < 0 || f >= plane_poses.n_frames())
      throw InvalidInput("fitted_lead_poses: the poses hold " + std::to_string(plane_poses.n_frames()) +
                         " frames, group " + std::to_string(group) + " has frame " + std::to_string(f));
  const PlanarPoses poses = at_heights(groups, plane_poses);
  const int M = poses.n_images(), k = static_cast<int>(mem.size());
  Eigen::MatrixX3d out(M, 3);
  std::vector<Eigen::Vector2d> from(k), to(k);
  for (int i = 0; i < k; ++i) from[i] << groups.offsets[group](i, 0), groups.offsets[group](i, 1);
  for (int m = 0; m < M; ++m) {
    std::vector<int> use;  // the members seen in image m
    for (int i = 0; i < k; ++i)
      if (std::isfinite(poses.x(m, mem[i]))) use.push_back(i);
    if (use.empty()) {
      out.row(m).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    if (use.size() == 1) {  // one point fixes no rotation: that member's own angle, less its offset
      const int i = use[0];
      const double theta = wrap_angle(poses.theta(m, mem[i]) - groups.offsets[group](i, 2));
      const Eigen::Vector2d xy = Eigen::Vector2d(poses.x(m, mem[i]), poses.y(m, mem[i])) -
                                 Eigen::Rotation2Dd(theta) * from[i];
      out.row(m) << xy.x(), xy.y(), theta;
      continue;
    }
    for (int i : use) to[i] << poses.x(m, mem[i]), poses.y(m, mem[i]);
    const Eigen::Vector3d f = fit_rigid(from, to, use);
    out.row(m) << f.x(), f.y(), wrap_angle(f.z());
  }
  return out;
}

Eigen::MatrixX3d relative_poses(const PlanarPoses& p, int lead, int member) {
  const int M = p.n_images();
  Eigen::MatrixX3d out(M, 3);
  for (int m = 0; m < M; ++m) {
    const double c = std::cos(p.theta(m, lead)), s = std::sin(p.theta(m, lead));
    const double dx = p.x(m, member) - p.x(m, lead), dy = p.y(m, member) - p.y(m, lead);
    out(m, 0) = c * dx + s * dy;  // R(theta_lead)^T (b_member - b_lead)
    out(m, 1) = -s * dx + c * dy;
    out(m, 2) = wrap_angle(p.theta(m, member) - p.theta(m, lead));
  }
  return out;
}

namespace {

// Every member's height relative to the lead of a group that holds a pair redundant only at a
// fitted height (groups.hpp, parallax); members sharing too few images with the lead keep 0.
void fit_member_heights(FrameGroups& out, const PlanarPoses& poses, const std::vector<int>& mem) {
  for (size_t k = 1; k < mem.size(); ++k) {
    const HeightFit f = fit_height(poses, mem[0], mem[k], out.parallax);
    if (std::isfinite(f.d_std)) out.heights_m[mem[k]] = f.height;
  }
}

// Adds the group of frames @p mem (lead first): each member's mean pose in the lead's frame over
// the images both are seen in, and how far it strays.
void append_group(FrameGroups& out, const PlanarPoses& poses, const std::vector<int>& mem) {
  const int g = out.n_groups(), lead = mem[0];
  Eigen::MatrixX3d off(mem.size(), 3);
  Eigen::VectorXd spread(mem.size());
  for (size_t k = 0; k < mem.size(); ++k) {
    out.group_of[mem[k]] = g;
    const Eigen::MatrixX3d all = relative_poses(poses, lead, mem[k]);
    std::vector<int> rows;
    for (int m = 0; m < all.rows(); ++m)
      if (all.row(m).allFinite()) rows.push_back(m);
    Eigen::MatrixX3d rel(static_cast<int>(rows.size()), 3);
    for (size_t r = 0; r < rows.size(); ++r) rel.row(int(r)) = all.row(rows[r]);
    const Eigen::Vector2d mean_xy = rel.leftCols<2>().colwise().mean().transpose();
    const double c = rel.col(2).array().cos().mean(), sn = rel.col(2).array().sin().mean();
    off.row(k) << mean_xy[0], mean_xy[1], std::atan2(sn, c);
    spread[k] = std::sqrt((rel.leftCols<2>().rowwise() - mean_xy.transpose()).rowwise().squaredNorm().mean());
  }
  out.members.push_back(mem);
  out.leads.push_back(lead);
  out.offsets.push_back(off);
  out.offset_spread_m.push_back(spread);
}

Eigen::MatrixXd columns(const Eigen::MatrixXd& a, const std::vector<int>& ids) {
  Eigen::MatrixXd out(a.rows(), static_cast<int>(ids.size()));
  for (size_t c = 0; c < ids.size(); ++c) out.col(int(c)) = a.col(ids[c]);
  return out;
}

// Distance and relative-angle spread of frames j and q over the images both are seen in.
struct SharedStats {
  int shared = 0;
  double d_std = 0, circ_std = 0;
};
SharedStats shared_stats(const PlanarPoses& p, int j, int q) {
  SharedStats s;
  double sd = 0, sd2 = 0, sc = 0, ss = 0;
  for (int m = 0; m < p.n_images(); ++m) {
    if (!std::isfinite(p.x(m, j)) || !std::isfinite(p.x(m, q))) continue;
    const double d = std::hypot(p.x(m, j) - p.x(m, q), p.y(m, j) - p.y(m, q));
    const double r = wrap_angle(p.theta(m, j) - p.theta(m, q));
    sd += d;
    sd2 += d * d;
    sc += std::cos(r);
    ss += std::sin(r);
    ++s.shared;
  }
  if (s.shared == 0) return s;
  const double dm = sd / s.shared, R = std::min(1.0, std::hypot(sc, ss) / s.shared);
  s.d_std = std::sqrt(std::max(0.0, sd2 / s.shared - dm * dm));
  s.circ_std = R > 0 ? std::sqrt(std::max(0.0, -2.0 * std::log(R))) : kPi;
  return s;
}

// The rules of the header on frames seen in every image.
FrameGroups group_complete(const PlanarPoses& poses, const Eigen::VectorXd& responses, const GroupOptions& o) {
  const int n = poses.n_frames();
  FrameGroups out;
  out.rule = o.rule;
  const PairStats s = pair_stats(poses, o);
  std::vector<char> redundant(s.a.size());
  std::vector<std::vector<int>> groups;
  if (o.rule == GroupRule::Tolerance) {
    const double max_angle = o.max_angle_std_deg * kPi / 180.0;
    for (size_t k = 0; k < redundant.size(); ++k)
      redundant[k] = s.d_std[k] <= o.max_distance_std_m && s.circ_std[k] <= max_angle;
    groups = components(n, s, redundant, responses);
  } else {
    // Integer steps: accumulating 0.01 in floating point would skip or repeat the last epsilon.
    const int steps = static_cast<int>(std::floor((o.eps_max - o.eps_start) / o.eps_step + 1e-9));
    for (int step = 0; step <= steps; ++step) {
      const double eps = o.eps_start + step * o.eps_step;
      for (size_t k = 0; k < redundant.size(); ++k)
        redundant[k] = s.d_std[k] <= eps * s.d_mean[k] && s.abs_std[k] <= eps * s.abs_mean[k];
      groups = components(n, s, redundant, responses);
      out.epsilon = eps;
      if (static_cast<int>(groups.size()) <= o.max_leads) break;
    }
  }
  out.n_groups_found = static_cast<int>(groups.size());
  if (o.rule == GroupRule::Thesis && out.n_groups_found > o.max_leads) {
    groups.resize(o.max_leads);  // already ordered by lead response
    out.truncated = true;
  }

  out.group_of = Eigen::VectorXi::Constant(n, -1);
  out.parallax = o.parallax;
  out.heights_m = Eigen::VectorXd::Zero(n);
  std::vector<char> height_edge(n, 0);  // the frame is in a pair redundant only at a fitted height
  for (size_t k = 0; k < redundant.size(); ++k)
    if (redundant[k] && s.by_height[k]) height_edge[s.a[k]] = height_edge[s.b[k]] = 1;
  for (const auto& mem : groups)
    if (std::any_of(mem.begin(), mem.end(), [&](int f) { return height_edge[f]; })) fit_member_heights(out, poses, mem);
  const PlanarPoses at = at_heights(out, poses);
  for (const auto& mem : groups) append_group(out, at, mem);
  return out;
}

}  // namespace

FrameGroups group_frames(const PlanarPoses& poses, const Eigen::VectorXd& responses, const GroupOptions& o) {
  const int M = poses.n_images(), n = poses.n_frames();
  if (M < 2) throw InvalidInput("grouping needs poses from at least 2 demonstrations, got " + std::to_string(M));
  if (poses.y.rows() != M || poses.y.cols() != n || poses.theta.rows() != M || poses.theta.cols() != n)
    throw InvalidInput("poses: x, y and theta must all be (M, n)");
  if (responses.size() != n)
    throw InvalidInput("responses: expected " + std::to_string(n) + " values (one per frame), got " +
                       std::to_string(responses.size()));
  for (int i = 0; i < n; ++i) {
    int seen = 0;
    for (int m = 0; m < M; ++m) {
      const bool fx = std::isfinite(poses.x(m, i)), fy = std::isfinite(poses.y(m, i)), ft = std::isfinite(poses.theta(m, i));
      const bool nx = std::isnan(poses.x(m, i)), ny = std::isnan(poses.y(m, i)), nt = std::isnan(poses.theta(m, i));
      if (!((fx && fy && ft) || (nx && ny && nt)))
        throw InvalidInput("poses of frame " + std::to_string(i) + " in image " + std::to_string(m) +
                           ": x, y and theta must be finite, or all NaN where the frame is not seen");
      seen += fx;
    }
    if (seen < 2)
      throw InvalidInput("frame " + std::to_string(i) + " is seen in " + std::to_string(seen) +
                         " image(s); grouping needs every frame in two at least");
  }
  if (!responses.allFinite()) throw InvalidInput("responses must be finite");
  if (o.max_leads < 1) throw InvalidInput("max_leads must be >= 1");
  if (o.rule == GroupRule::Tolerance && !(o.max_distance_std_m >= 0 && o.max_angle_std_deg >= 0))
    throw InvalidInput("tolerances must be >= 0");
  if (!(std::isfinite(o.parallax.x) && std::isfinite(o.parallax.y) && std::isfinite(o.parallax.height) &&
        o.parallax.height >= 0))
    throw InvalidInput("parallax: the camera centre must be finite and its height above the plane >= 0 (0: none)");
  if (o.rule == GroupRule::Thesis && !(o.eps_start > 0 && o.eps_step > 0 && o.eps_max >= o.eps_start))
    throw InvalidInput("thesis rule: need 0 < eps_start <= eps_max and eps_step > 0");

  std::vector<int> complete, partial;
  for (int i = 0; i < n; ++i)
    (poses.x.col(i).array().isFinite().all() ? complete : partial).push_back(i);
  if (partial.empty()) return group_complete(poses, responses, o);

  // The complete frames alone, as if the others were not there; then ids back to all frames.
  PlanarPoses sub{columns(poses.x, complete), columns(poses.y, complete), columns(poses.theta, complete)};
  Eigen::VectorXd sub_responses(static_cast<int>(complete.size()));
  for (size_t c = 0; c < complete.size(); ++c) sub_responses[int(c)] = responses[complete[c]];
  FrameGroups out = group_complete(sub, sub_responses, o);
  for (auto& mem : out.members)
    for (int& f : mem) f = complete[f];
  for (int& f : out.leads) f = complete[f];
  Eigen::VectorXi group_of = Eigen::VectorXi::Constant(n, -1);
  Eigen::VectorXd heights = Eigen::VectorXd::Zero(n);
  for (size_t c = 0; c < complete.size(); ++c) {
    group_of[complete[c]] = out.group_of[int(c)];
    heights[complete[c]] = out.heights_m[int(c)];
  }
  out.group_of = group_of;
  out.heights_m = heights;
  if (o.rule == GroupRule::Thesis) return out;

  const double max_angle = o.max_angle_std_deg * kPi / 180.0;
  std::vector<char> height_edge(n, 0);  // as in group_complete
  const auto redundant = [&](int j, int q, bool mark) {
    const SharedStats st = shared_stats(poses, j, q);
    if (st.shared < 2 || st.circ_std > max_angle) return false;
    if (st.d_std <= o.max_distance_std_m) return true;
    if (!o.parallax.active() || fit_height(poses, j, q, o.parallax).d_std > o.max_distance_std_m) return false;
    if (mark) height_edge[j] = height_edge[q] = 1;
    return true;
  };
  const int P = static_cast<int>(partial.size());
  DisjointSets sets(P);
  for (int a = 0; a < P; ++a)
    for (int b = a + 1; b < P; ++b)
      if (redundant(partial[a], partial[b], true)) sets.join(a, b);
  std::vector<char> known(P, 0);  // on an object that has a complete frame
  for (int a = 0; a < P; ++a)
    for (int c : complete)
      if (redundant(partial[a], c, false)) {
        known[a] = 1;
        break;
      }
  std::vector<std::vector<int>> by_root(P);
  for (int a = 0; a < P; ++a) by_root[sets.find(a)].push_back(a);
  std::vector<std::vector<int>> groups;
  for (const auto& g : by_root) {
    if (g.empty() || std::any_of(g.begin(), g.end(), [&](int a) { return known[a]; })) continue;
    std::vector<int> mem;
    for (int a : g) mem.push_back(partial[a]);
    std::stable_sort(mem.begin(), mem.end(), [&](int i, int j) { return responses[i] > responses[j]; });
    // Connected through others, a member may share fewer than two images with the lead.
    const int lead = mem[0];
    mem.erase(std::remove_if(mem.begin() + 1, mem.end(),
                             [&](int f) { return shared_stats(poses, lead, f).shared < 2; }),
              mem.end());
    groups.push_back(std::move(mem));
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [&](const auto& g, const auto& h) { return responses[g[0]] > responses[h[0]]; });
  for (const auto& mem : groups)
    if (std::any_of(mem.begin(), mem.end(), [&](int f) { return height_edge[f]; })) fit_member_heights(out, poses, mem);
  const PlanarPoses at = at_heights(out, poses);
  for (const auto& mem : groups) append_group(out, at, mem);
  out.n_groups_found = out.n_groups();
  return out;
}

}  // namespace genlfd::vision
