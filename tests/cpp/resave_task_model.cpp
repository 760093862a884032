// resave_task_model IN OUT: load a task model and save it through the C++ writer, so the tests
// can check that what C++ writes, Python reads (and byte for byte what Python wrote).
#include <genlfd/errors.hpp>
#include <genlfd/task_model.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s IN OUT\n", argv[0]);
    return 2;
  }
  try {
    genlfd::TaskModel::load(argv[1]).save(argv[2]);
    return 0;
  } catch (const genlfd::Error& e) {
    std::fprintf(stderr, "resave_task_model: %s\n", e.what());
    return 1;
  }
}
