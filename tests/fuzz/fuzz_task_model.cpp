// libFuzzer harness: the task model file (docs/task-model-format.md): magic, header length, JSON
// header, array section. A model that loads is also written again and read back.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "genlfd/errors.hpp"
#include "genlfd/task_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto model = genlfd::TaskModel::from_bytes(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    const std::string again = model.to_bytes();
    if (genlfd::TaskModel::from_bytes(again, "fuzz-again").to_bytes() != again) std::abort();  // not a fixed point
  } catch (const genlfd::Error&) {
  }
  return 0;
}
