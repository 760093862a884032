#pragma once
// Reading genlfd's JSON files: every accessor names the file and the key path in its
// ModelFormatError, so a user sees what is wrong where. Internal to the library.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "genlfd/errors.hpp"

namespace genlfd::detail {

using json = nlohmann::json;

class JsonReader {
public:
  explicit JsonReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw ModelFormatError(source_ + ": " + where + ": " + what);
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
  /// An integer in [lo, hi]: a value outside int's range must not wrap (2^32 + 6 read as 6).
  int integer(const json& v, const std::string& where, long long lo = std::numeric_limits<int>::min(),
              long long hi = std::numeric_limits<int>::max()) const {
    if (!v.is_number_integer()) fail(where, "expected an integer");
    if (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi))
      fail(where, "must be at most " + std::to_string(hi) + ", got " + v.dump());
    const long long x = v.get<long long>();
    if (x < lo || x > hi)
      fail(where, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
    return static_cast<int>(x);
  }
  bool boolean(const json& v, const std::string& where) const {
    if (!v.is_boolean()) fail(where, "expected true or false");
    return v.get<bool>();
  }
  std::string string(const json& v, const std::string& where) const {
    if (!v.is_string()) fail(where, "expected a string");
    return v.get<std::string>();
  }
  const json& array(const json& v, const std::string& where, long long n) const {
    if (!v.is_array()) fail(where, "expected an array");
    if (n >= 0 && static_cast<long long>(v.size()) != n)
      fail(where, "expected " + std::to_string(n) + " entries, got " + std::to_string(v.size()));
    return v;
  }
  Eigen::VectorXd vector(const json& v, const std::string& where, long long n) const {
    array(v, where, n);
    Eigen::VectorXd out(v.size());
    for (size_t i = 0; i < v.size(); ++i)
      out(i) = number(v[i], where + "[" + std::to_string(i) + "]");
    return out;
  }
  // (rows x cols) from a list of rows.
  Eigen::MatrixXd matrix(const json& v, const std::string& where, int rows, int cols) const {
    array(v, where, rows);
    Eigen::MatrixXd out(rows, cols);
    for (int i = 0; i < rows; ++i) out.row(i) = vector(v[i], where + "[" + std::to_string(i) + "]", cols);
    return out;
  }
  std::vector<std::string> strings(const json& v, const std::string& where) const {
    array(v, where, -1);
    std::vector<std::string> out;
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(string(v[i], where + "[" + std::to_string(i) + "]"));
    return out;
  }

private:
  std::string source_;
};

}  // namespace genlfd::detail
