cmake_minimum_required(VERSION 3.18)
project(genlfd VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The static libraries are linked into the Python module as well, which needs PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(GENLFD_BUILD_VISION "Build genlfd::vision (image task parameters, needs OpenCV)" ON)
option(GENLFD_BUILD_PYTHON "Build the Python extension module" OFF)
option(GENLFD_BUILD_TESTS "Build the C++ tests (ctest)" OFF)
option(GENLFD_BUILD_EXAMPLES "Build the C++ examples against the installed library (ctest)" OFF)
if(SKBUILD)
  set(GENLFD_BUILD_PYTHON ON)
endif()

# Sanitizers for the whole tree, e.g. "address,undefined" (make test, make sanitize) or "thread".
# They go to every target and to the installed-library examples (cmake/genlfdExampleTests.cmake),
# which link the instrumented library.
set(GENLFD_SANITIZE "" CACHE STRING "Sanitizers to build with (-fsanitize=...), e.g. address,undefined or thread")
option(GENLFD_BUILD_FUZZERS "Build the libFuzzer harnesses of the model loaders (clang; with GENLFD_SANITIZE=address,...)" OFF)
if(GENLFD_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GENLFD_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT GENLFD_SANITIZE)
    set(GENLFD_SANITIZE "address,undefined")  # a fuzzer finds memory errors only through ASan
  endif()
endif()
if(GENLFD_SANITIZE)
  set(GENLFD_SANITIZE_FLAGS -fsanitize=${GENLFD_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${GENLFD_SANITIZE_FLAGS} -g1)  # line tables: what a sanitizer's report needs
  add_link_options(-fsanitize=${GENLFD_SANITIZE})
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)

# --- genlfd::genlfd: the maths (TP-GMM, TP-GMR, rings, relevant frames, metrics, camera,
# model files). Eigen only.
add_library(genlfd STATIC
  # data and task parameters
  cpp/src/layout.cpp
  cpp/src/frame.cpp
  cpp/src/demonstration.cpp
  cpp/src/camera.cpp
  cpp/src/pose.cpp
  # TP-GMM and TP-GMR
  cpp/src/gaussian.cpp
  cpp/src/gmm.cpp
  cpp/src/gmr.cpp
  cpp/src/tpgmm.cpp
  cpp/src/tpgmm_em.cpp
  cpp/src/tpgmm_reproduce.cpp
  cpp/src/model_io.cpp
  # relevant frames
  cpp/src/relevance.cpp
  cpp/src/relevance_subset.cpp
  # orientation-less frames and rings
  cpp/src/olf.cpp
  cpp/src/olf_likelihood.cpp
  cpp/src/olf_predictive.cpp
  cpp/src/olf_turns.cpp
  cpp/src/anchor.cpp
  cpp/src/ring_geometry.cpp
  cpp/src/ring_model.cpp
  cpp/src/ring_direction.cpp
  cpp/src/ring_tpgmm.cpp
  cpp/src/ring_tpgmr.cpp
  cpp/src/ring_model_io.cpp
  # evaluation
  cpp/src/metrics.cpp
  cpp/src/keep_out.cpp
  cpp/src/timing.cpp
  cpp/src/smoothness.cpp
)
add_library(genlfd::genlfd ALIAS genlfd)
target_include_directories(genlfd PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(genlfd PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(genlfd PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

# --- genlfd::vision: task parameters from images. OpenCV; kept apart so a controller that only
# reproduces paths links Eigen and nothing else.
if(GENLFD_BUILD_VISION)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
  add_library(genlfd_vision STATIC
    cpp/src/vision/hands.cpp
    cpp/src/vision/keypoints.cpp
    cpp/src/vision/working_resolution.cpp
    cpp/src/vision/matching.cpp
    cpp/src/vision/groups.cpp
    cpp/src/vision/localisation.cpp
    cpp/src/vision/task_model.cpp
    cpp/src/vision/task_model_io.cpp
  )
  add_library(genlfd::vision ALIAS genlfd_vision)
  set_target_properties(genlfd_vision PROPERTIES EXPORT_NAME vision)
  target_include_directories(genlfd_vision PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
    $<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(genlfd_vision PUBLIC genlfd ${OpenCV_LIBS} PRIVATE nlohmann_json::nlohmann_json)
  target_compile_options(genlfd_vision PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
endif()

# --- Python module: one thin binding layer, installed inside the genlfd package.
if(GENLFD_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  if(NOT pybind11_DIR)
    execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                    OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
  find_package(pybind11 2.10 CONFIG REQUIRED)
  pybind11_add_module(_genlfd
    cpp/bindings/module.cpp
    cpp/bindings/errors.cpp
    cpp/bindings/metrics.cpp
    cpp/bindings/keep_out.cpp
    cpp/bindings/timing.cpp
    cpp/bindings/smoothness.cpp
    cpp/bindings/rings.cpp
    cpp/bindings/convert.cpp
    cpp/bindings/tpgmm.cpp
    cpp/bindings/camera.cpp
    cpp/bindings/pose.cpp
    cpp/bindings/relevance.cpp
  )
  if(GENLFD_BUILD_VISION)
    target_sources(_genlfd PRIVATE cpp/bindings/keypoints.cpp cpp/bindings/frame_groups.cpp)
  endif()
  target_link_libraries(_genlfd PRIVATE genlfd)
  if(GENLFD_BUILD_VISION)
    target_link_libraries(_genlfd PRIVATE genlfd_vision)
    target_sources(_genlfd PRIVATE cpp/bindings/hands.cpp)
    target_sources(_genlfd PRIVATE cpp/bindings/task_model.cpp)  # pipeline: task-model restore
    target_compile_definitions(_genlfd PRIVATE GENLFD_WITH_VISION=1)
  endif()
  if(SKBUILD)
    install(TARGETS _genlfd LIBRARY DESTINATION genlfd)
  else()
    # Development build: put the module beside the package sources so PYTHONPATH=python works.
    set_target_properties(_genlfd PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/python/genlfd")
  endif()
  include(cmake/stubs.cmake)  # _genlfd/*.pyi generated from the built module
endif()

# --- Install and export, so a controller's CMake project can find_package(genlfd).
if(NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  set(_genlfd_targets genlfd)
  if(GENLFD_BUILD_VISION)
    list(APPEND _genlfd_targets genlfd_vision)
  endif()
  install(TARGETS ${_genlfd_targets} EXPORT genlfdTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY cpp/include/genlfd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(GENLFD_CONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/genlfd)
  install(EXPORT genlfdTargets NAMESPACE genlfd:: DESTINATION ${GENLFD_CONFIG_DIR})
  set(GENLFD_WITH_VISION ${GENLFD_BUILD_VISION})
  configure_package_config_file(cmake/genlfdConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/genlfdConfig.cmake INSTALL_DESTINATION ${GENLFD_CONFIG_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/genlfdConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/genlfdConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/genlfdConfigVersion.cmake
          DESTINATION ${GENLFD_CONFIG_DIR})
endif()

if(GENLFD_BUILD_TESTS OR GENLFD_BUILD_EXAMPLES)
  enable_testing()
endif()
if(GENLFD_BUILD_TESTS)
  add_subdirectory(tests/cpp)
  # The Python suite runs under ctest too, so one `ctest` runs everything (as manif does). It
  # tests the package installed for Python_EXECUTABLE (make test installs the current sources).
  # Sanitizer builds leave it out: the C++ tests are what they instrument.
  # pytest-xdist spreads the test files over every core (one file per worker at a time, so a
  # module's fixtures are built once): alone, pytest kept one of CI's two cores busy for ten minutes.
  option(GENLFD_PYTEST "Run the Python tests (pytest) under ctest" ON)
  if(GENLFD_PYTEST AND Python_EXECUTABLE)
    add_test(NAME pytest COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -n auto --dist loadfile
             --no-loadscope-reorder
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(pytest PROPERTIES TIMEOUT 2400)
  endif()
endif()
if(GENLFD_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(GENLFD_BUILD_EXAMPLES AND NOT SKBUILD)
  include(cmake/genlfdExampleTests.cmake)
endif()
