#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "genlfd/errors.hpp"
#include "genlfd/model_io.hpp"
#include "synthetic.hpp"

using namespace genlfd;
using Catch::Matchers::Contains;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

TPGMM fitted_model() {
  TPGMMOptions o;
  o.n_components = 3;
  o.order = ReproductionOrder::ProductThenGmr;
  o.random_state = 12345678901234ULL;
  TPGMM m(o);
  m.fit(genlfd::testing::two_frame_demos(3, 4), DataLayout::planar());
  return m;
}

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("genlfd-test-io-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Loads the JSON text after an edit and returns the error message (empty if it loaded).
std::string load_error(json j) {
  try {
    model_from_json(j.dump(), "edited.json");
  } catch (const ModelFormatError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("model files round-trip exactly", "[model_io]") {
  const TPGMM a = fitted_model();
  const fs::path p = temp_dir() / "model.json";
  save_model(a, p.string());
  const TPGMM b = load_model(p.string());
  CHECK(b.layout() == a.layout());
  CHECK(b.n_frames() == 2);
  CHECK(b.priors() == a.priors());
  CHECK(b.means() == a.means());
  CHECK(b.covariances() == a.covariances());
  CHECK(b.time_grid() == a.time_grid());
  CHECK(b.options().order == ReproductionOrder::ProductThenGmr);
  CHECK(b.options().random_state == 12345678901234ULL);
  CHECK(b.fit_info().n_iter == a.fit_info().n_iter);
  CHECK(b.fit_info().converged == a.fit_info().converged);
  CHECK(b.fit_info().log_likelihood_history == a.fit_info().log_likelihood_history);
  CHECK(b.fit_info().initial_covariances == a.fit_info().initial_covariances);
  const std::vector<Frame> fr{Frame::planar(0.1, 0.0, 0.2), Frame::planar(0.9, 0.1, -0.3)};
  CHECK(b.reproduce(fr, a.time_grid()).means == a.reproduce(fr, a.time_grid()).means);
  // Saving the loaded model gives the same bytes.
  save_model(b, (p.string() + "2"));
  CHECK(read(p) == read(p.string() + "2"));
  // No temporary files are left behind.
  int n = 0;
  for (const auto& e : fs::directory_iterator(p.parent_path())) n += e.path().string().find(".tmp-") != std::string::npos;
  CHECK(n == 0);
  fs::remove_all(p.parent_path());
}

TEST_CASE("saving is atomic and reports unwritable paths", "[model_io]") {
  const TPGMM a = fitted_model();
  CHECK_THROWS_WITH(save_model(a, "/nonexistent-dir/x/model.json"), Contains("cannot write"));
  CHECK_THROWS_AS(save_model(TPGMM(), (temp_dir() / "unfitted.json").string()), NotFittedError);
  const fs::path p = temp_dir() / "keep.json";
  save_model(a, p.string());
  const std::string before = read(p);
  // Replacing the file by a directory of the same name makes the rename fail: the error is
  // reported and the temporary file is removed.
  const fs::path dir = temp_dir() / "isdir.json";
  fs::create_directories(dir / "sub");
  CHECK_THROWS_AS(save_model(a, dir.string()), InvalidInput);
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    CHECK(e.path().string().find(".tmp-") == std::string::npos);
  CHECK(read(p) == before);
  fs::remove_all(p.parent_path());
}

TEST_CASE("loading rejects damaged, edited or newer model files", "[model_io][errors]") {
  const TPGMM a = fitted_model();
  const std::string text = model_to_json(a);
  const json good = json::parse(text);
  REQUIRE(load_error(good).empty());

  SECTION("missing or unreadable file") {
    CHECK_THROWS_WITH(load_model("/nonexistent/model.json"), Contains("cannot open"));
  }
  SECTION("a task model file where a bare TP-GMM belongs is named as one") {
    CHECK_THROWS_WITH(model_from_json(std::string("GENLFDTM\x10\0\0\0\0\0\0\0{}", 18), "task.model"),
                      Contains("task.model: a task model file (genlfd-task-model)") && Contains("TaskModel::load"));
  }
  SECTION("truncated file") {
    CHECK_THROWS_WITH(model_from_json(text.substr(0, text.size() / 2), "cut.json"),
                      Contains("cut.json: not valid JSON"));
  }
  SECTION("newer format version") {
    json j = good;
    j["version"] = 2;
    CHECK_THAT(load_error(j), Contains("version 2, newer than this genlfd supports (1)"));
  }
  SECTION("wrong format name") {
    json j = good;
    j["format"] = "something-else";
    CHECK_THAT(load_error(j), Contains("format"));
  }
  SECTION("missing keys") {
    for (const char* k : {"layout", "options", "priors", "frames", "time_grid", "version"}) {
      json j = good;
      j.erase(k);
      CHECK_THAT(load_error(j), Contains(std::string("missing key '") + k + "'"));
    }
    json j = good;
    j["frames"][1].erase("covariances");
    CHECK_THAT(load_error(j), Contains("frames[1]: missing key 'covariances'"));
  }
  SECTION("edited sizes") {
    json j = good;
    j["priors"].erase(0);
    CHECK_THAT(load_error(j), Contains("priors: expected 3 entries, got 2"));
    j = good;
    j["frames"][0]["means"][2].erase(1);
    CHECK_THAT(load_error(j), Contains("frames[0].means[2]: expected 3 entries, got 2"));
    j = good;
    j["frames"].erase(1);
    CHECK_THAT(load_error(j), Contains("frames: expected 2 entries, got 1"));
    j = good;
    j["n_dims"] = 4;
    CHECK_THAT(load_error(j), Contains("n_dims"));
  }
  SECTION("non-finite or non-numeric values") {
    json j = good;
    j["frames"][0]["means"][0][1] = nullptr;  // how JSON writers emit NaN
    CHECK_THAT(load_error(j), Contains("frames[0].means[0][1]: expected a finite number"));
    j = good;
    j["priors"][1] = "0.3";
    CHECK_THAT(load_error(j), Contains("priors[1]"));
  }
  SECTION("priors that do not sum to 1 or are negative") {
    json j = good;
    j["priors"][0] = j["priors"][0].get<double>() + 0.1;
    CHECK_THAT(load_error(j), Contains("not 1"));
    j = good;
    j["priors"][0] = -j["priors"][0].get<double>();
    CHECK_THAT(load_error(j), Contains("non-negative"));
  }
  SECTION("covariance that is not positive definite or not symmetric") {
    json j = good;
    j["frames"][1]["covariances"][2][0][0] = -1.0;
    CHECK_THAT(load_error(j), Contains("frame 1: covariance of component 2 is not positive definite"));
    j = good;
    j["frames"][0]["covariances"][0][0][1] = 0.5;
    CHECK_THAT(load_error(j), Contains("not symmetric"));
  }
  SECTION("invalid layout or options") {
    json j = good;
    j["layout"]["time"] = "s";
    CHECK_THAT(load_error(j), Contains("layout"));
    j = good;
    j["options"]["order"] = "sideways";
    CHECK_THAT(load_error(j), Contains("order"));
    j = good;
    j["options"]["max_iter"] = 1;
    CHECK_THAT(load_error(j), Contains("max_iter"));
  }
  SECTION("a fit section is optional") {
    json j = good;
    j.erase("fit");
    CHECK(load_error(j).empty());
  }
}
