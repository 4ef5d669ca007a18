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

# ---------------------------------------------------------------- library core
add_library(tvcbf
  src/tvcbf/geometry/pose.cc
  src/tvcbf/geometry/shape.cc
  src/tvcbf/collision/conic_ipm.cc
  src/tvcbf/collision/support_raycast.cc
  src/tvcbf/collision/scaling.cc
  src/tvcbf/barrier/barrier.cc
  src/tvcbf/filter/cbf_qp.cc
  src/tvcbf/filter/safety_filter.cc
  src/tvcbf/qp/dense_qp.cc
  src/tvcbf/estimation/covariance_check.cc
  src/tvcbf/estimation/cv_kalman.cc
  src/tvcbf/estimation/pose_ekf.cc
  src/tvcbf/kinematics/serial_chain.cc
)
add_library(tvcbf::tvcbf ALIAS tvcbf)
target_include_directories(tvcbf PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tvcbf PUBLIC Eigen3::Eigen)
target_compile_options(tvcbf PRIVATE ${TVCBF_WARNINGS})
set_target_properties(tvcbf PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---------------------------------------------------------------- robot descriptions (URDF)
find_package(urdfdom REQUIRED)
add_library(tvcbf_robot src/tvcbf/kinematics/urdf_loader.cc)
add_library(tvcbf::robot ALIAS tvcbf_robot)
target_link_libraries(tvcbf_robot PUBLIC tvcbf::tvcbf PRIVATE urdfdom::urdfdom_model)
target_compile_options(tvcbf_robot PRIVATE ${TVCBF_WARNINGS})
set_target_properties(tvcbf_robot PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---------------------------------------------------------------- simulation harness and baselines
# The experiments' harness (obstacle motion, sensors, estimators, controllers,
# plant) with FCL as the ground truth, and the MPC / circular-CBF baselines.
# Still free of files and printing; the tool layer reads scenarios.
find_package(fcl 0.7 REQUIRED)
add_library(tvcbf_sim
  src/tvcbf/sim/fcl_geometry.cc
  src/tvcbf/sim/motion.cc
  src/tvcbf/sim/scenario.cc
  src/tvcbf/sim/planar_sim.cc
  src/tvcbf/sim/sensor_faults.cc
  src/tvcbf/sim/arm_sim.cc
  src/tvcbf/sim/mujoco_plant.cc
  src/tvcbf/baselines/circular_cbf.cc
  src/tvcbf/baselines/mpc.cc
)
add_library(tvcbf::sim ALIAS tvcbf_sim)
# MuJoCo 2.2 (libmujoco-dev). Its CMake package names a qhull include
# directory Debian does not install, so the library is found directly.
find_library(TVCBF_MUJOCO_LIBRARY mujoco REQUIRED)
find_path(TVCBF_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
target_include_directories(tvcbf_sim SYSTEM PRIVATE ${TVCBF_MUJOCO_INCLUDE_DIR})
target_link_libraries(tvcbf_sim PUBLIC tvcbf::tvcbf fcl PRIVATE ${TVCBF_MUJOCO_LIBRARY})
target_compile_options(tvcbf_sim PRIVATE ${TVCBF_WARNINGS})
set_target_properties(tvcbf_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---------------------------------------------------------------- tool
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
# Everything of the tool but main(), so tests (and bindings) can link it.
add_library(tvcbf_tool STATIC
  tools/tvcbf/shape_json.cc
  tools/tvcbf/scaling_command.cc
  tools/tvcbf/scenario_file.cc
  tools/tvcbf/run_command.cc
  tools/tvcbf/view_command.cc
  tools/tvcbf/batch_command.cc
  tools/tvcbf/robot_file.cc
)
target_include_directories(tvcbf_tool PUBLIC tools)
target_link_libraries(tvcbf_tool PUBLIC tvcbf::tvcbf tvcbf::sim tvcbf::robot nlohmann_json::nlohmann_json CLI11::CLI11 yaml-cpp)
target_compile_options(tvcbf_tool PRIVATE ${TVCBF_WARNINGS})
set_target_properties(tvcbf_tool PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module
add_executable(tvcbf_cli tools/tvcbf/main.cc)
set_target_properties(tvcbf_cli PROPERTIES OUTPUT_NAME tvcbf)
target_link_libraries(tvcbf_cli PRIVATE tvcbf_tool)
target_compile_definitions(tvcbf_cli PRIVATE TVCBF_VERSION="${PROJECT_VERSION}")
target_compile_options(tvcbf_cli PRIVATE ${TVCBF_WARNINGS})

# ---------------------------------------------------------------- tests
if(TVCBF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(fcl 0.7 REQUIRED)
  include(GoogleTest)
  function(tvcbf_add_test name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE tvcbf::tvcbf GTest::gtest_main ${TVCBF_TEST_EXTRA_LIBS})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_compile_options(${name} PRIVATE ${TVCBF_WARNINGS})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endfunction()
  tvcbf_add_test(shape_test src/tvcbf/geometry/test/shape_test.cc)
  tvcbf_add_test(pose_test src/tvcbf/geometry/test/pose_test.cc)
  tvcbf_add_test(scaling_test src/tvcbf/collision/test/scaling_test.cc)
  tvcbf_add_test(scaling_fcl_test src/tvcbf/collision/test/scaling_fcl_test.cc)
  target_link_libraries(scaling_fcl_test PRIVATE tvcbf_sim)
  tvcbf_add_test(scaling_alloc_test src/tvcbf/collision/test/scaling_alloc_test.cc)
  # The test replaces the global allocation functions (malloc/free based) on
  # purpose; GCC's inliner then mistakes them for a new/free mismatch.
  target_compile_options(scaling_alloc_test PRIVATE -Wno-mismatched-new-delete)
  tvcbf_add_test(support_raycast_test src/tvcbf/collision/test/support_raycast_test.cc)
  tvcbf_add_test(dense_qp_test src/tvcbf/qp/test/dense_qp_test.cc)
  tvcbf_add_test(dense_qp_alloc_test src/tvcbf/qp/test/dense_qp_alloc_test.cc)
  target_compile_options(dense_qp_alloc_test PRIVATE -Wno-mismatched-new-delete)  # as scaling_alloc_test
  tvcbf_add_test(barrier_test src/tvcbf/barrier/test/barrier_test.cc)
  tvcbf_add_test(safety_filter_test src/tvcbf/filter/test/safety_filter_test.cc)
  tvcbf_add_test(safety_filter_alloc_test src/tvcbf/filter/test/safety_filter_alloc_test.cc)
  target_compile_options(safety_filter_alloc_test PRIVATE -Wno-mismatched-new-delete)  # as scaling_alloc_test
  tvcbf_add_test(cv_kalman_test src/tvcbf/estimation/test/cv_kalman_test.cc)
  tvcbf_add_test(cv_kalman_alloc_test src/tvcbf/estimation/test/cv_kalman_alloc_test.cc)
  target_compile_options(cv_kalman_alloc_test PRIVATE -Wno-mismatched-new-delete)  # as scaling_alloc_test
  tvcbf_add_test(pose_ekf_test src/tvcbf/estimation/test/pose_ekf_test.cc)
  tvcbf_add_test(pose_ekf_alloc_test src/tvcbf/estimation/test/pose_ekf_alloc_test.cc)
  target_compile_options(pose_ekf_alloc_test PRIVATE -Wno-mismatched-new-delete)  # as scaling_alloc_test

  tvcbf_add_test(planar_sim_test src/tvcbf/sim/test/planar_sim_test.cc)
  target_link_libraries(planar_sim_test PRIVATE tvcbf_sim)
  find_package(orocos_kdl REQUIRED)
  find_library(TVCBF_KDL_PARSER_LIBRARY kdl_parser REQUIRED)   # not find_package: it drags in ROS/ament CMake
  find_path(TVCBF_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
  tvcbf_add_test(serial_chain_test src/tvcbf/kinematics/test/serial_chain_test.cc)
  target_link_libraries(serial_chain_test PRIVATE tvcbf::robot ${TVCBF_KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
  target_include_directories(serial_chain_test SYSTEM PRIVATE ${TVCBF_KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(serial_chain_test PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  tvcbf_add_test(serial_chain_alloc_test src/tvcbf/kinematics/test/serial_chain_alloc_test.cc)
  target_link_libraries(serial_chain_alloc_test PRIVATE tvcbf::robot)
  target_compile_options(serial_chain_alloc_test PRIVATE -Wno-mismatched-new-delete)  # as scaling_alloc_test
  target_compile_definitions(serial_chain_alloc_test PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  tvcbf_add_test(robot_file_test tools/tvcbf/test/robot_file_test.cc)
  target_link_libraries(robot_file_test PRIVATE tvcbf_tool)
  target_compile_definitions(robot_file_test PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  tvcbf_add_test(mpc_test src/tvcbf/baselines/test/mpc_test.cc)
  target_link_libraries(mpc_test PRIVATE tvcbf_sim)
  target_compile_options(mpc_test PRIVATE -Wno-mismatched-new-delete)  # includes alloc_counter.h, as scaling_alloc_test
  tvcbf_add_test(arm_sim_test src/tvcbf/sim/test/arm_sim_test.cc)
  target_link_libraries(arm_sim_test PRIVATE tvcbf_tool)
  target_compile_definitions(arm_sim_test PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  tvcbf_add_test(faults_test src/tvcbf/sim/test/faults_test.cc)
  target_link_libraries(faults_test PRIVATE tvcbf_tool)
  target_compile_definitions(faults_test PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  tvcbf_add_test(arm_sim_alloc_test src/tvcbf/sim/test/arm_sim_alloc_test.cc)
  target_link_libraries(arm_sim_alloc_test PRIVATE tvcbf_tool)
  target_compile_definitions(arm_sim_alloc_test PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(arm_sim_alloc_test PRIVATE -Wno-mismatched-new-delete)  # as scaling_alloc_test
  tvcbf_add_test(circular_cbf_test src/tvcbf/baselines/test/circular_cbf_test.cc)
  target_link_libraries(circular_cbf_test PRIVATE tvcbf_sim)
  tvcbf_add_test(scenario_file_test tools/tvcbf/test/scenario_file_test.cc)
  target_link_libraries(scenario_file_test PRIVATE tvcbf_tool)
  target_compile_definitions(scenario_file_test PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

  # The command-line contract, exercised through the built tool.
  find_program(TVCBF_PYTHON /usr/bin/python3 python3)
  add_test(NAME cli_scaling_contract
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/tvcbf/test/scaling_cli_test.py $<TARGET_FILE:tvcbf_cli>)
  add_test(NAME cli_run_contract
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/tvcbf/test/run_cli_test.py $<TARGET_FILE:tvcbf_cli>
            ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME cli_view_replay
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/tvcbf/test/viewer_test.py $<TARGET_FILE:tvcbf_cli>
            ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(cli_view_replay PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  add_test(NAME cli_batch_contract
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/tvcbf/test/batch_cli_test.py $<TARGET_FILE:tvcbf_cli>
            ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME cli_malformed_corpus
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/tvcbf/test/malformed_corpus_test.py $<TARGET_FILE:tvcbf_cli>
            ${CMAKE_CURRENT_SOURCE_DIR})
  tvcbf_add_test(batch_test tools/tvcbf/test/batch_test.cc)
  target_link_libraries(batch_test PRIVATE tvcbf_tool)
  add_test(NAME plot_scripts
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test/plot_scripts_test.py)
  add_test(NAME plot_arm_scripts
    COMMAND ${TVCBF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test/plot_arm_test.py)
endif()

# ---------------------------------------------------------------- benchmarks
if(TVCBF_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  find_package(fcl 0.7 REQUIRED)
  add_executable(scaling_bench bench/scaling_bench.cc)
  target_link_libraries(scaling_bench PRIVATE tvcbf::tvcbf tvcbf_sim benchmark::benchmark)
  target_include_directories(scaling_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  add_executable(filter_bench bench/filter_bench.cc)
  target_link_libraries(filter_bench PRIVATE tvcbf::tvcbf benchmark::benchmark)
  target_include_directories(filter_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_compile_options(filter_bench PRIVATE ${TVCBF_WARNINGS})
  target_compile_options(scaling_bench PRIVATE ${TVCBF_WARNINGS})
  add_executable(planar_bench bench/planar_bench.cc)
  target_link_libraries(planar_bench PRIVATE tvcbf_tool benchmark::benchmark)
  target_compile_definitions(planar_bench PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(planar_bench PRIVATE ${TVCBF_WARNINGS})
  add_executable(arm_bench bench/arm_bench.cc)
  target_link_libraries(arm_bench PRIVATE tvcbf_tool benchmark::benchmark)
  target_compile_definitions(arm_bench PRIVATE TVCBF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options(arm_bench PRIVATE ${TVCBF_WARNINGS})
  add_executable(qp_bench bench/qp_bench.cc)
  target_link_libraries(qp_bench PRIVATE tvcbf::tvcbf benchmark::benchmark)
  target_compile_options(qp_bench PRIVATE ${TVCBF_WARNINGS})
  # The soak run (docs/safety.md): 10^6 ticks per loop; `cmake --build build --target soak`.
  add_executable(tvcbf_soak bench/soak.cc)
  target_link_libraries(tvcbf_soak PRIVATE tvcbf_tool)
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
