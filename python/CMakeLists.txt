# The Python package `tvcbf` (pybind11). Built into the package directory
# ${CMAKE_BINARY_DIR}/python/tvcbf/ (extension module _tvcbf + __init__.py), so
#
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import tvcbf"
#
# works without installing. Configure with -DPython3_EXECUTABLE=/usr/bin/python3
# (Debian's interpreter, the one python3-pybind11 / python3-numpy belong to);
# that is also the default here when /usr/bin/python3 exists.
# TVCBF_PYTHON_PACKAGE_DIR (set in the parent scope) is the package directory,
# for the install rules (cmake/install.cmake).

option(TVCBF_BUILD_PYTHON "Build the Python module tvcbf (needs pybind11 and Python 3 development files)" ON)
if(NOT TVCBF_BUILD_PYTHON)
  message(STATUS "tvcbf: Python module disabled (TVCBF_BUILD_PYTHON=OFF)")
  return()
endif()

if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 interpreter the tvcbf module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development)
if(NOT Python3_FOUND)
  message(STATUS "tvcbf: Python 3 interpreter/development files not found; the Python module is not built")
  return()
endif()
# Python3 is found first, so pybind11 uses it (FindPython mode).
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "tvcbf: pybind11 not found (Debian: pybind11-dev); the Python module is not built")
  return()
endif()
message(STATUS "tvcbf: Python module for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

set(TVCBF_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/tvcbf)
set(TVCBF_PYTHON_PACKAGE_DIR ${TVCBF_PYTHON_PACKAGE_DIR} PARENT_SCOPE)
set(TVCBF_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

# The environment in which Python runs the module from the build tree (tests,
# examples; also used by examples/cpp). An ASan-instrumented extension needs
# the ASan runtime loaded first, so sanitizer builds preload it, together with
# libstdc++ (python3 does not link it, and ASan's __cxa_throw interceptor must
# find it at start-up, or the first C++ exception aborts). The interpreter's
# own allocations at exit are not ours to report (no leak check).
set(TVCBF_PYTHON_TEST_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
if(TVCBF_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE _tvcbf_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE _tvcbf_libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
  get_filename_component(_tvcbf_libstdcxx "${_tvcbf_libstdcxx}" REALPATH)
  list(APPEND TVCBF_PYTHON_TEST_ENV "LD_PRELOAD=${_tvcbf_libasan}:${_tvcbf_libstdcxx}"
       "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
set(TVCBF_PYTHON_TEST_ENV "${TVCBF_PYTHON_TEST_ENV}" PARENT_SCOPE)

# NO_EXTRAS: no LTO (GCC 12 LTO false positives, slow serial LTRANS) and no strip.
pybind11_add_module(tvcbf_python MODULE NO_EXTRAS
  src/module.cc
  src/common.cc
  src/geometry.cc
  src/filter.cc
  src/estimation.cc
  src/kinematics.cc
  src/scenario.cc
  src/robot_io.cc
)
# $<1:...>: no per-configuration subdirectory with multi-config generators.
set_target_properties(tvcbf_python PROPERTIES
  OUTPUT_NAME _tvcbf
  LIBRARY_OUTPUT_DIRECTORY $<1:${TVCBF_PYTHON_PACKAGE_DIR}>)
target_link_libraries(tvcbf_python PRIVATE tvcbf_io tvcbf_sim tvcbf_query)
target_compile_definitions(tvcbf_python PRIVATE TVCBF_VERSION="${PROJECT_VERSION}")
target_compile_options(tvcbf_python PRIVATE ${TVCBF_WARNINGS})
configure_file(tvcbf/__init__.py ${TVCBF_PYTHON_PACKAGE_DIR}/__init__.py COPYONLY)
configure_file(tvcbf/_sweep.py ${TVCBF_PYTHON_PACKAGE_DIR}/_sweep.py COPYONLY)

# ---------------------------------------------------------------- tests and examples
if(TVCBF_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest"
                  RESULT_VARIABLE _tvcbf_no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_tvcbf_no_pytest EQUAL 0)
    add_test(NAME python_tests
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    # TVCBF_CLI: the tests compare run_scenario with `tvcbf run`.
    set(_tvcbf_test_env "${TVCBF_PYTHON_TEST_ENV}")
    if(TARGET tvcbf_cli)
      list(APPEND _tvcbf_test_env "TVCBF_CLI=$<TARGET_FILE:tvcbf_cli>")
    endif()
    set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${_tvcbf_test_env}" TIMEOUT 600)
  else()
    message(STATUS "tvcbf: pytest not found for ${Python3_EXECUTABLE} (Debian: python3-pytest); python_tests not registered")
  endif()
  foreach(_example collision_query planar_filter_loop fr3_loop)
    add_test(NAME python_example_${_example}
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/${_example}.py)
    set_tests_properties(python_example_${_example} PROPERTIES ENVIRONMENT "${TVCBF_PYTHON_TEST_ENV}" TIMEOUT 300)
  endforeach()
endif()
