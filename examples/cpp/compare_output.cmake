# cmake -DCPP=exe -DPYTHON=python3 -DSCRIPT=twin.py -P compare_output.cmake (PYTHONPATH from the environment)
# Runs a C++ example and its Python twin; fails unless both succeed and print
# exactly the same.
execute_process(COMMAND ${CPP} RESULT_VARIABLE cpp_rc OUTPUT_VARIABLE cpp_out ERROR_VARIABLE cpp_err)
execute_process(COMMAND ${PYTHON} ${SCRIPT}
                RESULT_VARIABLE py_rc OUTPUT_VARIABLE py_out ERROR_VARIABLE py_err)
if(NOT cpp_rc EQUAL 0)
  message(FATAL_ERROR "${CPP} failed (${cpp_rc}):\n${cpp_out}${cpp_err}")
endif()
if(NOT py_rc EQUAL 0)
  message(FATAL_ERROR "${SCRIPT} failed (${py_rc}):\n${py_out}${py_err}")
endif()
if(NOT cpp_out STREQUAL py_out)
  message(FATAL_ERROR "outputs differ\n--- C++ ${CPP}\n${cpp_out}--- Python ${SCRIPT}\n${py_out}")
endif()
message(STATUS "same output:\n${cpp_out}")
