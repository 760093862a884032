// The ring model file: the core TP-GMM JSON (model_io.hpp) plus a versioned "rings" section. A
// ring file therefore also loads as a plain TP-GMM.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "genlfd/errors.hpp"
#include "genlfd/model_io.hpp"
#include "genlfd/ring_tpgmm.hpp"

namespace genlfd {
namespace {

using json = nlohmann::json;

json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// A D-dimensional GMM as {"priors": [K], "means": [K x D], "covariances": [K x D x D]}.
json gmm_json(const GMM& g) {
  const Eigen::Index D = g.means.rows();
  json j;
  j["priors"] = std::vector<double>(g.priors.data(), g.priors.data() + g.priors.size());
  json means = json::array(), covs = json::array();
  for (Eigen::Index k = 0; k < g.means.cols(); ++k) {
    means.push_back(std::vector<double>(g.means.col(k).data(), g.means.col(k).data() + D));
    json c = json::array();
    for (Eigen::Index a = 0; a < D; ++a) {
      json row = json::array();
      for (Eigen::Index b = 0; b < D; ++b) row.push_back(g.covariances(a, D * k + b));
      c.push_back(row);
    }
    covs.push_back(c);
  }
  j["means"] = means;
  j["covariances"] = covs;
  return j;
}

struct Reader {
  std::string source;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw ModelFormatError(source + ": rings." + where + ": " + what);
  }
  const json& key(const json& obj, const std::string& where, const char* name) const {
    if (!obj.is_object()) fail(where, "expected an object");
    auto it = obj.find(name);
    if (it == obj.end()) fail(where, std::string("missing key '") + name + "'");
    return *it;
  }
  double number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "expected a finite number, got " + std::string(v.type_name()));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(where, "is not finite");
    return x;
  }
  const json& array(const json& v, const std::string& where, long long n = -1) const {
    if (!v.is_array()) fail(where, "expected an array");
    if (n >= 0 && static_cast<long long>(v.size()) != n)
      fail(where, "expected " + std::to_string(n) + " entries, got " + std::to_string(v.size()));
    return v;
  }
  bool boolean(const json& v, const std::string& where) const {
    if (!v.is_boolean()) fail(where, "expected true or false");
    return v.get<bool>();
  }
};

// A D-dimensional GMM whose dimension 1 is a radius (rings: (t, r); directions: (t, r, c, s)).
GMM gmm_from_json(const Reader& r, const json& j, const std::string& where, int D) {
  const json& pr = r.array(r.key(j, where, "priors"), where + ".priors");
  const long long K = static_cast<long long>(pr.size());
  if (K < 1) r.fail(where + ".priors", "needs at least one component");
  const json& mu = r.array(r.key(j, where, "means"), where + ".means", K);
  const json& cv = r.array(r.key(j, where, "covariances"), where + ".covariances", K);
  GMM g;
  g.priors.resize(K);
  g.means.resize(D, K);
  g.covariances.resize(D, D * K);
  for (long long k = 0; k < K; ++k) {
    const std::string wk = where + "[" + std::to_string(k) + "]";
    g.priors(k) = r.number(pr[k], where + ".priors" + wk);
    const json& m = r.array(mu[k], wk + ".mean", D);
    for (int a = 0; a < D; ++a) {
      if (a == 1 && (!m[1].is_number() || !std::isfinite(m[1].get<double>()) || m[1].get<double>() < 0))
        r.fail(wk + ".mean.r", "the mean radius must be a finite number >= 0 (negative or NaN radii are invalid)");
      g.means(a, k) = r.number(m[a], wk + ".mean");
    }
    const json& c = r.array(cv[k], wk + ".covariance", D);
    for (int a = 0; a < D; ++a) {
      const json& row = r.array(c[a], wk + ".covariance", D);
      for (int b = 0; b < D; ++b) g.covariances(a, D * k + b) = r.number(row[b], wk + ".covariance");
    }
  }
  return g;
}

RingModel ring_from_json(const Reader& r, const json& j, const std::string& where) {
  GMM g = gmm_from_json(r, j, where, 2);
  try {
    return RingModel(std::move(g));
  } catch (const InvalidInput& e) {
    r.fail(where, e.what());
  }
}

