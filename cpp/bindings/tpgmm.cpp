// Bindings of the TP-GMM core: DataLayout, Frame, Demonstration, TPGMM, model files and the
// low-level Gaussian/GMR functions. Conversion only; numpy arrays are (T, D), one row per step.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "genlfd/errors.hpp"
#include "genlfd/gaussian.hpp"
#include "genlfd/gmr.hpp"
#include "genlfd/model_io.hpp"
#include "genlfd/tpgmm.hpp"

namespace genlfd::bindings {
namespace {

using Strings = std::vector<std::string>;

Strings strings_of(py::handle obj, const std::string& name) {
  if (py::isinstance<py::str>(obj))
    throw InvalidInput(name + ": expected a sequence of names, got a single string");
  try {
    return obj.cast<Strings>();
  } catch (const py::cast_error&) {
    throw InvalidInput(name + ": expected a sequence of strings");
  }
}

py::tuple tuple_of(const Strings& s) { return py::cast(s); }
py::tuple tuple_of(const std::vector<int>& v) { return py::cast(v); }

// (P, K, D) and (P, K, D, D) C-order arrays are exactly TPGMM's storage blocks.
void params_of(py::handle priors, py::handle means, py::handle covs, int P, int K, int D,
               Eigen::VectorXd& pr, Eigen::MatrixXd& mu, Eigen::MatrixXd& cv) {
  CArray a = as_array(priors, "priors"), b = as_array(means, "means"), c = as_array(covs, "covariances");
  const std::string pk = std::to_string(P) + ", " + std::to_string(K) + ", " + std::to_string(D);
  check_shape(a, "priors", {K}, "(" + std::to_string(K) + ",)");
  check_shape(b, "means", {P, K, D}, "(" + pk + ")");
  check_shape(c, "covariances", {P, K, D, D}, "(" + pk + ", " + std::to_string(D) + ")");
  pr = Eigen::Map<const Eigen::VectorXd>(a.data(), K);
  mu = Eigen::Map<const Eigen::MatrixXd>(b.data(), D, K * P);
  // Row-major blocks: transpose each one so asymmetric input is caught as such by validation.
  cv.resize(D, D * K * P);
  for (int i = 0; i < K * P; ++i)
    cv.middleCols(i * D, D) = Eigen::Map<const Eigen::MatrixXd>(c.data() + i * D * D, D, D).transpose();
}

TPGMMOptions options_of(int n_components, double reg, double tol, int min_iter, int max_iter,
                        const std::string& init, bool smoothing, int smoothing_window,
                        double smoothing_weight, const std::string& order, long long random_state) {
  TPGMMOptions o;
  o.n_components = n_components;
  o.reg = reg;
  o.tol = tol;
  o.min_iter = min_iter;
  o.max_iter = max_iter;
  o.init = init_method_from_string(init);
  o.smoothing = smoothing;
  o.smoothing_window = smoothing_window;
  o.smoothing_weight = smoothing_weight;
  o.order = reproduction_order_from_string(order);
  o.random_state = seed_of(random_state);
  o.validate();
  return o;
}

py::dict options_dict(const TPGMMOptions& o) {
  py::dict d;
  d["n_components"] = o.n_components;
  d["reg"] = o.reg;
  d["tol"] = o.tol;
  d["min_iter"] = o.min_iter;
  d["max_iter"] = o.max_iter;
  d["init"] = to_string(o.init);
  d["smoothing"] = o.smoothing;
  d["smoothing_window"] = o.smoothing_window;
  d["smoothing_weight"] = o.smoothing_weight;
  d["order"] = to_string(o.order);
  d["random_state"] = o.random_state;
  return d;
}

py::array_t<double> means_array(const Eigen::MatrixXd& m, int P, int K, int D) {
  return to_array(m.data(), {P, K, D});
}
py::array_t<double> covs_array(const Eigen::MatrixXd& c, int P, int K, int D) {
  return to_array(c.data(), {P, K, D, D});
}

void bind_layout(py::module_& m) {
  py::class_<DataLayout>(m, "DataLayout", R"doc(Which data dimension is time and which are spatial.

Spatial dimensions are expressed in every frame (A, b act on them, in the order given); all others
(z, gripper, ...) pass through every frame untouched. Nothing is inferred from position.

Parameters
----------
names : sequence of str
    One unique name per data dimension, in data (column) order.
time : str
    Name of the time dimension (the GMR input), seconds.
spatial : sequence of str
    Names of the dimensions expressed in frames, metres.
)doc")
      .def(py::init([](py::object names, const std::string& time, py::object spatial) {
             return DataLayout(strings_of(names, "names"), time, strings_of(spatial, "spatial"));
           }),
           py::arg("names") = py::make_tuple("t", "x", "y"), py::arg("time") = "t",
           py::arg("spatial") = py::make_tuple("x", "y"))
      .def_static("planar", [](py::object extra) { return DataLayout::planar(strings_of(extra, "extra")); },
                  py::arg("extra") = py::tuple(),
                  "(t, x, y, *extra) with x, y spatial: the table-plane default.")
      .def_property_readonly("names", [](const DataLayout& l) { return tuple_of(l.names()); })
      .def_property_readonly("time", &DataLayout::time_name)
      .def_property_readonly("spatial", [](const DataLayout& l) { return tuple_of(l.spatial_names()); })
      .def_property_readonly("n_dims", &DataLayout::n_dims)
      .def_property_readonly("n_spatial", &DataLayout::n_spatial)
      .def_property_readonly("time_index", &DataLayout::time_index)
      .def_property_readonly("spatial_indices", [](const DataLayout& l) { return tuple_of(l.spatial_indices()); })
      .def_property_readonly("output_indices", [](const DataLayout& l) { return tuple_of(l.output_indices()); })
      .def_property_readonly("output_names", [](const DataLayout& l) { return tuple_of(l.output_names()); },
                             "All names but time, in data order: the columns of reproduce().")
      .def(py::pickle(
          [](const DataLayout& l) { return py::make_tuple(tuple_of(l.names()), l.time_name(), tuple_of(l.spatial_names())); },
          [](py::tuple t) {
            return DataLayout(t[0].cast<Strings>(), t[1].cast<std::string>(), t[2].cast<Strings>());
          }))
      .def("__eq__", [](const DataLayout& a, const DataLayout& b) { return a == b; })
      .def("__hash__", [](const DataLayout& l) { return py::hash(py::make_tuple(tuple_of(l.names()), l.time_index(), tuple_of(l.spatial_indices()))); })
      .def("__repr__", [](const DataLayout& l) {
        return "DataLayout(names=" + std::string(py::repr(tuple_of(l.names()))) + ", time='" +
               l.time_name() + "', spatial=" + std::string(py::repr(tuple_of(l.spatial_names()))) + ")";
      });
}

void bind_frame(py::module_& m) {
  py::class_<Frame>(m, "Frame", R"doc(A task parameter: local-to-world map xi = A X + b on the spatial dims.

Parameters
----------
A : array_like, shape (s, s)
    Any well-conditioned invertible matrix (rotation, scaled rotation, reflection).
b : array_like, shape (s,)
    Origin in the world, metres.
)doc")
      .def(py::init([](py::handle A, py::handle b) {
             CArray a = as_array(A, "A"), c = as_array(b, "b");
             if (a.ndim() != 2 || a.shape(0) != a.shape(1) || a.shape(0) < 1)
               throw InvalidInput("A: expected shape (s, s), got " + shape_text(a));
             const py::ssize_t s = a.shape(0);
             check_shape(c, "b", {s}, "(" + std::to_string(s) + ",) to match A", true);
             return Frame(matrix_from_rows(a), Eigen::Map<const Eigen::VectorXd>(c.data(), s), "Frame");
           }),
           py::arg("A"), py::arg("b"))
      .def_static("planar", &Frame::planar, py::arg("x"), py::arg("y"), py::arg("angle") = 0.0,
                  py::arg("scale") = 1.0, py::arg("reflect") = false,
                  "Planar frame at (x, y) m, rotated by angle rad, A = scale R(angle) [diag(1, -1) if reflect].")
      .def_property_readonly("A", [](const Frame& f) {
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> a = f.A();
        return to_array(a.data(), {a.rows(), a.cols()});
      }, "(s, s) local-to-world matrix.")
      .def_property_readonly("b", [](const Frame& f) { return to_array(f.b().data(), {f.b().size()}); },
                             "(s,) origin, metres.")
      .def(py::pickle([](const Frame& f) { return py::make_tuple(f.A(), f.b()); },
                      [](py::tuple t) {
                        return Frame(t[0].cast<Eigen::MatrixXd>(), t[1].cast<Eigen::VectorXd>(), "Frame");
                      }))
      .def_property_readonly("dim", &Frame::dim)
      .def_property_readonly("angle", &Frame::angle, "Angle of the local x axis, rad (planar frames).")
      .def("__repr__", [](const Frame& f) {
        py::object np = py::module_::import("numpy");
        py::object fmt = np.attr("array2string");
        auto a = py::cast(f).attr("A"), b = py::cast(f).attr("b");
        return "Frame(A=" + std::string(py::str(fmt(a, py::arg("separator") = ", "))) + ", b=" +
               std::string(py::str(fmt(b, py::arg("separator") = ", "))) + ")";
      });
}

void bind_demonstration(py::module_& m) {
  py::class_<Demonstration>(m, "Demonstration", R"doc(A demonstrated path and the frames of its scene.

Parameters
----------
path : array_like, shape (T, D)
    One row per time step, columns in DataLayout order (t in seconds, positions in metres).
frames : sequence of Frame, length P
    The scene's frames, in the same order in every demonstration.
)doc")
      .def(py::init([](py::handle path, py::handle frames) {
             CArray a = as_array(path, "path");
             if (a.ndim() != 2 || a.shape(0) < 2 || a.shape(1) < 2)
               throw InvalidInput("path: expected shape (T, D) with T >= 2 and D >= 2, got " + shape_text(a));
             check_shape(a, "path", {-1, -1}, "(T, D)");
             return Demonstration(Eigen::Map<const Eigen::MatrixXd>(a.data(), a.shape(1), a.shape(0)),
                                  frames_of(frames, "frames"));
           }),
           py::arg("path"), py::arg("frames"))
      .def_property_readonly("path", [](const Demonstration& d) {
        return to_array(d.path.data(), {d.path.cols(), d.path.rows()});
      }, "(T, D) path.")
      .def_property_readonly("frames", [](const Demonstration& d) { return d.frames; })
      .def(py::pickle([](const Demonstration& d) { return py::make_tuple(d.path, d.frames); },
                      [](py::tuple t) {
                        return Demonstration(t[0].cast<Eigen::MatrixXd>(), t[1].cast<std::vector<Frame>>());
                      }))
      .def_property_readonly("n_steps", &Demonstration::n_steps)
      .def_property_readonly("n_dims", &Demonstration::n_dims)
      .def_property_readonly("n_frames", &Demonstration::n_frames)
      .def("__repr__", [](const Demonstration& d) {
        return "Demonstration(T=" + std::to_string(d.n_steps()) + ", D=" + std::to_string(d.n_dims()) +
               ", P=" + std::to_string(d.n_frames()) + ")";
      });
}

void bind_model(py::module_& m) {
  static const TPGMMOptions kDefaults;
  m.attr("TPGMM_DEFAULTS") = options_dict(kDefaults);
  py::class_<TPGMM>(m, "TPGMMCore", "C++ TP-GMM; use genlfd.TPGMM (the scikit-learn style face).")
      .def(py::init([](int n_components, double reg, double tol, int min_iter, int max_iter,
                       const std::string& init, bool smoothing, int smoothing_window,
                       double smoothing_weight, const std::string& order, long long random_state) {
             return TPGMM(options_of(n_components, reg, tol, min_iter, max_iter, init, smoothing,
                                     smoothing_window, smoothing_weight, order, random_state));
           }),
           // Every default is TPGMMOptions' own (tpgmm.hpp): written once, read here and by
           // genlfd.TPGMM through TPGMM_DEFAULTS.
           py::arg("n_components") = kDefaults.n_components, py::arg("reg") = kDefaults.reg,
           py::arg("tol") = kDefaults.tol, py::arg("min_iter") = kDefaults.min_iter,
           py::arg("max_iter") = kDefaults.max_iter, py::arg("init") = to_string(kDefaults.init),
           py::arg("smoothing") = kDefaults.smoothing, py::arg("smoothing_window") = kDefaults.smoothing_window,
           py::arg("smoothing_weight") = kDefaults.smoothing_weight, py::arg("order") = to_string(kDefaults.order),
           py::arg("random_state") = static_cast<long long>(kDefaults.random_state))
      .def("fit", [](TPGMM& self, py::handle demos, const DataLayout& layout) {
        auto d = demos_of(demos, "demonstrations");
        // EM touches no Python object: other threads run meanwhile (genlfd.held_out.each_fold).
        py::gil_scoped_release release;
        self.fit(d, layout);
      }, py::arg("demonstrations"), py::arg("layout"))
      .def("fit_from", [](TPGMM& self, py::handle demos, const DataLayout& layout, py::handle priors,
                          py::handle means, py::handle covs) {
        auto d = demos_of(demos, "demonstrations");
        if (d.empty()) throw InvalidInput("demonstrations: need at least 2, got 0");
        Eigen::VectorXd pr;
        Eigen::MatrixXd mu, cv;
        params_of(priors, means, covs, d[0].n_frames(), self.options().n_components, layout.n_dims(), pr, mu, cv);
        self.fit_from(d, layout, pr, mu, cv);
      }, py::arg("demonstrations"), py::arg("layout"), py::arg("priors"), py::arg("means"),
         py::arg("covariances"))
      .def("with_parameters", [](const TPGMM& self, const DataLayout& layout, py::handle priors,
                                 py::handle means, py::handle covs, py::handle time_grid) {
        CArray b = as_array(means, "means");
        if (b.ndim() != 3) throw InvalidInput("means: expected shape (P, K, D), got " + shape_text(b));
        const int P = static_cast<int>(b.shape(0));
        Eigen::VectorXd pr;
        Eigen::MatrixXd mu, cv;
        params_of(priors, means, covs, P, self.options().n_components, layout.n_dims(), pr, mu, cv);
        return TPGMM::from_parameters(layout, self.options(), P, pr, mu, cv,
                                      times_of(time_grid, "time_grid"));
      }, py::arg("layout"), py::arg("priors"), py::arg("means"), py::arg("covariances"),
         py::arg("time_grid"), "A fitted copy of this (options-only) model with the given parameters.")
      .def(py::pickle(
          // In-memory copies (copy.deepcopy, multiprocessing) go through the JSON model format;
          // files on disk are written by save() only.
          [](const TPGMM& s) -> py::tuple {
            if (s.fitted()) return py::make_tuple(true, model_to_json(s));
            return py::make_tuple(false, options_dict(s.options()));
          },
          [](py::tuple t) {
            if (t[0].cast<bool>()) return model_from_json(t[1].cast<std::string>(), "pickle");
            py::dict o = t[1].cast<py::dict>();
            return TPGMM(options_of(o["n_components"].cast<int>(), o["reg"].cast<double>(),
                                    o["tol"].cast<double>(), o["min_iter"].cast<int>(),
                                    o["max_iter"].cast<int>(), o["init"].cast<std::string>(),
                                    o["smoothing"].cast<bool>(), o["smoothing_window"].cast<int>(),
                                    o["smoothing_weight"].cast<double>(), o["order"].cast<std::string>(),
                                    o["random_state"].cast<long long>()));
          }))
      .def_property_readonly("fitted", &TPGMM::fitted)
      .def_property_readonly("options", [](const TPGMM& s) { return options_dict(s.options()); })
      .def_property_readonly("layout", &TPGMM::layout)
      .def_property_readonly("n_frames", &TPGMM::n_frames)
      .def_property_readonly("n_components", &TPGMM::n_components)
      .def_property_readonly("n_dims", &TPGMM::n_dims)
      .def_property_readonly("priors", [](const TPGMM& s) {
        return to_array(s.priors().data(), {s.priors().size()});
      })
      .def_property_readonly("means", [](const TPGMM& s) {
        return means_array(s.means(), s.n_frames(), s.n_components(), s.n_dims());
      })
      .def_property_readonly("covariances", [](const TPGMM& s) {
        return covs_array(s.covariances(), s.n_frames(), s.n_components(), s.n_dims());
      })
      .def_property_readonly("time_grid", [](const TPGMM& s) {
        return to_array(s.time_grid().data(), {s.time_grid().size()});
      })
      .def_property_readonly("n_iter", [](const TPGMM& s) { return s.fit_info().n_iter; })
      .def_property_readonly("converged", [](const TPGMM& s) { return s.fit_info().converged; })
      .def_property_readonly("log_likelihood_history", [](const TPGMM& s) {
        const auto& h = s.fit_info().log_likelihood_history;
        return to_array(h.data(), {static_cast<py::ssize_t>(h.size())});
      })
      .def_property_readonly("initial_priors", [](const TPGMM& s) -> py::object {
        const auto& f = s.fit_info();
        if (f.initial_priors.size() == 0) return py::none();
        return to_array(f.initial_priors.data(), {f.initial_priors.size()});
      })
      .def_property_readonly("initial_means", [](const TPGMM& s) -> py::object {
        const auto& f = s.fit_info();
        if (f.initial_priors.size() == 0) return py::none();
        return means_array(f.initial_means, s.n_frames(), s.n_components(), s.n_dims());
      })
      .def_property_readonly("initial_covariances", [](const TPGMM& s) -> py::object {
        const auto& f = s.fit_info();
        if (f.initial_priors.size() == 0) return py::none();
        return covs_array(f.initial_covariances, s.n_frames(), s.n_components(), s.n_dims());
      })
      .def("reproduce", [](const TPGMM& s, py::handle frames, py::handle t, py::handle order, py::handle blocks) {
        const auto f = frames_of(frames, "frames");
        const Eigen::RowVectorXd tt = t.is_none() ? s.time_grid() : times_of(t, "t");
        if (!order.is_none() && !py::isinstance<py::str>(order))
          throw InvalidInput("order: expected 'gmr-then-product' or 'product-then-gmr', got " +
                             std::string(py::repr(order)));
        const ReproductionOrder o = order.is_none() ? s.options().order
                                                    : reproduction_order_from_string(order.cast<std::string>());
        std::vector<int> b;
        if (!blocks.is_none()) {
          if (!py::isinstance<py::sequence>(blocks) || py::isinstance<py::str>(blocks))
            throw InvalidInput("blocks: expected a sequence of block numbers, one per output, got " +
                               std::string(py::repr(blocks)));
          for (py::handle v : blocks) {
            if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v))
              throw InvalidInput("blocks: expected integers, got " + std::string(py::repr(v)));
            b.push_back(v.cast<int>());
          }
        }
        const Reproduction r = s.reproduce(f, tt, o, b);
        return reproduction_tuple(r.means, r.covariances);
      }, py::arg("frames"), py::arg("t") = py::none(), py::arg("order") = py::none(), py::arg("blocks") = py::none())
      .def("responsibilities", [](const TPGMM& s, py::handle demos, py::handle smoothing) {
        const int sm = smoothing.is_none() ? -1 : (PyObject_IsTrue(smoothing.ptr()) == 1 ? 1 : 0);
        const Eigen::MatrixXd g = s.responsibilities(demos_of(demos, "demonstrations"), sm);
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = g;
        return to_array(r.data(), {r.rows(), r.cols()});
      }, py::arg("demonstrations"), py::arg("smoothing") = py::none())
      .def("score", [](const TPGMM& s, py::handle demos) {
        return s.score(demos_of(demos, "demonstrations"));
      }, py::arg("demonstrations"))
      .def("local_data", [](const TPGMM& s, py::handle demos) {
        auto d = demos_of(demos, "demonstrations");
        validate_demonstrations(d, s.layout(), 1, false);
        const auto loc = local_data(d, s.layout());
        const py::ssize_t P = loc.size(), N = loc[0].cols(), D = loc[0].rows();
        py::array_t<double> out({P, N, D});
        for (py::ssize_t p = 0; p < P; ++p)
          std::copy(loc[p].data(), loc[p].data() + N * D, out.mutable_data() + p * N * D);
        return out;
      }, py::arg("demonstrations"))
      .def("save", [](const TPGMM& s, const std::string& path) { save_model(s, path); }, py::arg("path"))
      .def_static("load", &load_model, py::arg("path"))
      .def("to_json", &model_to_json)
      .def_static("from_json", &model_from_json, py::arg("text"), py::arg("source") = "model");
}

