# libFuzzer harnesses for the model loaders (clang only). Configure the tree with
#   -DCMAKE_CXX_COMPILER=clang++ -DGENLFD_BUILD_FUZZERS=ON
# The libraries are then built with ASan + UBSan (GENLFD_SANITIZE, root CMakeLists), so the same
# build runs the C++ tests under the sanitizers (make test) and the fuzzers (make test briefly,
# make fuzz long).
#
# Coverage (-fsanitize=fuzzer-no-link) only in the files a loader runs through: what the fuzzer
# steers by. Everywhere else it would only slow the C++ tests that share these libraries (every
# comparison becomes a call) without telling the fuzzer anything about the file formats.
# They are also the files a fuzzer spends its time in, so they keep -O1 where make test builds the
# rest at -O0: at -O0 fuzz_task_model ran 1,094 inputs in CI's 8 s, at -O1 20,065.
set(_loader_options -fsanitize=fuzzer-no-link)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _config)
if("${CMAKE_CXX_FLAGS_${_config}}" MATCHES "-O0")
  list(APPEND _loader_options -O1)
endif()
set(_loader_sources model_io.cpp ring_model_io.cpp vision/task_model_io.cpp vision/task_model.cpp tpgmm.cpp
    ring_model.cpp ring_direction.cpp ring_tpgmm.cpp layout.cpp gmm.cpp gaussian.cpp camera.cpp)
list(TRANSFORM _loader_sources PREPEND ${PROJECT_SOURCE_DIR}/cpp/src/)  # relative names would be read from tests/fuzz
set_source_files_properties(${_loader_sources} DIRECTORY ${PROJECT_SOURCE_DIR}
                            PROPERTIES COMPILE_OPTIONS "${_loader_options}")
foreach(name fuzz_model fuzz_ring_model fuzz_task_model)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE genlfd::genlfd)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_task_model PRIVATE genlfd::vision)
