#include "genlfd/errors.hpp"

#include "common.hpp"

namespace genlfd::bindings {
namespace {

// A message as valid UTF-8: a parse error quotes the bytes it choked on ("last read: ..."), and
// raw bytes of a binary or random file would make Python's decoding of the message fail, turning
// the typed error into a UnicodeDecodeError. Invalid sequences become '?'.
std::string utf8(const char* text) {
  std::string out;
  const auto* s = reinterpret_cast<const unsigned char*>(text);
  while (*s) {
    const int n = *s < 0x80 ? 1 : (*s >> 5) == 0x6 ? 2 : (*s >> 4) == 0xE ? 3 : (*s >> 3) == 0x1E ? 4 : 0;
    bool ok = n > 0;
    for (int i = 1; ok && i < n; ++i) ok = (s[i] >> 6) == 0x2;
    if (ok) {
      out.append(reinterpret_cast<const char*>(s), static_cast<size_t>(n));
      s += n;
    } else {
      out.push_back('?');
      ++s;
    }
  }
  return out;
}

}  // namespace

void bind_errors(py::module_& m) {
  // Python-side classes live in genlfd.errors (they also derive from ValueError etc. where a
  // Python user expects it); the binding only translates.
  py::module_ errors = py::module_::import("genlfd.errors");
  static py::object base = errors.attr("GenlfdError");
  static py::object invalid = errors.attr("InvalidInput");
  static py::object format = errors.attr("ModelFormatError");
  static py::object not_fitted = errors.attr("NotFittedError");
  static py::object not_found = errors.attr("FrameNotFound");
  static py::object numerical = errors.attr("NumericalError");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInput& e) {
      PyErr_SetString(invalid.ptr(), utf8(e.what()).c_str());
    } catch (const ModelFormatError& e) {
      PyErr_SetString(format.ptr(), utf8(e.what()).c_str());
    } catch (const NotFittedError& e) {
      PyErr_SetString(not_fitted.ptr(), utf8(e.what()).c_str());
    } catch (const FrameNotFound& e) {
      PyErr_SetString(not_found.ptr(), utf8(e.what()).c_str());
    } catch (const NumericalError& e) {
      PyErr_SetString(numerical.ptr(), utf8(e.what()).c_str());
    } catch (const Error& e) {
      PyErr_SetString(base.ptr(), utf8(e.what()).c_str());
    }
  });
  (void)m;
}

}  // namespace genlfd::bindings
