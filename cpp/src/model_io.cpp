#include "genlfd/model_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <sys/stat.h>

#include "genlfd/errors.hpp"
#include "json_reader.hpp"

namespace genlfd {
namespace {

using json = nlohmann::json;
using Reader = detail::JsonReader;

json matrix_rows(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    rows.push_back(r);
  }
  return rows;
}

json vector_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// Parameter blocks: frames[p] = {"means": K x D, "covariances": K x D x D}.
json frames_json(const Eigen::MatrixXd& means, const Eigen::MatrixXd& covs, int P, int K, int D) {
  json frames = json::array();
  for (int p = 0; p < P; ++p) {
    json f;
    f["means"] = matrix_rows(means.middleCols(p * K, K).transpose());
    json c = json::array();
    for (int k = 0; k < K; ++k) c.push_back(matrix_rows(covs.middleCols((p * K + k) * D, D)));
    f["covariances"] = c;
    frames.push_back(f);
  }
  return frames;
}


void read_frames(const Reader& r, const json& v, const std::string& where, int P, int K, int D, Eigen::MatrixXd& means,
                 Eigen::MatrixXd& covs) {
  r.array(v, where, P);
  means.resize(D, K * P);
  covs.resize(D, D * K * P);
  for (int p = 0; p < P; ++p) {
    const std::string w = where + "[" + std::to_string(p) + "]";
    means.middleCols(p * K, K) = r.matrix(r.key(v[p], w, "means"), w + ".means", K, D).transpose();
    const json& c = r.array(r.key(v[p], w, "covariances"), w + ".covariances", K);
    for (int k = 0; k < K; ++k)
      covs.middleCols((p * K + k) * D, D) = r.matrix(c[k], w + ".covariances[" + std::to_string(k) + "]", D, D);
  }
}

}  // namespace

std::string model_to_json(const TPGMM& model) {
  if (!model.fitted()) throw NotFittedError("save: the model is not fitted yet; call fit() first");
  const auto& L = model.layout();
  const auto& o = model.options();
  const int P = model.n_frames(), K = model.n_components(), D = model.n_dims();
  json j;
  j["format"] = kModelFormatName;
  j["version"] = kModelFormatVersion;
  j["layout"] = {{"names", L.names()}, {"time", L.time_name()}, {"spatial", L.spatial_names()}};
  j["options"] = {{"n_components", o.n_components}, {"reg", o.reg}, {"tol", o.tol},
                  {"min_iter", o.min_iter}, {"max_iter", o.max_iter}, {"init", to_string(o.init)},
                  {"smoothing", o.smoothing}, {"smoothing_window", o.smoothing_window},
                  {"smoothing_weight", o.smoothing_weight}, {"order", to_string(o.order)},
                  {"random_state", o.random_state}};
  j["n_frames"] = P;
  j["n_components"] = K;
  j["n_dims"] = D;
  j["time_grid"] = vector_json(model.time_grid().transpose());
  j["priors"] = vector_json(model.priors());
  j["frames"] = frames_json(model.means(), model.covariances(), P, K, D);
  const auto& f = model.fit_info();
  json fit;
  fit["n_iter"] = f.n_iter;
  fit["converged"] = f.converged;
  fit["log_likelihood_history"] = f.log_likelihood_history;
  if (f.initial_priors.size() == K) {
    fit["initial_priors"] = vector_json(f.initial_priors);
    fit["initial_frames"] = frames_json(f.initial_means, f.initial_covariances, P, K, D);
  }
  j["fit"] = fit;
  return j.dump(1);
}

