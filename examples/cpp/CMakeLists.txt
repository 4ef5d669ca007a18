# C++ examples (examples/cpp/*.cc), each also a CTest test. Their Python twins
# (examples/python/*.py) print the same; with the Python module built, the
# tests example_<name>_matches_python compare the two outputs.
# Added from the root CMakeLists.txt after the Python module (python/).

foreach(_example collision_query planar_filter_loop fr3_loop planar_robot_kalman fr3_all_pairs walls_and_spinner)
  add_executable(example_${_example} ${CMAKE_CURRENT_LIST_DIR}/${_example}.cc)
  target_link_libraries(example_${_example} PRIVATE tvcbf::tvcbf)
  target_compile_options(example_${_example} PRIVATE ${TVCBF_WARNINGS})
  set_target_properties(example_${_example} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/examples)
  add_test(NAME example_${_example} COMMAND example_${_example})
endforeach()
# The FR3 examples read the robot file (tvcbf/io/robot_file.h); walls_and_spinner a scenario file.
foreach(_example fr3_loop fr3_all_pairs walls_and_spinner)
  target_link_libraries(example_${_example} PRIVATE tvcbf_io)
  target_compile_definitions(example_${_example} PRIVATE TVCBF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

if(TARGET tvcbf_python AND TVCBF_PYTHON_EXECUTABLE)
  foreach(_example collision_query planar_filter_loop fr3_loop planar_robot_kalman fr3_all_pairs walls_and_spinner)
    add_test(NAME example_${_example}_matches_python
      COMMAND ${CMAKE_COMMAND}
              -DCPP=$<TARGET_FILE:example_${_example}>
              -DPYTHON=${TVCBF_PYTHON_EXECUTABLE}
              -DSCRIPT=${PROJECT_SOURCE_DIR}/examples/python/${_example}.py
              -P ${CMAKE_CURRENT_LIST_DIR}/compare_output.cmake)
    # PYTHONPATH (and the sanitizer runtime in sanitizer builds) from python/CMakeLists.txt.
    set_tests_properties(example_${_example}_matches_python PROPERTIES ENVIRONMENT "${TVCBF_PYTHON_TEST_ENV}")
  endforeach()
endif()
