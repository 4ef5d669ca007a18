# tools: the `tvcbf` command line. One <name>_command.{h,cc} per subcommand
# (command.h), main.cc; everything they read and write is the io module's.
find_package(CLI11 REQUIRED)
# Everything of the tool but main(), so the tool's tests can link it.
add_library(tvcbf_tool STATIC
  tvcbf/scaling_command.cc
  tvcbf/run_command.cc
  tvcbf/view_command.cc
  tvcbf/batch_command.cc
  tvcbf/batch_runner.cc
  tvcbf/batch_merge.cc
  tvcbf/batch_files.cc
  tvcbf/batch_statistics.cc
  tvcbf/batch_progress.cc
  tvcbf/sweep_command.cc
)
add_library(tvcbf::tool ALIAS tvcbf_tool)
target_include_directories(tvcbf_tool PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tvcbf_tool PUBLIC tvcbf_io CLI11::CLI11)
target_compile_options(tvcbf_tool PRIVATE ${TVCBF_WARNINGS})
set_target_properties(tvcbf_tool PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME tool)

add_executable(tvcbf_cli tvcbf/main.cc)
set_target_properties(tvcbf_cli PROPERTIES OUTPUT_NAME tvcbf RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(tvcbf_cli PRIVATE tvcbf_tool)
target_compile_definitions(tvcbf_cli PRIVATE TVCBF_VERSION="${PROJECT_VERSION}")
target_compile_options(tvcbf_cli PRIVATE ${TVCBF_WARNINGS})

tvcbf_test(batch_test DATA SOURCES tvcbf/test/batch_test.cc tvcbf/test/sweep_test.cc LIBS tvcbf_tool)
if(TVCBF_BUILD_TESTS)
  # The command-line contract, exercised through the built tool.
  set(_t ${CMAKE_CURRENT_SOURCE_DIR}/tvcbf/test)
  add_test(NAME cli_scaling_contract COMMAND ${TVCBF_PYTHON} ${_t}/scaling_cli_test.py $<TARGET_FILE:tvcbf_cli>)
  foreach(_name run_contract:run_cli_test view_replay:viewer_test batch_contract:batch_cli_test sweep_contract:sweep_cli_test
                malformed_corpus:malformed_corpus_test)
    string(REPLACE ":" ";" _pair ${_name})
    list(GET _pair 0 _test)
    list(GET _pair 1 _script)
    add_test(NAME cli_${_test} COMMAND ${TVCBF_PYTHON} ${_t}/${_script}.py $<TARGET_FILE:tvcbf_cli> ${PROJECT_SOURCE_DIR})
  endforeach()
  set_tests_properties(cli_view_replay PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