DirectionModel direction_from_json(const Reader& r, const json& j, const std::string& where) {
  GMM g = gmm_from_json(r, j, where, 4);
  try {
    return DirectionModel(std::move(g));
  } catch (const InvalidInput& e) {
    r.fail(where, e.what());
  }
}

}  // namespace

std::string ring_model_to_json(const RingTPGMM& model) {
  if (!model.fitted()) throw NotFittedError("save: the ring model is not fitted yet; call fit() first");
  json j = json::parse(model_to_json(model.model()));
  const RingTPGMMOptions& o = model.options();
  json rs;
  rs["format"] = kRingSectionName;
  rs["version"] = kRingSectionVersion;
  rs["olf_options"] = {{"eigen_ratio", o.olf.eigen_ratio}, {"angle", o.olf.angle}, {"coverage", o.olf.coverage}};
  rs["classify_smoothing"] = o.classify_smoothing;
  rs["ring_frames"] = to_string(o.ring_frames);
  rs["side_rule"] = to_string(o.side_rule);
  rs["of_point"] = to_string(o.of_point);
  rs["ring_rule"] = to_string(o.ring_rule);
  rs["direction_estimate"] = to_string(o.direction_estimate);
  rs["n_demonstrations"] = model.n_demonstrations();
  rs["ring_components"] = o.ring_components;
  json flags = json::array();
  for (bool f : model.olf_flags()) flags.push_back(f);
  rs["olf_flags"] = flags;
  json rings = json::array();
  for (const auto& [p, ring] : model.ring_models()) {
    json r = gmm_json(ring.gmm());
    r["frame"] = p;
    rings.push_back(r);
  }
  rs["ring_models"] = rings;
  json dirs = json::array();
  for (const auto& [pq, d] : model.direction_models()) {
    json r = gmm_json(d.gmm());
    r["frame"] = pq.first;
    r["reference"] = pq.second;
    dirs.push_back(r);
  }
  rs["direction_models"] = dirs;
  json diag = json::array();
  for (const FrameDiagnostics& f : model.diagnostics()) {
    json comps = json::array();
    for (const ComponentDiagnostics& c : f.components)
      comps.push_back({{"eigen_ratio", finite_or_null(c.eigen_ratio)}, {"angle", finite_or_null(c.angle)},
                       {"covers_all", c.covers_all}, {"narrow", c.narrow}, {"aligned", c.aligned}});
    diag.push_back({{"olf", f.olf}, {"components", comps}});
  }
  if (!model.diagnostics().empty()) rs["diagnostics"] = diag;  // hand-made models have none
  if (o.side_rule == SideRule::MajorityVote) {
    json votes = json::array();
    for (const auto& [pq, v] : model.side_votes())
      votes.push_back({{"frames", {pq.first, pq.second}}, {"signs", std::vector<int>(v.data(), v.data() + v.size())}});
    rs["votes"] = votes;
  }
  j["rings"] = rs;
  return j.dump(1);
}

