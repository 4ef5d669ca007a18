# A project using an installed tvcbf (tests/install_test.sh builds it against
# the prefix of `cmake --install`):
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=<prefix> && cmake --build B
cmake_minimum_required(VERSION 3.25)
project(tvcbf_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Only the core: a configure check that a core-only consumer needs none of the
# other components' dependencies (no tvcbf::sim etc. are defined).
option(CONSUMER_CORE_ONLY "find_package(tvcbf COMPONENTS core) and build only consumer_core" OFF)
option(CONSUMER_SIM_ROBOT "Also build the executables using tvcbf::fcl, tvcbf::io and tvcbf::tool" ON)

if(CONSUMER_CORE_ONLY)
  find_package(tvcbf 0.1 REQUIRED COMPONENTS core)
  foreach(t tvcbf::io tvcbf::sim tvcbf::tool tvcbf::mujoco)
    if(TARGET ${t})
      message(FATAL_ERROR "COMPONENTS core defined ${t}")
    endif()
  endforeach()
else()
  find_package(tvcbf 0.1 REQUIRED)
endif()
message(STATUS "tvcbf ${tvcbf_VERSION} from ${tvcbf_DIR}; data in ${tvcbf_DATA_DIR}")

# A scaling query and one SafetyFilter step: the core library only.
add_executable(consumer_core main.cc)
target_link_libraries(consumer_core PRIVATE tvcbf::tvcbf)
target_compile_options(consumer_core PRIVATE -Wall -Wextra -Werror)

if(CONSUMER_SIM_ROBOT AND NOT CONSUMER_CORE_ONLY)
  # URDF kinematics and the FCL ground truth: tvcbf::io + tvcbf::fcl.
  add_executable(consumer_sim_robot sim_robot.cc)
  target_link_libraries(consumer_sim_robot PRIVATE tvcbf::fcl tvcbf::io)
  target_compile_definitions(consumer_sim_robot PRIVATE TVCBF_DATA_DIR="${tvcbf_DATA_DIR}")
  target_compile_options(consumer_sim_robot PRIVATE -Wall -Wextra -Werror)
  # An installed scenario through the tool layer, and the MuJoCo model it builds.
  add_executable(consumer_tool tool.cc)
  target_link_libraries(consumer_tool PRIVATE tvcbf::tool)
  target_compile_definitions(consumer_tool PRIVATE TVCBF_DATA_DIR="${tvcbf_DATA_DIR}")
  target_compile_options(consumer_tool PRIVATE -Wall -Wextra -Werror)
endif()
