# The two helpers every CMakeLists.txt of tvcbf uses, so that the module
# dependency graph is written exactly once (docs/architecture.md):
#
#   tvcbf_module(NAME SOURCES f.cc ... [MODULES m ...] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
#     a static library tvcbf_NAME (alias tvcbf::NAME, exported as tvcbf::NAME)
#     whose public dependencies are the tvcbf modules MODULES and PUBLIC_LIBS.
#
#   tvcbf_test(NAME SOURCES f.cc ... [MODULES m ...] [LIBS ...] [ALLOC] [DATA])
#     a GoogleTest executable discovered by CTest. ALLOC: it replaces the
#     global allocation functions (tests/alloc_counter.h), which GCC's
#     inliner then mistakes for a new/free mismatch (-Wno-mismatched-new-delete).
#     DATA: it reads models/ or scenarios/ (TVCBF_SOURCE_DIR is defined).

function(tvcbf_module name)
  cmake_parse_arguments(M "" "" "SOURCES;MODULES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(tvcbf_${name} STATIC ${M_SOURCES})
  add_library(tvcbf::${name} ALIAS tvcbf_${name})
  target_include_directories(tvcbf_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set(_deps "")
  foreach(_m IN LISTS M_MODULES)
    list(APPEND _deps tvcbf_${_m})
  endforeach()
  target_link_libraries(tvcbf_${name} PUBLIC ${_deps} ${M_PUBLIC_LIBS} PRIVATE ${M_PRIVATE_LIBS})
  target_compile_options(tvcbf_${name} PRIVATE ${TVCBF_WARNINGS})
  set_target_properties(tvcbf_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY TVCBF_MODULES ${name})
  set_property(GLOBAL PROPERTY TVCBF_MODULE_DEPS_${name} "${M_MODULES}")
endfunction()

function(tvcbf_test name)
  if(NOT TVCBF_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "ALLOC;DATA" "" "SOURCES;MODULES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  set(_deps "")
  foreach(_m IN LISTS T_MODULES)
    list(APPEND _deps tvcbf_${_m})
  endforeach()
  target_link_libraries(${name} PRIVATE ${_deps} ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE ${TVCBF_WARNINGS})
  if(T_ALLOC)
    target_compile_options(${name} PRIVATE -Wno-mismatched-new-delete)
  endif()
  if(T_DATA)
    target_compile_definitions(${name} PRIVATE TVCBF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