RingTPGMM ring_model_from_json(const std::string& text, const std::string& source) {
  TPGMM core = model_from_json(text, source);  // validates and rejects malformed JSON
  const json j = json::parse(text);
  Reader r{source};
  if (!j.contains("rings"))
    throw ModelFormatError(source + ": no 'rings' section; this is a plain TP-GMM file (load it with TPGMM.load)");
  const json& rs = j["rings"];
  if (!rs.is_object()) r.fail("", "expected an object");
  const json& fmt = r.key(rs, "section", "format");
  if (!fmt.is_string() || fmt.get<std::string>() != kRingSectionName)
    r.fail("format", std::string("expected '") + kRingSectionName + "'");
  const json& ver = r.key(rs, "section", "version");
  if (!ver.is_number_integer()) r.fail("version", "expected an integer");
  if (ver.get<long long>() > kRingSectionVersion)
    r.fail("version", "section version " + std::to_string(ver.get<long long>()) + " is newer than this genlfd supports (" +
                          std::to_string(kRingSectionVersion) + "); upgrade genlfd");
  if (ver.get<long long>() < 1) r.fail("version", "must be >= 1");

  RingTPGMMOptions o;
  o.tpgmm = core.options();
  const json& jo = r.key(rs, "section", "olf_options");
  o.olf.eigen_ratio = r.number(r.key(jo, "olf_options", "eigen_ratio"), "olf_options.eigen_ratio");
  o.olf.angle = r.number(r.key(jo, "olf_options", "angle"), "olf_options.angle");
  o.olf.coverage = r.number(r.key(jo, "olf_options", "coverage"), "olf_options.coverage");
  o.classify_smoothing = r.boolean(r.key(rs, "section", "classify_smoothing"), "classify_smoothing");
  const json& rc = r.key(rs, "section", "ring_components");
  if (!rc.is_number_integer()) r.fail("ring_components", "expected an integer");
  o.ring_components = rc.get<int>();
  const json& sr = r.key(rs, "section", "side_rule");
  if (!sr.is_string()) r.fail("side_rule", "expected a string");
  try {
    o.side_rule = side_rule_from_string(sr.get<std::string>());
    // Files written before of_point existed reproduce as they did then (GENLFD.md 7.1 as written).
    o.of_point = OFPoint::NearestMean;
    if (rs.contains("of_point")) {
      if (!rs["of_point"].is_string()) r.fail("of_point", "expected a string");
      o.of_point = of_point_from_string(rs["of_point"].get<std::string>());
    }
    // Version 1 predates the directed rings: its files reproduce by the point rule, as then.
    o.ring_rule = RingRule::Point;
    if (ver.get<long long>() >= 2) {
      const json& rr = r.key(rs, "section", "ring_rule");
      if (!rr.is_string()) r.fail("ring_rule", "expected a string");
      o.ring_rule = ring_rule_from_string(rr.get<std::string>());
    }
    // Before version 3 the direction was always taken as demonstrated.
    o.direction_estimate = DirectionEstimate::Demonstrated;
    if (ver.get<long long>() >= 3) {
      const json& de = r.key(rs, "section", "direction_estimate");
      if (!de.is_string()) r.fail("direction_estimate", "expected a string");
      o.direction_estimate = direction_estimate_from_string(de.get<std::string>());
    }
    // Before version 4 the thesis criteria alone chose which frames get rings.
    o.ring_frames = RingFrames::Thesis;
    if (ver.get<long long>() >= 4) {
      const json& rf = r.key(rs, "section", "ring_frames");
      if (!rf.is_string()) r.fail("ring_frames", "expected a string");
      o.ring_frames = ring_frames_from_string(rf.get<std::string>());
    }
    o.validate();
  } catch (const InvalidInput& e) {
    r.fail("options", e.what());
  }

  const int P = core.n_frames();
  const json& jf = r.array(r.key(rs, "section", "olf_flags"), "olf_flags", P);
  std::vector<bool> flags(P);
  for (int p = 0; p < P; ++p) flags[p] = r.boolean(jf[p], "olf_flags[" + std::to_string(p) + "]");

  std::map<int, RingModel> rings;
  const json& jr = r.array(r.key(rs, "section", "ring_models"), "ring_models");
  for (std::size_t i = 0; i < jr.size(); ++i) {
    const std::string w = "ring_models[" + std::to_string(i) + "]";
    const json& fr = r.key(jr[i], w, "frame");
    if (!fr.is_number_integer() || fr.get<long long>() < 0 || fr.get<long long>() >= P)
      r.fail(w + ".frame", "must name a frame 0.." + std::to_string(P - 1));
    const int p = static_cast<int>(fr.get<long long>());
    if (rings.count(p)) r.fail(w + ".frame", "frame " + std::to_string(p) + " has two ring models");
    rings.emplace(p, ring_from_json(r, jr[i], w));
  }
  for (int p = 0; p < P; ++p)
    if (flags[p] && !rings.count(p))
      r.fail("olf_flags[" + std::to_string(p) + "]", "frame " + std::to_string(p) + " is flagged OLF but has no ring model");

  DirectionModels directions;
  if (ver.get<long long>() >= 2) {
    const json& jd = r.array(r.key(rs, "section", "direction_models"), "direction_models");
    for (std::size_t i = 0; i < jd.size(); ++i) {
      const std::string w = "direction_models[" + std::to_string(i) + "]";
      int pq[2];
      const char* names[2] = {"frame", "reference"};
      for (int a = 0; a < 2; ++a) {
        const json& fr = r.key(jd[i], w, names[a]);
        if (!fr.is_number_integer() || fr.get<long long>() < 0 || fr.get<long long>() >= P)
          r.fail(w + "." + names[a], "must name a frame 0.." + std::to_string(P - 1));
        pq[a] = static_cast<int>(fr.get<long long>());
      }
      if (pq[0] == pq[1]) r.fail(w + ".reference", "must differ from the frame");
      if (directions.count({pq[0], pq[1]}))
        r.fail(w, "frames (" + std::to_string(pq[0]) + ", " + std::to_string(pq[1]) + ") have two direction models");
      directions.emplace(std::make_pair(pq[0], pq[1]), direction_from_json(r, jd[i], w));
    }
  }

  int n_demonstrations = 0;
  if (ver.get<long long>() >= 3) {
    const json& nd = r.key(rs, "section", "n_demonstrations");
    if (!nd.is_number_integer() || nd.get<long long>() < 0 || nd.get<long long>() > 1000000)
      r.fail("n_demonstrations", "expected the number of training demonstrations, an integer >= 0");
    n_demonstrations = static_cast<int>(nd.get<long long>());
  }

  std::vector<FrameDiagnostics> diag;
  if (rs.contains("diagnostics")) {
    const json& jd = r.array(rs["diagnostics"], "diagnostics", P);
    for (int p = 0; p < P; ++p) {
      FrameDiagnostics f;
      const std::string w = "diagnostics[" + std::to_string(p) + "]";
      f.olf = r.boolean(r.key(jd[p], w, "olf"), w + ".olf");
      const json& jc = r.array(r.key(jd[p], w, "components"), w + ".components");
      for (const json& c : jc) {
        ComponentDiagnostics d;
        const json& er = r.key(c, w, "eigen_ratio");
        d.eigen_ratio = er.is_null() ? std::numeric_limits<double>::infinity() : r.number(er, w + ".eigen_ratio");
        const json& an = r.key(c, w, "angle");
        d.angle = an.is_null() ? std::numeric_limits<double>::quiet_NaN() : r.number(an, w + ".angle");
        d.covers_all = r.boolean(r.key(c, w, "covers_all"), w + ".covers_all");
        d.narrow = r.boolean(r.key(c, w, "narrow"), w + ".narrow");
        d.aligned = r.boolean(r.key(c, w, "aligned"), w + ".aligned");
        f.components.push_back(d);
      }
      diag.push_back(f);
    }
  }
  SideVotes votes;
  if (rs.contains("votes")) {
    const json& jv = r.array(rs["votes"], "votes");
    for (std::size_t i = 0; i < jv.size(); ++i) {
      const std::string w = "votes[" + std::to_string(i) + "]";
      const json& fr = r.array(r.key(jv[i], w, "frames"), w + ".frames", 2);
      const json& sg = r.array(r.key(jv[i], w, "signs"), w + ".signs", core.time_grid().size());
      if (!fr[0].is_number_integer() || !fr[1].is_number_integer()) r.fail(w + ".frames", "expected two frame indices");
      Eigen::VectorXi v(sg.size());
      for (std::size_t k = 0; k < sg.size(); ++k) {
        if (!sg[k].is_number_integer() || std::abs(sg[k].get<long long>()) > 1) r.fail(w + ".signs", "expected -1, 0 or 1");
        v(k) = static_cast<int>(sg[k].get<long long>());
      }
      votes[{fr[0].get<int>(), fr[1].get<int>()}] = v;
    }
  }
  try {
    return RingTPGMM::from_parts(o, std::move(core), std::move(flags), std::move(rings), std::move(diag), std::move(votes),
                                std::move(directions), n_demonstrations);
  } catch (const InvalidInput& e) {
    r.fail("parts", e.what());
  }
}

void save_ring_model(const RingTPGMM& model, const std::string& path) {
  write_file_atomically(path, ring_model_to_json(model) + '\n');
}

RingTPGMM load_ring_model(const std::string& path) { return ring_model_from_json(read_model_file(path), path); }

}  // namespace genlfd
