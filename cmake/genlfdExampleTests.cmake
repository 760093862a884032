# ctest proof that a separate project can find_package(genlfd): install the just-built library into
# a private prefix, configure and build examples/cpp against it, train a model with a C++ program,
# and check the example's reproduced path. Fixtures order the steps under ctest -j.
set(_ex_prefix ${CMAKE_BINARY_DIR}/example-prefix)
set(_ex_build ${CMAKE_BINARY_DIR}/example-build)
set(_ex_model ${CMAKE_BINARY_DIR}/example-model.json)

add_executable(genlfd_make_example_model tests/cpp/make_example_model.cpp)
target_link_libraries(genlfd_make_example_model PRIVATE genlfd::genlfd)
target_include_directories(genlfd_make_example_model PRIVATE tests/cpp)

add_test(NAME example.install
         COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${_ex_prefix})
# A sanitizer build installs an instrumented library: the example links the sanitizer runtime too.
set(_ex_flags)
if(GENLFD_SANITIZE)
  string(REPLACE ";" " " _ex_san "${GENLFD_SANITIZE_FLAGS}")
  set(_ex_flags "-DCMAKE_CXX_FLAGS=${_ex_san}" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${GENLFD_SANITIZE}")
endif()
add_test(NAME example.configure
         COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}/examples/cpp -B ${_ex_build}
                 -G ${CMAKE_GENERATOR} -DCMAKE_BUILD_TYPE=Release
                 -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DCMAKE_PREFIX_PATH=${_ex_prefix} ${_ex_flags})
add_test(NAME example.build COMMAND ${CMAKE_COMMAND} --build ${_ex_build})
add_test(NAME example.model COMMAND genlfd_make_example_model ${_ex_model})
add_test(NAME example.reproduce
         COMMAND ${CMAKE_COMMAND} -DEXE=${_ex_build}/reproduce_path -DMODEL=${_ex_model}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_example_output.cmake)
set_tests_properties(example.install PROPERTIES FIXTURES_SETUP genlfd_installed)
set_tests_properties(example.configure PROPERTIES FIXTURES_REQUIRED genlfd_installed
                                                  FIXTURES_SETUP example_configured)
set_tests_properties(example.build PROPERTIES FIXTURES_REQUIRED example_configured
                                              FIXTURES_SETUP example_built)
set_tests_properties(example.model PROPERTIES FIXTURES_SETUP example_model)
set_tests_properties(example.reproduce PROPERTIES FIXTURES_REQUIRED "example_built;example_model")

# From an image to a path in C++: a task model trained by `genlfd train` on a thesis task, the
# installed reproduce_from_image example against `genlfd reproduce` on the same files. Needs the
# Python package (make test installs it into Python_EXECUTABLE's environment) and ../shared/data.
set(_thesis_task ${PROJECT_SOURCE_DIR}/../shared/data/thesis-tasks/cubeinbox3)
if(GENLFD_BUILD_VISION AND Python_EXECUTABLE AND EXISTS ${_thesis_task}/task.json)
  set(_ex_task_model ${CMAKE_BINARY_DIR}/example-cubeinbox3.model)
  add_executable(genlfd_resave_task_model tests/cpp/resave_task_model.cpp)
  target_link_libraries(genlfd_resave_task_model PRIVATE genlfd::vision)
  add_test(NAME example.train_task_model
           COMMAND ${Python_EXECUTABLE} -m genlfd train ${_thesis_task} -o ${_ex_task_model})
  add_test(NAME example.reproduce_from_image
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/cpp/check_reproduce_from_image.py
                   ${_ex_build}/reproduce_from_image $<TARGET_FILE:genlfd_resave_task_model> ${_ex_task_model}
                   ${_thesis_task}/demo_6.jpg ${CMAKE_BINARY_DIR}/example-reproduce-from-image)
  set_tests_properties(example.train_task_model PROPERTIES FIXTURES_SETUP example_task_model)
  set_tests_properties(example.reproduce_from_image PROPERTIES FIXTURES_REQUIRED "example_built;example_task_model")
endif()
