// Bindings of the ring area: OLF identifier, radius models, ring geometry and RingTPGMM.
// Conversion only; numpy arrays are (T, D), one row per step.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "genlfd/anchor.hpp"
#include "genlfd/errors.hpp"
#include "genlfd/ring_geometry.hpp"
#include "genlfd/ring_model.hpp"
#include "genlfd/ring_tpgmm.hpp"

namespace genlfd::bindings {
namespace {

py::tuple reproduction_arrays(const Reproduction& r) {
  const py::ssize_t O = r.means.rows(), T = r.means.cols();
  return py::make_tuple(to_array(r.means.data(), {T, O}), to_array(r.covariances.data(), {T, O, O}));
}

Eigen::RowVectorXd times(py::handle t, const Eigen::RowVectorXd& fallback) {
  if (t.is_none()) return fallback;
  CArray a = as_array(t, "t");
  check_shape(a, "t", {-1}, "(T,)");
  if (a.shape(0) < 1) throw InvalidInput("t: expected at least one time, got none");
  return Eigen::Map<const Eigen::RowVectorXd>(a.data(), a.shape(0));
}

py::list diagnostics_list(const std::vector<FrameDiagnostics>& diag) {
  py::list out;
  for (const FrameDiagnostics& f : diag) {
    py::list comps;
    for (const ComponentDiagnostics& c : f.components) {
      py::dict d;
      d["eigen_ratio"] = c.eigen_ratio;
      d["angle"] = c.angle;
      d["covers_all"] = c.covers_all;
      d["narrow"] = c.narrow;
      d["aligned"] = c.aligned;
      d["oriented"] = c.oriented();
      comps.append(d);
    }
    py::dict fd;
    fd["olf"] = f.olf;
    fd["components"] = comps;
    out.append(fd);
  }
  return out;
}

py::tuple gmm_arrays(const GMM& g) {
  const py::ssize_t K = g.priors.size();
  py::array_t<double> covs({K, py::ssize_t(2), py::ssize_t(2)});
  for (py::ssize_t k = 0; k < K; ++k)
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) covs.mutable_at(k, a, b) = g.covariances(a, 2 * k + b);
  const Eigen::MatrixXd mt = g.means.transpose();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m = mt;
  return py::make_tuple(to_array(g.priors.data(), {K}), to_array(m.data(), {K, py::ssize_t(2)}), covs);
}

RingModel ring_from_arrays(py::handle priors, py::handle means, py::handle covs) {
  CArray a = as_array(priors, "priors"), b = as_array(means, "means"), c = as_array(covs, "covariances");
  check_shape(a, "priors", {-1}, "(K,)");
  const py::ssize_t K = a.shape(0);
  check_shape(b, "means", {K, 2}, "(K, 2) rows (t, r)", true);
  check_shape(c, "covariances", {K, 2, 2}, "(K, 2, 2)");
  GMM g;
  g.priors = Eigen::Map<const Eigen::VectorXd>(a.data(), K);
  g.means.resize(2, K);
  g.covariances.resize(2, 2 * K);
  for (py::ssize_t k = 0; k < K; ++k) {
    g.means(0, k) = b.at(k, 0);
    g.means(1, k) = b.at(k, 1);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) g.covariances(i, 2 * k + j) = c.at(k, i, j);
  }
  return RingModel(std::move(g));
}

py::tuple gmm_arrays_nd(const GMM& g) {
  const py::ssize_t K = g.priors.size(), D = g.means.rows();
  py::array_t<double> covs({K, D, D});
  py::array_t<double> means({K, D});
  for (py::ssize_t k = 0; k < K; ++k)
    for (py::ssize_t a = 0; a < D; ++a) {
      means.mutable_at(k, a) = g.means(a, k);
      for (py::ssize_t b = 0; b < D; ++b) covs.mutable_at(k, a, b) = g.covariances(a, D * k + b);
    }
  return py::make_tuple(to_array(g.priors.data(), {K}), means, covs);
}

