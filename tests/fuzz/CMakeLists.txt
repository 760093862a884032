# libFuzzer harnesses for the model loaders (clang only). Configure the whole tree with
#   -DCMAKE_CXX_COMPILER=clang++ -DGENLFD_BUILD_FUZZERS=ON
# so the libraries are instrumented too (the root CMakeLists adds -fsanitize=fuzzer-no-link,
# address,undefined to every target); make fuzz runs them long, make test briefly.
foreach(name fuzz_model fuzz_ring_model fuzz_task_model)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE genlfd::genlfd)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_task_model PRIVATE genlfd::vision)
