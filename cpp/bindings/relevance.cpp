// Bindings of the relevant-frame searches (relevance.hpp). Conversion only: numpy paths are (T, O),
// subsets are sequences of frame indices.
#include <pybind11/stl.h>

#include "common.hpp"
#include "genlfd/errors.hpp"
#include "genlfd/relevance.hpp"

namespace genlfd::bindings {
namespace {

std::vector<int> subset_arg(py::handle obj) {
  if (py::isinstance<py::str>(obj) || !py::isinstance<py::sequence>(obj))
    throw InvalidInput("subset: expected a sequence of frame indices");
  std::vector<int> out;
  py::object index = py::module_::import("operator").attr("index");
  for (py::handle v : py::reinterpret_borrow<py::sequence>(obj)) {
    if (py::isinstance<py::bool_>(v)) throw InvalidInput("subset: expected integer frame indices, got a bool");
    try {
      out.push_back(index(v).cast<int>());  // numpy integers too, but not floats
    } catch (const py::error_already_set&) {
      throw InvalidInput("subset: expected integer frame indices, got " +
                         std::string(py::str(py::type::of(v).attr("__name__"))));
    } catch (const py::cast_error&) {
      throw InvalidInput("subset: frame index out of the int range");
    }
  }
  return out;
}

py::array_t<double> outputs_array(const Eigen::MatrixXd& m) {  // (O x T) -> (T, O)
  return to_array(m.data(), {m.cols(), m.rows()});
}

py::array_t<double> vector_array(const Eigen::VectorXd& v) { return to_array(v.data(), {v.size()}); }

py::array_t<long long> index_rows(const std::vector<std::vector<int>>& rows, py::ssize_t width) {
  py::array_t<long long> out({static_cast<py::ssize_t>(rows.size()), width});
  auto w = out.mutable_unchecked<2>();
  for (size_t i = 0; i < rows.size(); ++i)
    for (py::ssize_t j = 0; j < width; ++j) w(i, j) = rows[i][j];
  return out;
}

}  // namespace

void bind_relevance(py::module_& m) {
  // RelevanceOptions' own defaults (relevance.hpp), written once; genlfd.RelevantFrameSearch reads RELEVANCE_DEFAULTS.
  static const RelevanceOptions kRel;
  py::dict rel;
  rel["n_relevant"] = kRel.n_relevant;
  rel["exploration"] = kRel.exploration;
  rel["reward_slope"] = kRel.reward_slope;
  rel["update"] = to_string(kRel.update);
  rel["random_state"] = kRel.random_state;
  m.attr("RELEVANCE_DEFAULTS") = rel;
  py::class_<SubsetReproducer>(m, "SubsetReproducer", R"doc(Reproductions of the training demonstrations with any subset of frames.

Each frame's GMR and world Gaussians are computed once per demonstration; a subset then costs one
product of Gaussians per time step. Use genlfd.relevance.SubsetReproducer (accepts genlfd.TPGMM).
)doc")
      .def(py::init([](const TPGMM& model, py::handle demos) { return SubsetReproducer(model, demos_of(demos, "demonstrations")); }),
           py::arg("model"), py::arg("demonstrations"))
      .def_property_readonly("n_frames", &SubsetReproducer::n_frames)
      .def_property_readonly("n_demos", &SubsetReproducer::n_demos)
      .def_property_readonly("n_outputs", &SubsetReproducer::n_outputs)
      .def("reproduce", [](const SubsetReproducer& r, int i, py::handle subset) {
        return outputs_array(r.reproduce(i, subset_arg(subset)));
      }, py::arg("demo"), py::arg("subset"), "World means (T, O) of demonstration `demo` with `subset`.")
      .def("cost", [](const SubsetReproducer& r, int i, py::handle subset) { return r.cost(i, subset_arg(subset)); },
           py::arg("demo"), py::arg("subset"), "Mean x-y distance to the demonstrated path, metres.")
      .def("mean_cost", [](const SubsetReproducer& r, py::handle subset) { return r.mean_cost(subset_arg(subset)); },
           py::arg("subset"))
      .def("importance", [](const SubsetReproducer& r) { return vector_array(r.importance()); });

  py::class_<RelevanceResult>(m, "RelevanceResult", "What a relevant-frame search found.")
      .def_property_readonly("relevant", [](const RelevanceResult& r) { return r.relevant; })
      .def_property_readonly("policy", [](const RelevanceResult& r) { return vector_array(r.policy); })
      .def_property_readonly("cost", [](const RelevanceResult& r) { return r.cost; })
      .def_property_readonly("n_reproductions", [](const RelevanceResult& r) { return r.n_reproductions; })
      .def_property_readonly("frame_scores", [](const RelevanceResult& r) { return vector_array(r.frame_scores); })
      .def_property_readonly("cost_history", [](const RelevanceResult& r) {
        return to_array(r.cost_history.data(), {static_cast<py::ssize_t>(r.cost_history.size())});
      })
      .def_property_readonly("chosen_history", [](const RelevanceResult& r) {
        return index_rows(r.chosen_history, r.relevant.size());
      })
      .def_property_readonly("demo_history", [](const RelevanceResult& r) {
        py::array_t<long long> out(static_cast<py::ssize_t>(r.demo_history.size()));
        std::copy(r.demo_history.begin(), r.demo_history.end(), out.mutable_data());
        return out;
      })
      .def_property_readonly("delta_history", [](const RelevanceResult& r) {  // (n_iter, P)
        return to_array(r.delta_history.data(), {r.delta_history.cols(), r.delta_history.rows()});
      })
      .def_property_readonly("policy_history", [](const RelevanceResult& r) {  // (n_updates + 1, P)
        return to_array(r.policy_history.data(), {r.policy_history.cols(), r.policy_history.rows()});
      })
      .def_property_readonly("subsets", [](const RelevanceResult& r) { return index_rows(r.subsets, r.relevant.size()); })
      .def_property_readonly("subset_costs", [](const RelevanceResult& r) {
        return to_array(r.subset_costs.data(), {static_cast<py::ssize_t>(r.subset_costs.size())});
      });

  m.def("search_relevant_rl", [](const SubsetReproducer& rep, int n_relevant, double exploration, double reward_slope,
                                 int n_iter, int period, const std::string& update, long long random_state) {
    RelevanceOptions o;
    o.n_relevant = n_relevant;
    o.exploration = exploration;
    o.reward_slope = reward_slope;
    o.n_iter = n_iter;
    o.period = period;
    o.update = relevance_update_from_string(update);
    o.random_state = seed_of(random_state);
    py::gil_scoped_release release;
    return search_relevant_rl(rep, o);
  }, py::arg("reproducer"), py::arg("n_relevant") = kRel.n_relevant, py::arg("exploration") = kRel.exploration,
     py::arg("reward_slope") = kRel.reward_slope, py::arg("n_iter") = kRel.n_iter, py::arg("period") = kRel.period,
     py::arg("update") = to_string(kRel.update), py::arg("random_state") = static_cast<long long>(kRel.random_state));
  m.def("search_relevant_exhaustive", [](const SubsetReproducer& rep, int n_relevant, long long max_subsets) {
    if (max_subsets < 1) throw InvalidInput("max_subsets must be at least 1, got " + std::to_string(max_subsets));
    py::gil_scoped_release release;
    return search_relevant_exhaustive(rep, n_relevant, static_cast<std::uint64_t>(max_subsets));
  }, py::arg("reproducer"), py::arg("n_relevant") = 2, py::arg("max_subsets") = 5000);
  m.def("search_relevant_importance", [](const SubsetReproducer& rep, int n_relevant) {
    return search_relevant_importance(rep, n_relevant);
  }, py::arg("reproducer"), py::arg("n_relevant") = 2);
  py::class_<NRelevantChoice>(m, "NRelevantChoice", "How many relevant frames a task needs, and which.")
      .def_readonly("n_relevant", &NRelevantChoice::n_relevant)
      .def_readonly("relevant", &NRelevantChoice::relevant)
      .def_readonly("costs", &NRelevantChoice::costs)
      .def_readonly("subsets", &NRelevantChoice::subsets)
      .def_readonly("exhaustive", &NRelevantChoice::exhaustive);
  m.def("choose_n_relevant", [](const SubsetReproducer& rep, int max_relevant, double tolerance, long long max_subsets,
                                const std::string& update, long long random_state) {
    if (max_subsets < 1) throw InvalidInput("max_subsets must be at least 1, got " + std::to_string(max_subsets));
    RelevanceOptions o;
    o.update = relevance_update_from_string(update);
    o.random_state = seed_of(random_state);
    py::gil_scoped_release release;
    return choose_n_relevant(rep, max_relevant, tolerance, static_cast<std::uint64_t>(max_subsets), o);
  }, py::arg("reproducer"), py::arg("max_relevant") = 4, py::arg("tolerance") = 0.3, py::arg("max_subsets") = 5000,
     py::arg("update") = to_string(kRel.update), py::arg("random_state") = static_cast<long long>(kRel.random_state));
  m.def("n_subsets", &n_subsets, py::arg("n"), py::arg("k"), "C(n, k), saturating at 2**64 - 1.");
  m.def("reproduce_subset", [](const TPGMM& model, py::handle subset, py::handle frames, py::handle t) {
    // An unfitted model has no time grid; any t will do, as reproduce_subset refuses the model.
    Eigen::RowVectorXd tt = Eigen::RowVectorXd::Zero(1);
    if (!t.is_none())
      tt = times_of(t, "t");
    else if (model.fitted())
      tt = model.time_grid();
    const Reproduction r = reproduce_subset(model, subset_arg(subset), frames_of(frames, "frames"), tt);
    return reproduction_tuple(r.means, r.covariances);
  }, py::arg("model"), py::arg("subset"), py::arg("frames"), py::arg("t") = py::none());
}

}  // namespace genlfd::bindings