DirectionModel direction_from_arrays(py::handle priors, py::handle means, py::handle covs) {
  CArray a = as_array(priors, "priors"), b = as_array(means, "means"), c = as_array(covs, "covariances");
  check_shape(a, "priors", {-1}, "(K,)");
  const py::ssize_t K = a.shape(0);
  check_shape(b, "means", {K, 4}, "(K, 4) rows (t, r, c, s)", true);
  check_shape(c, "covariances", {K, 4, 4}, "(K, 4, 4)");
  GMM g;
  g.priors = Eigen::Map<const Eigen::VectorXd>(a.data(), K);
  g.means.resize(4, K);
  g.covariances.resize(4, 4 * K);
  for (py::ssize_t k = 0; k < K; ++k)
    for (int i = 0; i < 4; ++i) {
      g.means(i, k) = b.at(k, i);
      for (int j = 0; j < 4; ++j) g.covariances(i, 4 * k + j) = c.at(k, i, j);
    }
  return DirectionModel(std::move(g));
}

RingTPGMMOptions ring_options(const TPGMM& tmpl, bool classify_smoothing, double eigen_ratio, double angle,
                              double coverage, const std::string& side_rule, int ring_components,
                              const std::string& of_point, const std::string& ring_rule,
                              const std::string& direction_estimate, const std::string& ring_frames) {
  RingTPGMMOptions o;
  o.ring_components = ring_components;
  o.tpgmm = tmpl.options();
  o.classify_smoothing = classify_smoothing;
  o.olf.eigen_ratio = eigen_ratio;
  o.olf.angle = angle;
  o.olf.coverage = coverage;
  o.side_rule = side_rule_from_string(side_rule);
  o.of_point = of_point_from_string(of_point);
  o.ring_rule = ring_rule_from_string(ring_rule);
  o.direction_estimate = direction_estimate_from_string(direction_estimate);
  o.ring_frames = ring_frames_from_string(ring_frames);
  o.validate();
  return o;
}

py::list turns_list(const std::vector<TurnEvidence>& evidence) {
  py::list out;
  for (const TurnEvidence& f : evidence) {
    py::list per_demo;
    for (size_t m = 0; m < f.demo_gain.size(); ++m) {
      py::dict d;
      d["gain"] = f.demo_gain[m];
      d["region"] = py::make_tuple(f.region_start[m], f.region_end[m]);
      per_demo.append(d);
    }
    py::dict fd;
    fd["olf"] = f.olf;
    fd["gain"] = f.gain;
    fd["noise"] = f.noise;
    fd["alternatives"] = f.alternatives;
    fd["demos"] = per_demo;
    out.append(fd);
  }
  return out;
}

Circle circle_of(py::handle centre, double radius, const char* name) {
  CArray a = as_array(centre, name);
  check_shape(a, name, {2}, "(2,)");
  return Circle{Eigen::Vector2d(a.at(0), a.at(1)), radius};
}

Eigen::Vector2d point_of(py::handle p, const char* name) {
  CArray a = as_array(p, name);
  check_shape(a, name, {2}, "(2,)");
  return Eigen::Vector2d(a.at(0), a.at(1));
}

py::tuple ring_point_tuple(const RingPoint& r) {
  return py::make_tuple(to_array(r.point.data(), {2}), r.distance, r.intersection);
}

}  // namespace

