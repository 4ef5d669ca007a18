cmake_minimum_required(VERSION 3.25)
project(tvcbf VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TVCBF_BUILD_TESTS "Build the test suite" ON)
option(TVCBF_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(TVCBF_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TVCBF_NATIVE "Optimise for the build machine (-march=native)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings for our own targets only.
set(TVCBF_WARNINGS -Wall -Wextra -Werror)
# GCC 12's -Wrestrict misfires on std::string concatenation at -O2 (GCC bug
# 105651, fixed in GCC 13); it is a false positive, not a finding.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND TVCBF_WARNINGS -Wno-restrict)
endif()
if(TVCBF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TVCBF_NATIVE)
  add_compile_options(-march=native)
endif()

option(TVCBF_WITH_MUJOCO "Build the MuJoCo arm plant (libmujoco-dev); without it the kinematic plant still works" ON)
if(TVCBF_WITH_MUJOCO)
  # MuJoCo 2.2 (libmujoco-dev). Its CMake package names a qhull include
  # directory Debian does not install, so the library is found directly.
  find_library(TVCBF_MUJOCO_LIBRARY mujoco REQUIRED)
  find_path(TVCBF_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
endif()

include(GNUInstallDirs)
include(cmake/modules.cmake)
if(TVCBF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  find_program(TVCBF_PYTHON /usr/bin/python3 python3)
endif()

# ---------------------------------------------------------------- modules (docs/architecture.md)
# One folder, one target, in dependency order:
#   common -> geometry -> collision -> barrier (+ estimation) -> filter (+ qp); kinematics -> query   (the core: Eigen only)
#   fcl (FCL ground truth) -> baselines -> sim -> io (files) -> tools/ (the command) ; python/
#   hull (qhull: convex hulls of meshes) -> io
foreach(_m common geometry collision estimation barrier qp filter kinematics query fcl hull baselines sim io)
  add_subdirectory(src/tvcbf/${_m})
endforeach()
# tvcbf::tvcbf: the whole core (what the examples and most users link).
add_library(tvcbf INTERFACE)
add_library(tvcbf::tvcbf ALIAS tvcbf)
target_link_libraries(tvcbf INTERFACE tvcbf_common tvcbf_geometry tvcbf_collision tvcbf_barrier tvcbf_qp tvcbf_filter
                                      tvcbf_estimation tvcbf_kinematics tvcbf_query)
set_target_properties(tvcbf PROPERTIES EXPORT_NAME tvcbf)
add_subdirectory(tools)

# ---------------------------------------------------------------- tests of the whole
if(TVCBF_BUILD_TESTS)
  # The include graph follows the module graph declared above: no cycles
  # between files, no include of a module a module does not depend on.
  get_property(_tvcbf_modules GLOBAL PROPERTY TVCBF_MODULES)
  set(_tvcbf_graph "")
  foreach(_m IN LISTS _tvcbf_modules)
    get_property(_d GLOBAL PROPERTY TVCBF_MODULE_DEPS_${_m})
    string(REPLACE ";" "," _d "${_d}")
    list(APPEND _tvcbf_graph "${_m}=${_d}")
  endforeach()
  add_test(NAME include_graph
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_includes.py ${CMAKE_CURRENT_SOURCE_DIR} ${_tvcbf_graph})
  add_test(NAME plot_scripts
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test/plot_scripts_test.py)
  add_test(NAME plot_arm_scripts
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test/plot_arm_test.py)
endif()

# ---------------------------------------------------------------- benchmarks
if(TVCBF_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(scaling_bench bench/scaling_bench.cc)
  target_link_libraries(scaling_bench PRIVATE tvcbf::tvcbf tvcbf_fcl benchmark::benchmark)
  target_include_directories(scaling_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  add_executable(filter_bench bench/filter_bench.cc)
  target_link_libraries(filter_bench PRIVATE tvcbf::tvcbf benchmark::benchmark)
  target_include_directories(filter_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_compile_options(filter_bench PRIVATE ${TVCBF_WARNINGS})
  target_compile_options(scaling_bench PRIVATE ${TVCBF_WARNINGS})
  add_executable(planar_bench bench/planar_bench.cc)
  target_link_libraries(planar_bench PRIVATE tvcbf_io benchmark::benchmark)
  target_compile_definitions(planar_bench PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(planar_bench PRIVATE ${TVCBF_WARNINGS})
  add_executable(arm_bench bench/arm_bench.cc)
  target_link_libraries(arm_bench PRIVATE tvcbf_io tvcbf_query benchmark::benchmark)
  target_compile_definitions(arm_bench PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(arm_bench PRIVATE ${TVCBF_WARNINGS})
  add_executable(hull_bench bench/hull_bench.cc)
  target_link_libraries(hull_bench PRIVATE tvcbf_io benchmark::benchmark)
  target_compile_options(hull_bench PRIVATE ${TVCBF_WARNINGS})
  # Tick time against the number of obstacles, culling on and off (docs/benchmarks.md).
  add_executable(clutter_bench bench/clutter_bench.cc)
  target_link_libraries(clutter_bench PRIVATE tvcbf_io benchmark::benchmark)
  target_compile_definitions(clutter_bench PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(clutter_bench PRIVATE ${TVCBF_WARNINGS})
  add_executable(qp_bench bench/qp_bench.cc)
  target_link_libraries(qp_bench PRIVATE tvcbf::tvcbf benchmark::benchmark)
  target_compile_options(qp_bench PRIVATE ${TVCBF_WARNINGS})
  # The soak run (docs/safety.md): 10^6 ticks per loop; `cmake --build build --target soak`.
  add_executable(tvcbf_soak bench/soak.cc)
  target_link_libraries(tvcbf_soak PRIVATE tvcbf_io)
  target_include_directories(tvcbf_soak PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_compile_definitions(tvcbf_soak PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(tvcbf_soak PRIVATE ${TVCBF_WARNINGS} -Wno-mismatched-new-delete)
  add_custom_target(soak
    COMMAND tvcbf_soak --ticks 1000000 --out ${CMAKE_BINARY_DIR}/soak.json
    DEPENDS tvcbf_soak
    COMMENT "soak: 10^6 control ticks of the planar and the arm loop (writes soak.json)"
    USES_TERMINAL)
endif()

# ---------------------------------------------------------------- Python module, replay viewer, install
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()
add_subdirectory(examples/cpp)   # after python/: its "matches_python" tests need tvcbf_python
include(cmake/viewer.cmake OPTIONAL)
include(cmake/install.cmake OPTIONAL)
option(TVCBF_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh)" OFF)
if(TVCBF_FUZZ)
  add_subdirectory(fuzz)
endif()
