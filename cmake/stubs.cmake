# Type stubs of the compiled module genlfd._genlfd, generated from the built module by
# pybind11-stubgen (so they always match the bindings) and shipped beside it: installed into the
# wheel's genlfd/ by scikit-build-core, written into python/genlfd/ by a development build.
#
# The module has submodules (vision, metrics, ring_geometry), so the stubs are a stub package:
# _genlfd/__init__.pyi plus one .pyi per submodule. The module file wins over that folder at
# import time; type checkers read the folder.
#
# Two roles in one file:
#  - included from the root CMakeLists.txt (inside if(GENLFD_BUILD_PYTHON), after the _genlfd
#    target): adds the target genlfd_stubs (built by default, after _genlfd) and the install rule;
#  - run as a script (cmake -P, by that target): stages the module, runs pybind11-stubgen, checks
#    that every stub is there and parses, and copies the stubs beside the development module.

# pybind11-stubgen imports the module and then resolves every name its signatures use, numpy's
# included; it stops with an error (--exit-code) on any expression or name it cannot write, so a new
# binding whose default value or type has no Python spelling fails the build here (spell an object
# default with py::arg_v(name, X(), "X()")). GENLFD_STUBGEN_DEFAULT_OBJECTS may list classes whose
# `<genlfd._genlfd.X object at 0x...>` defaults are written as `...`; none need it today.
set(GENLFD_STUBGEN_DEFAULT_OBJECTS "")

if(NOT CMAKE_SCRIPT_MODE_FILE)
  # --- Included: the target and the install rule. -------------------------------------------
  set(GENLFD_STUBS_DIR "${CMAKE_CURRENT_BINARY_DIR}/stubs")
  set(_genlfd_stub_stamp "${GENLFD_STUBS_DIR}/stubs.stamp")
  if(SKBUILD)
    set(_genlfd_stub_copy "")
  else()
    set(_genlfd_stub_copy "${CMAKE_CURRENT_SOURCE_DIR}/python/genlfd")
  endif()
  add_custom_command(
    OUTPUT "${_genlfd_stub_stamp}"
    COMMAND "${CMAKE_COMMAND}"
            "-DPython_EXECUTABLE=${Python_EXECUTABLE}"
            "-DMODULE=$<TARGET_FILE:_genlfd>"
            "-DERRORS_PY=${CMAKE_CURRENT_SOURCE_DIR}/python/genlfd/errors.py"
            "-DWORK_DIR=${GENLFD_STUBS_DIR}"
            "-DCOPY_TO=${_genlfd_stub_copy}"
            "-DSTAMP=${_genlfd_stub_stamp}"
            -P "${CMAKE_CURRENT_LIST_FILE}"
    DEPENDS _genlfd "${CMAKE_CURRENT_LIST_FILE}" "${CMAKE_CURRENT_SOURCE_DIR}/python/genlfd/errors.py"
    COMMENT "Generating the type stubs of genlfd._genlfd (pybind11-stubgen)"
    VERBATIM)
  add_custom_target(genlfd_stubs ALL DEPENDS "${_genlfd_stub_stamp}")
  if(SKBUILD)
    # genlfd/_genlfd/__init__.pyi, genlfd/_genlfd/vision.pyi, ... in the wheel.
    install(DIRECTORY "${GENLFD_STUBS_DIR}/out/genlfd/_genlfd" DESTINATION genlfd
            FILES_MATCHING PATTERN "*.pyi")
  endif()
  return()
endif()

# --- Script mode: generate, check, copy. --------------------------------------------------------
foreach(_var Python_EXECUTABLE MODULE ERRORS_PY WORK_DIR STAMP)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "stubs.cmake: ${_var} not given")
  endif()
endforeach()

# Import the freshly built module, not an installed or development copy: a package of its own
# with the one Python module the bindings import at load time (the error classes).
set(_stage "${WORK_DIR}/stage")
set(_out "${WORK_DIR}/out")
file(REMOVE_RECURSE "${_stage}" "${_out}" "${STAMP}")
file(MAKE_DIRECTORY "${_stage}/genlfd")
file(WRITE "${_stage}/genlfd/__init__.py" "")
file(COPY "${ERRORS_PY}" "${MODULE}" DESTINATION "${_stage}/genlfd")

set(_stubgen_args genlfd._genlfd -o "${_out}" --exit-code)
if(GENLFD_STUBGEN_DEFAULT_OBJECTS)  # stubgen takes one pattern per option
  list(JOIN GENLFD_STUBGEN_DEFAULT_OBJECTS "|" _classes)
  list(APPEND _stubgen_args --ignore-invalid-expressions "<genlfd\\._genlfd\\.(${_classes}) object at 0x[0-9a-fA-F]+>")
endif()
execute_process(
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${_stage}" PYTHONDONTWRITEBYTECODE=1
          "${Python_EXECUTABLE}" -m pybind11_stubgen ${_stubgen_args}
  WORKING_DIRECTORY "${_stage}"
  RESULT_VARIABLE _rc
  OUTPUT_VARIABLE _log
  ERROR_VARIABLE _log)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR
    "pybind11-stubgen failed (exit ${_rc}) on genlfd._genlfd; no stubs written. Its output:\n${_log}\n"
    "Install it with `pip install pybind11-stubgen` (it is a build requirement); a binding whose "
    "signature it cannot write needs a Python-spellable default or type (py::arg_v with a "
    "description), or, if that is not possible, a pattern in cmake/stubs.cmake.")
endif()

# Every submodule of the built module has its stub, and each one parses as Python.
set(_stubs "${_out}/genlfd/_genlfd")
if(NOT EXISTS "${_stubs}/__init__.pyi")
  message(FATAL_ERROR "pybind11-stubgen wrote no ${_stubs}/__init__.pyi. Its output:\n${_log}")
endif()
execute_process(
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${_stage}" PYTHONDONTWRITEBYTECODE=1
          "${Python_EXECUTABLE}" -c [=[
import ast, pathlib, sys, types
import genlfd._genlfd as m
stubs = pathlib.Path(sys.argv[1])
missing = [n for n, v in vars(m).items() if isinstance(v, types.ModuleType) and v.__name__.startswith(m.__name__ + ".")
           and not (stubs / (n + ".pyi")).is_file()]
if missing:
    sys.exit("no stub for the submodules " + ", ".join(missing))
for path in sorted(stubs.glob("*.pyi")):
    try:
        ast.parse(path.read_text(), str(path))
    except SyntaxError as e:
        sys.exit("invalid stub " + str(path) + ": " + str(e))
]=] "${_stubs}"
  WORKING_DIRECTORY "${_stage}"
  RESULT_VARIABLE _rc
  OUTPUT_VARIABLE _check
  ERROR_VARIABLE _check)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "The generated stubs of genlfd._genlfd are incomplete or invalid:\n${_check}")
endif()

# Development build: beside the module, replacing the previous stubs (a submodule that a build
# leaves out, as vision with GENLFD_BUILD_VISION=OFF, loses its stub).
if(NOT "${COPY_TO}" STREQUAL "")
  file(REMOVE_RECURSE "${COPY_TO}/_genlfd")
  file(COPY "${_stubs}" DESTINATION "${COPY_TO}" FILES_MATCHING PATTERN "*.pyi")
endif()
file(REMOVE_RECURSE "${_stage}")
file(TOUCH "${STAMP}")
