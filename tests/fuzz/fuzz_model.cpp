// libFuzzer harness: the core TP-GMM model file (model_io.hpp). Any input must either load or
// raise genlfd::Error; a crash, hang or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/model_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)genlfd::model_from_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const genlfd::Error&) {
  }
  return 0;
}