// (n, d, d) C-order stack -> Eigen (d x d) blocks; transposed so asymmetric input stays visible.
Eigen::MatrixXd block_of(const CArray& c, py::ssize_t i, py::ssize_t d) {
  return Eigen::Map<const Eigen::MatrixXd>(c.data() + i * d * d, d, d).transpose();
}

void bind_functions(py::module_& m) {
  m.def("gaussian_product", [](py::handle means, py::handle covs) {
    CArray a = as_array(means, "means"), c = as_array(covs, "covariances");
    if (a.ndim() != 2 || a.shape(0) < 1)
      throw InvalidInput("means: expected shape (n, d) with n >= 1, got " + shape_text(a));
    const py::ssize_t n = a.shape(0), d = a.shape(1);
    check_shape(a, "means", {n, d}, "(n, d)");
    check_shape(c, "covariances", {n, d, d}, "(" + std::to_string(n) + ", " + std::to_string(d) +
                ", " + std::to_string(d) + ")");
    std::vector<Gaussian> g(n);
    for (py::ssize_t i = 0; i < n; ++i)
      g[i] = Gaussian{Eigen::Map<const Eigen::VectorXd>(a.data() + i * d, d), block_of(c, i, d)};
    const Gaussian r = gaussian_product(g);
    return py::make_tuple(to_array(r.mean.data(), {d}), to_array(r.covariance.data(), {d, d}));
  }, py::arg("means"), py::arg("covariances"));
  m.def("gmr", [](py::handle priors, py::handle means, py::handle covs, py::handle t, int in_index) {
    CArray a = as_array(priors, "priors"), b = as_array(means, "means"), c = as_array(covs, "covariances");
    check_shape(a, "priors", {-1}, "(K,)");
    const py::ssize_t K = a.shape(0);
    if (b.ndim() != 2) throw InvalidInput("means: expected shape (K, D), got " + shape_text(b));
    const py::ssize_t D = b.shape(1);
    check_shape(b, "means", {K, D}, "(" + std::to_string(K) + ", D)");
    check_shape(c, "covariances", {K, D, D}, "(" + std::to_string(K) + ", " + std::to_string(D) +
                ", " + std::to_string(D) + ")");
    GMM g;
    g.priors = Eigen::Map<const Eigen::VectorXd>(a.data(), K);
    g.means = Eigen::Map<const Eigen::MatrixXd>(b.data(), D, K);
    g.covariances.resize(D, D * K);
    for (py::ssize_t k = 0; k < K; ++k) g.covariances.middleCols(k * D, D) = block_of(c, k, D);
    const GMRResult r = gmr(g.view(), times_of(t, "t"), in_index);
    return reproduction_tuple(r.means, r.covariances);
  }, py::arg("priors"), py::arg("means"), py::arg("covariances"), py::arg("t"), py::arg("in_index") = 0);
  m.def("log_density", [](py::handle points, py::handle mean, py::handle cov) {
    CArray x = as_array(points, "points"), mu = as_array(mean, "mean"), c = as_array(cov, "covariance");
    check_shape(mu, "mean", {-1}, "(d,)");
    const py::ssize_t d = mu.shape(0);
    check_shape(x, "points", {-1, d}, "(n, " + std::to_string(d) + ")");
    check_shape(c, "covariance", {d, d}, "(" + std::to_string(d) + ", " + std::to_string(d) + ")");
    const Eigen::VectorXd r = log_density(Eigen::Map<const Eigen::MatrixXd>(x.data(), d, x.shape(0)),
                                          Eigen::Map<const Eigen::VectorXd>(mu.data(), d),
                                          block_of(c, 0, d));
    return to_array(r.data(), {r.size()});
  }, py::arg("points"), py::arg("mean"), py::arg("covariance"));
}

}  // namespace

void bind_tpgmm(py::module_& m) {
  bind_functions(m);
  bind_layout(m);
  bind_frame(m);
  bind_demonstration(m);
  bind_model(m);
}

}  // namespace genlfd::bindings
