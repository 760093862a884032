// libFuzzer harness: the ring TP-GMM model file (ring_tpgmm.hpp's rings section).
#include <cstddef>
#include <cstdint>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/ring_tpgmm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)genlfd::ring_model_from_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const genlfd::Error&) {
  }
  return 0;
}
