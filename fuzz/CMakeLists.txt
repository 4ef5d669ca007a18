# libFuzzer targets (issue 7, "Bad input"); see fuzz/README.md and scripts/fuzz.sh.
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DTVCBF_FUZZ=ON -DTVCBF_VIEWER=OFF \
#       -DTVCBF_BUILD_TESTS=OFF -DTVCBF_BUILD_BENCHMARKS=OFF
#   cmake --build build-fuzz --target fuzz_scenario_loader fuzz_scaling_query fuzz_scaling_solver \
#       fuzz_urdf_robot
#
# The project's own libraries are compiled with coverage instrumentation for
# libFuzzer plus ASan and UBSan (-fsanitize=fuzzer-no-link,address,undefined);
# the fuzz executables are linked with -fsanitize=fuzzer,address,undefined
# (libFuzzer's main()). Third-party libraries (yaml-cpp, urdfdom, FCL, MuJoCo,
# assimp, qhull, tinyxml2) are the system's uninstrumented builds; the
# header-only ones (Eigen, nlohmann/json) are instrumented where they are
# instantiated.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TVCBF_FUZZ needs clang++ (libFuzzer); configure with CC=clang CXX=clang++ (got "
                      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER})")
endif()
if(TVCBF_SANITIZE)
  message(FATAL_ERROR "TVCBF_FUZZ brings its own sanitizers; configure it without TVCBF_SANITIZE")
endif()

set(TVCBF_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the fuzz build (with libFuzzer)")
set(_tvcbf_fuzz_compile -fsanitize=fuzzer-no-link,${TVCBF_FUZZ_SANITIZERS} -fno-sanitize-recover=all
                        -fno-omit-frame-pointer -g)

# The libraries the targets link: instrumented, and anything linking them gets
# the sanitizer runtimes (so the rest of the project still links in this tree).
get_property(_tvcbf_fuzz_libs GLOBAL PROPERTY TVCBF_MODULES)
list(TRANSFORM _tvcbf_fuzz_libs PREPEND tvcbf_)
foreach(_lib ${_tvcbf_fuzz_libs} tvcbf_tool)
  target_compile_options(${_lib} PRIVATE ${_tvcbf_fuzz_compile})
  target_link_options(${_lib} INTERFACE -fsanitize=${TVCBF_FUZZ_SANITIZERS})
endforeach()

# tvcbf_add_fuzzer(name source libraries...)
function(tvcbf_add_fuzzer name source)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${_tvcbf_fuzz_compile} ${TVCBF_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${TVCBF_FUZZ_SANITIZERS})
  target_compile_definitions(${name} PRIVATE TVCBF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

tvcbf_add_fuzzer(fuzz_scenario_loader fuzz_scenario_loader.cc tvcbf_tool yaml-cpp)
tvcbf_add_fuzzer(fuzz_scaling_query fuzz_scaling_query.cc tvcbf_tool)
tvcbf_add_fuzzer(fuzz_scaling_solver fuzz_scaling_solver.cc tvcbf::tvcbf)
tvcbf_add_fuzzer(fuzz_urdf_robot fuzz_urdf_robot.cc tvcbf::io tvcbf::hull tinyxml2)
