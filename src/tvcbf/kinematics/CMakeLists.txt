# kinematics: serial chains in the Model / Data style, primitive poses and world-aligned Jacobians.
tvcbf_module(kinematics SOURCES serial_chain.cc MODULES geometry)
# Cross-checked against KDL on the FR3 URDF (read with the io module's loader).
if(TVCBF_BUILD_TESTS)
  find_package(orocos_kdl REQUIRED)
  find_library(TVCBF_KDL_PARSER_LIBRARY kdl_parser REQUIRED)   # not find_package: it drags in ROS/ament CMake
  find_path(TVCBF_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
endif()
tvcbf_test(serial_chain_test SOURCES test/serial_chain_test.cc MODULES kinematics io
           LIBS ${TVCBF_KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES} DATA)
if(TARGET serial_chain_test)
  target_include_directories(serial_chain_test SYSTEM PRIVATE ${TVCBF_KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
endif()
tvcbf_test(serial_chain_alloc_test SOURCES test/serial_chain_alloc_test.cc MODULES kinematics io ALLOC DATA)