void bind_rings(py::module_& m) {
  // Every default is RingTPGMMOptions' own (ring_tpgmm.hpp); genlfd.RingTPGMM reads RING_DEFAULTS.
  static const RingTPGMMOptions kRing;
  py::dict ring_defaults;
  ring_defaults["classify_smoothing"] = kRing.classify_smoothing;
  ring_defaults["eigen_ratio"] = kRing.olf.eigen_ratio;
  ring_defaults["angle"] = kRing.olf.angle;
  ring_defaults["coverage"] = kRing.olf.coverage;
  ring_defaults["side_rule"] = to_string(kRing.side_rule);
  ring_defaults["of_point"] = to_string(kRing.of_point);
  ring_defaults["ring_rule"] = to_string(kRing.ring_rule);
  ring_defaults["direction_estimate"] = to_string(kRing.direction_estimate);
  ring_defaults["ring_frames"] = to_string(kRing.ring_frames);
  m.attr("RING_DEFAULTS") = ring_defaults;
  m.attr("SIDE_RULES") = py::make_tuple(to_string(SideRule::NearestPlain), to_string(SideRule::NearestPrevious),
                                        to_string(SideRule::LowerIndex), to_string(SideRule::MajorityVote));
  m.attr("OF_POINTS") = py::make_tuple(to_string(OFPoint::NearestMean), to_string(OFPoint::NearestPrevious));
  m.attr("RING_RULES") = py::make_tuple(to_string(RingRule::Directed), to_string(RingRule::Point));
  m.attr("DIRECTION_ESTIMATES") =
      py::make_tuple(to_string(DirectionEstimate::Demonstrated), to_string(DirectionEstimate::ChanceCorrected));
  m.attr("RING_FRAMES") = py::make_tuple(to_string(RingFrames::ThesisOrTurns), to_string(RingFrames::Thesis));
  m.def("chance_corrected_length", &chance_corrected_length, py::arg("mean_length"), py::arg("n_demonstrations"),
        "ring_direction.hpp chance_corrected_length: the chance-corrected length of a mean of M unit directions.");
  py::module_ g = m.def_submodule("ring_geometry", "Ring-to-point geometry (GENLFD.md section 7)");
  g.attr("RING_MIN_DISTANCE") = kRingMinDistance;
  g.def("nearest_on_ring_to_circle", [](py::handle c, double r, py::handle oc, double orad, py::handle hint, int side) {
    return ring_point_tuple(nearest_on_ring_to_circle(circle_of(c, r, "centre"), circle_of(oc, orad, "other_centre"),
                                                      SidePick{point_of(hint, "hint"), side}));
  }, py::arg("centre"), py::arg("radius"), py::arg("other_centre"), py::arg("other_radius"), py::arg("hint"),
     py::arg("side") = 0);
  g.def("nearest_on_ring_to_point", [](py::handle c, double r, py::handle target, py::handle hint) {
    return ring_point_tuple(nearest_on_ring_to_point(circle_of(c, r, "centre"), point_of(target, "target"),
                                                     point_of(hint, "hint")));
  }, py::arg("centre"), py::arg("radius"), py::arg("target"), py::arg("hint"));
  g.def("ring_normaliser", &ring_normaliser, py::arg("mu"), py::arg("sigma"));

  m.def("orientation_free_anchor", [](py::handle paths, py::handle poses, double floor, double turn) {
    CArray p = as_array(paths, "paths"), q = as_array(poses, "poses");
    check_shape(p, "paths", {-1, -1, 2}, "(M, T, 2) x-y per demonstration");
    check_shape(q, "poses", {p.shape(0), 3}, "(M, 3) rows (x, y, angle)");
    std::vector<Eigen::MatrixXd> xy(p.shape(0));
    std::vector<Eigen::Vector3d> pose(p.shape(0));
    for (py::ssize_t m = 0; m < p.shape(0); ++m) {
      xy[m].resize(p.shape(1), 2);
      for (py::ssize_t t = 0; t < p.shape(1); ++t) xy[m].row(t) << p.at(m, t, 0), p.at(m, t, 1);
      pose[m] << q.at(m, 0), q.at(m, 1), q.at(m, 2);
    }
    const Eigen::Vector2d c = orientation_free_anchor(xy, pose, floor, turn);
    return py::make_tuple(c.x(), c.y());
  }, py::arg("paths"), py::arg("poses"), py::arg("floor") = 1e-6, py::arg("turn") = 0.0872664626);

  m.def("identify_olf", [](const TPGMM& model, py::handle responsibilities, const std::vector<int>& demo_lengths,
                           double eigen_ratio, double angle, double coverage) {
    CArray g = as_array(responsibilities, "responsibilities");
    check_shape(g, "responsibilities", {-1, model.n_components()}, "(N, K)");
    const Eigen::MatrixXd gamma = matrix_from_rows(g);
    OLFOptions o;
    o.eigen_ratio = eigen_ratio;
    o.angle = angle;
    o.coverage = coverage;
    return diagnostics_list(identify_olf(model, gamma, demo_lengths, o));
  }, py::arg("model"), py::arg("responsibilities"), py::arg("demo_lengths"), py::arg("eigen_ratio") = kRing.olf.eigen_ratio,
     py::arg("angle") = kRing.olf.angle, py::arg("coverage") = kRing.olf.coverage);
  m.def("identify_olf_likelihood", [](const TPGMM& model, py::handle demos, py::handle responsibilities, int windows) {
    CArray g = as_array(responsibilities, "responsibilities");
    check_shape(g, "responsibilities", {-1, model.n_components()}, "(N, K)");
    const Eigen::MatrixXd gamma = matrix_from_rows(g);
    const auto ev = identify_olf_likelihood(model, demos_of(demos, "demonstrations"), gamma, windows);
    py::list out;
    for (const FrameEvidence& f : ev) {
      py::list comps;
      for (size_t k = 0; k < f.gain.size(); ++k) {
        py::dict d;
        d["gain"] = f.gain[k];
        d["share"] = f.share[k];
        d["oriented"] = f.share[k] >= 0.5 && f.gain[k] > f.threshold;
        comps.append(d);
      }
      py::dict fd;
      fd["olf"] = f.olf;
      fd["rotates"] = f.rotates;
      fd["noise"] = f.noise;
      fd["threshold"] = f.threshold;
      fd["components"] = comps;
      out.append(fd);
    }
    return out;
  }, py::arg("model"), py::arg("demonstrations"), py::arg("responsibilities"), py::arg("windows") = 0,
     "Held-out likelihood OLF criterion (olf.hpp identify_olf_likelihood): one dict per frame.");
  m.def("identify_olf_turns", [](const DataLayout& layout, py::handle demos) {
    return turns_list(identify_olf_turns(layout, demos_of(demos, "demonstrations")));
  }, py::arg("layout"), py::arg("demonstrations"),
     "Turns OLF criterion (olf.hpp identify_olf_turns): one dict per frame.");

  py::class_<RingTPGMM>(m, "RingTPGMMCore", "C++ ring TP-GMM; use genlfd.RingTPGMM.")
      .def(py::init([](const TPGMM& tmpl, bool classify_smoothing, double eigen_ratio, double angle, double coverage,
                       const std::string& side_rule, int ring_components, const std::string& of_point,
                       const std::string& ring_rule, const std::string& direction_estimate,
                       const std::string& ring_frames) {
             return RingTPGMM(ring_options(tmpl, classify_smoothing, eigen_ratio, angle, coverage, side_rule,
                                           ring_components, of_point, ring_rule, direction_estimate, ring_frames));
           }),
           py::arg("template"), py::arg("classify_smoothing") = kRing.classify_smoothing,
           py::arg("eigen_ratio") = kRing.olf.eigen_ratio, py::arg("angle") = kRing.olf.angle,
           py::arg("coverage") = kRing.olf.coverage, py::arg("side_rule") = to_string(kRing.side_rule),
           py::arg("ring_components") = kRing.ring_components, py::arg("of_point") = to_string(kRing.of_point),
           py::arg("ring_rule") = to_string(kRing.ring_rule),
           py::arg("direction_estimate") = to_string(kRing.direction_estimate),
           py::arg("ring_frames") = to_string(kRing.ring_frames))
      .def("fit", [](RingTPGMM& s, const std::vector<Demonstration>& demos, const DataLayout& layout,
                     const std::map<int, bool>& overrides) {
             py::gil_scoped_release release;  // as TPGMM.fit: the folds of genlfd.held_out.each_fold
             s.fit(demos, layout, overrides);
           },
           py::arg("demonstrations"), py::arg("layout"), py::arg("overrides") = std::map<int, bool>{})
      .def_static("from_parts", [](const TPGMM& model, bool classify_smoothing, double eigen_ratio, double angle,
                                   double coverage, const std::string& side_rule, int ring_components,
                                   const std::vector<bool>& flags, const std::map<int, py::tuple>& rings,
                                   const std::string& of_point, const std::string& ring_rule,
                                   const std::map<std::pair<int, int>, py::tuple>& directions,
                                   const std::string& direction_estimate, int n_demonstrations,
                                   const std::string& ring_frames) {
        std::map<int, RingModel> rm;
        for (const auto& [p, t] : rings) {
          if (t.size() != 3) throw InvalidInput("ring_models: expected (priors, means, covariances) per frame");
          rm.emplace(p, ring_from_arrays(t[0], t[1], t[2]));
        }
        DirectionModels dm;
        for (const auto& [pq, t] : directions) {
          if (t.size() != 3)
            throw InvalidInput("direction_models: expected (priors, means, covariances) per (frame, reference)");
          dm.emplace(pq, direction_from_arrays(t[0], t[1], t[2]));
        }
        return RingTPGMM::from_parts(ring_options(model, classify_smoothing, eigen_ratio, angle, coverage, side_rule,
                                                  ring_components, of_point, ring_rule, direction_estimate,
                                                  ring_frames),
                                     model, flags, std::move(rm), {}, {}, std::move(dm), n_demonstrations);
      }, py::arg("model"), py::arg("classify_smoothing"), py::arg("eigen_ratio"), py::arg("angle"),
         py::arg("coverage"), py::arg("side_rule"), py::arg("ring_components"), py::arg("olf_flags"),
         py::arg("ring_models"), py::arg("of_point") = to_string(kRing.of_point),
         py::arg("ring_rule") = to_string(kRing.ring_rule),
         py::arg("direction_models") = std::map<std::pair<int, int>, py::tuple>{},
         py::arg("direction_estimate") = to_string(kRing.direction_estimate), py::arg("n_demonstrations") = 0,
         py::arg("ring_frames") = to_string(kRing.ring_frames))
      .def_property_readonly("fitted", &RingTPGMM::fitted)
      .def_property_readonly("model", [](const RingTPGMM& s) { return s.model(); })
      .def_property_readonly("olf_flags", [](const RingTPGMM& s) { return std::vector<bool>(s.olf_flags()); })
      .def_property_readonly("diagnostics", [](const RingTPGMM& s) { return diagnostics_list(s.diagnostics()); })
      .def_property_readonly("turns_evidence", [](const RingTPGMM& s) { return turns_list(s.turns_evidence()); })
      .def_property_readonly("ring_frames", [](const RingTPGMM& s) { return to_string(s.options().ring_frames); })
      .def_property_readonly("ring_models", [](const RingTPGMM& s) {
        py::dict d;
        for (const auto& [p, r] : s.ring_models()) d[py::int_(p)] = gmm_arrays(r.gmm());
        return d;
      })
      .def_property_readonly("direction_models", [](const RingTPGMM& s) {
        py::dict d;
        for (const auto& [pq, m] : s.direction_models()) d[py::make_tuple(pq.first, pq.second)] = gmm_arrays_nd(m.gmm());
        return d;
      })
      .def_property("ring_rule", [](const RingTPGMM& s) { return to_string(s.options().ring_rule); },
                    [](RingTPGMM& s, const std::string& r) { s.set_ring_rule(ring_rule_from_string(r)); })
      .def_property("direction_estimate",
                    [](const RingTPGMM& s) { return to_string(s.options().direction_estimate); },
                    [](RingTPGMM& s, const std::string& e) {
                      s.set_direction_estimate(direction_estimate_from_string(e));
                    })
      .def_property_readonly("n_demonstrations", &RingTPGMM::n_demonstrations)
      .def_property("side_rule", [](const RingTPGMM& s) { return to_string(s.options().side_rule); },
                    [](RingTPGMM& s, const std::string& r) { s.set_side_rule(side_rule_from_string(r)); })
      .def_property("of_point", [](const RingTPGMM& s) { return to_string(s.options().of_point); },
                    [](RingTPGMM& s, const std::string& r) { s.set_of_point(of_point_from_string(r)); })
      .def("ring_predict", [](const RingTPGMM& s, int p, py::handle t) {
        auto it = s.ring_models().find(p);
        if (it == s.ring_models().end()) throw InvalidInput("frame " + std::to_string(p) + " has no ring model");
        Eigen::RowVectorXd mu, var;
        const Eigen::RowVectorXd tt = times(t, s.model().time_grid());
        it->second.predict(tt, mu, var);
        return py::make_tuple(to_array(mu.data(), {mu.size()}), to_array(var.data(), {var.size()}));
      }, py::arg("frame"), py::arg("t") = py::none())
      .def("ring_density", [](const RingTPGMM& s, int p, py::handle points, double t) {
        auto it = s.ring_models().find(p);
        if (it == s.ring_models().end()) throw InvalidInput("frame " + std::to_string(p) + " has no ring model");
        CArray a = as_array(points, "points");
        check_shape(a, "points", {-1, 2}, "(n, 2)");
        const Eigen::VectorXd d =
            it->second.density(Eigen::Map<const Eigen::Matrix2Xd>(a.data(), 2, a.shape(0)), t);
        return to_array(d.data(), {d.size()});
      }, py::arg("frame"), py::arg("points"), py::arg("t"))
      .def("reproduce", [](const RingTPGMM& s, const std::vector<Frame>& frames, py::handle t, bool rings) {
        if (!s.fitted()) throw NotFittedError("RingTPGMM.reproduce: not fitted");
        return reproduction_arrays(s.reproduce(frames, times(t, s.model().time_grid()), rings));
      }, py::arg("frames"), py::arg("t") = py::none(), py::arg("rings") = true)
      .def("save", [](const RingTPGMM& s, const std::string& path) { save_ring_model(s, path); }, py::arg("path"))
      .def_static("load", &load_ring_model, py::arg("path"))
      .def("to_json", &ring_model_to_json)
      .def_static("from_json", &ring_model_from_json, py::arg("text"), py::arg("source") = "model");
}

}  // namespace genlfd::bindings