TPGMM model_from_json(const std::string& text, const std::string& source) {
  Reader r(source);
  // A task model file (task_model.hpp) given where a bare TP-GMM belongs: say which loader reads it
  // rather than "not valid JSON" at its first byte.
  if (text.compare(0, 8, "GENLFDTM") == 0)
    throw ModelFormatError(source + ": a task model file (genlfd-task-model), not a bare TP-GMM; load it with "
                           "genlfd::TaskModel::load (Python: genlfd.TaskModel.load)");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse errors, and numbers beyond double (1e509: out_of_range)
    throw ModelFormatError(source + ": not valid JSON (truncated or edited?): " + e.what());
  }
  if (!j.is_object()) r.fail("top level", "expected a JSON object");
  const std::string fmt = r.string(r.key(j, "top level", "format"), "format");
  if (fmt != kModelFormatName)
    r.fail("format", "expected '" + std::string(kModelFormatName) + "', got '" + fmt + "'");
  const long long version = r.integer(r.key(j, "top level", "version"), "version");
  if (version > kModelFormatVersion)
    r.fail("version", "file has format version " + std::to_string(version) +
                          ", newer than this genlfd supports (" +
                          std::to_string(kModelFormatVersion) + "); upgrade genlfd");
  if (version < 1) r.fail("version", "must be >= 1, got " + std::to_string(version));

  const json& jl = r.key(j, "top level", "layout");
  std::vector<std::string> names = r.strings(r.key(jl, "layout", "names"), "layout.names");
  std::string time = r.string(r.key(jl, "layout", "time"), "layout.time");
  std::vector<std::string> spatial = r.strings(r.key(jl, "layout", "spatial"), "layout.spatial");
  DataLayout layout = DataLayout::planar();
  try {
    layout = DataLayout(names, time, spatial);
  } catch (const InvalidInput& e) {
    r.fail("layout", e.what());
  }

  const json& jo = r.key(j, "top level", "options");
  TPGMMOptions o;
  auto int_opt = [&](const char* k) {
    return static_cast<int>(r.integer(r.key(jo, "options", k), std::string("options.") + k));
  };
  auto num_opt = [&](const char* k) { return r.number(r.key(jo, "options", k), std::string("options.") + k); };
  o.n_components = int_opt("n_components");
  o.reg = num_opt("reg");
  o.tol = num_opt("tol");
  o.min_iter = int_opt("min_iter");
  o.max_iter = int_opt("max_iter");
  o.smoothing = r.boolean(r.key(jo, "options", "smoothing"), "options.smoothing");
  o.smoothing_window = int_opt("smoothing_window");
  o.smoothing_weight = num_opt("smoothing_weight");
  const json& rs = r.key(jo, "options", "random_state");
  if (!rs.is_number_unsigned() && !(rs.is_number_integer() && rs.get<long long>() >= 0))
    r.fail("options.random_state", "expected a non-negative integer");
  o.random_state = rs.get<std::uint64_t>();
  try {
    o.init = init_method_from_string(r.string(r.key(jo, "options", "init"), "options.init"));
    o.order = reproduction_order_from_string(r.string(r.key(jo, "options", "order"), "options.order"));
    o.validate();
  } catch (const InvalidInput& e) {
    r.fail("options", e.what());
  }

  const int K = r.integer(r.key(j, "top level", "n_components"), "n_components", 1, 100000);
  const int P = r.integer(r.key(j, "top level", "n_frames"), "n_frames", 1, 100000);
  const int D = r.integer(r.key(j, "top level", "n_dims"), "n_dims", 2, 10000);
  if (K != o.n_components)
    r.fail("n_components", std::to_string(K) + " disagrees with options.n_components = " +
                               std::to_string(o.n_components));
  if (D != layout.n_dims())
    r.fail("n_dims", std::to_string(D) + " disagrees with the layout " + layout.describe());
  if (P < 1 || P > 100000) r.fail("n_frames", "must be in 1..100000, got " + std::to_string(P));
  const Eigen::VectorXd grid = r.vector(r.key(j, "top level", "time_grid"), "time_grid", -1);
  if (grid.size() < 1) r.fail("time_grid", "must not be empty");
  Eigen::VectorXd priors = r.vector(r.key(j, "top level", "priors"), "priors", K);
  Eigen::MatrixXd means, covs;
  read_frames(r, r.key(j, "top level", "frames"), "frames", P, K, D, means, covs);

  FitInfo info;
  if (j.contains("fit")) {
    const json& jf = j["fit"];
    info.n_iter = r.integer(r.key(jf, "fit", "n_iter"), "fit.n_iter", 0);
    info.converged = r.boolean(r.key(jf, "fit", "converged"), "fit.converged");
    const Eigen::VectorXd h = r.vector(r.key(jf, "fit", "log_likelihood_history"),
                                       "fit.log_likelihood_history", -1);
    info.log_likelihood_history.assign(h.data(), h.data() + h.size());
    if (jf.contains("initial_priors")) {
      info.initial_priors = r.vector(jf["initial_priors"], "fit.initial_priors", K);
      read_frames(r, r.key(jf, "fit", "initial_frames"), "fit.initial_frames", P, K, D,
               info.initial_means, info.initial_covariances);
    }
  }
  try {
    return TPGMM::from_parameters(layout, o, P, std::move(priors), std::move(means),
                                  std::move(covs), grid.transpose(), std::move(info));
  } catch (const InvalidInput& e) {
    r.fail("parameters", e.what());
  }
}

void write_file_atomically(const std::string& path, const std::string& text) {
  // A random suffix: two processes saving to one path must not share a temporary file.
  std::random_device rd;
  const std::string tmp = path + ".tmp-" + std::to_string(rd()) + std::to_string(rd());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f)
      throw InvalidInput("save: cannot write '" + path + "' (" + std::strerror(errno) +
                         "); does the directory exist and is it writable?");
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw InvalidInput("save: writing '" + path + "' failed (disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InvalidInput("save: cannot move the new model into '" + path + "' (" + why + ")");
  }
}

void save_model(const TPGMM& model, const std::string& path) {
  write_file_atomically(path, model_to_json(model) + '\n');
}

std::string read_model_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw ModelFormatError(path + ": cannot open model file (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw InvalidInput(path + " is not a regular file (a folder, FIFO or device); give a model file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ModelFormatError(path + ": cannot open model file (" + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TPGMM load_model(const std::string& path) { return model_from_json(read_model_file(path), path); }

}  // namespace genlfd
