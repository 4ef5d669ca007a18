# Installation and the exported CMake package (docs/install.md).
#
#   cmake --install build --prefix P
#
# installs the libraries (tvcbf::tvcbf, the whole core, and one target
# per module: tvcbf::geometry ... tvcbf::sim, tvcbf::io, tvcbf::tool), their headers, the package files under
# P/<libdir>/cmake/tvcbf, the `tvcbf` command, the scenarios and models
# (P/share/tvcbf), the docs (P/share/doc/tvcbf) and, when the Python module
# is built, the Python package. Included at the end of the root
# CMakeLists.txt, after every target is defined.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TVCBF_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/tvcbf" CACHE STRING
    "Where tvcbfConfig.cmake and the exported targets go (relative to the prefix)")
set(TVCBF_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/tvcbf" CACHE STRING
    "Where scenarios/ and models/ go (relative to the prefix; kept as siblings)")
# Debian's layout for /usr/bin/python3: /usr/lib/python3/dist-packages (no
# multiarch directory and no version, unlike CMAKE_INSTALL_LIBDIR under /usr).
set(TVCBF_INSTALL_PYTHONDIR "lib/python3/dist-packages" CACHE STRING
    "Where the Python package tvcbf goes (relative to the prefix)")

# ---------------------------------------------------------------- make the targets exportable
# tvcbf_tool's headers ("tvcbf/run_command.h", ...) live in tools/; the
# installed ones sit next to the library's in <prefix>/include (the target
# already spells its include directory with BUILD_/INSTALL_INTERFACE).
#
# tvcbf_sim links MuJoCo by path (find_library). A static library hands its
# private link dependencies to its consumers; an installed package must not
# carry this machine's absolute path, so the install tree names the imported
# target tvcbf::mujoco instead, which tvcbfConfig.cmake creates with its own
# find_library (TVCBF_MUJOCO_LIBRARY; a consumer may set it).
if(TVCBF_WITH_MUJOCO)
  get_target_property(_tvcbf_sim_link tvcbf_sim INTERFACE_LINK_LIBRARIES)
  set(_tvcbf_sim_link_install "")
  foreach(_tvcbf_item IN LISTS _tvcbf_sim_link)
    if(_tvcbf_item STREQUAL TVCBF_MUJOCO_LIBRARY OR _tvcbf_item STREQUAL "$<LINK_ONLY:${TVCBF_MUJOCO_LIBRARY}>")
      set(_tvcbf_item "$<LINK_ONLY:$<BUILD_INTERFACE:${TVCBF_MUJOCO_LIBRARY}>$<INSTALL_INTERFACE:tvcbf::mujoco>>")
    endif()
    list(APPEND _tvcbf_sim_link_install "${_tvcbf_item}")
  endforeach()
  set_property(TARGET tvcbf_sim PROPERTY INTERFACE_LINK_LIBRARIES "${_tvcbf_sim_link_install}")
  get_filename_component(_tvcbf_mujoco_libdir "${TVCBF_MUJOCO_LIBRARY}" DIRECTORY)
endif()
set(TVCBF_PACKAGE_WITH_MUJOCO ${TVCBF_WITH_MUJOCO})
# The libraries are compiled with the sanitizers in a TVCBF_SANITIZE build:
# whatever links the installed (static) libraries needs their runtimes, and
# must be compiled with them too: Eigen's heap allocation differs under
# AddressSanitizer (Memory.h: no EIGEN_GLIBC_MALLOC_ALREADY_ALIGNED with
# __SANITIZE_ADDRESS__), so an uninstrumented consumer would free the
# library's Eigen buffers with the wrong function.
if(TVCBF_SANITIZE)
  target_compile_options(tvcbf_common INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
  target_link_options(tvcbf_common INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
endif()
if(BUILD_SHARED_LIBS)
  set_target_properties(tvcbf_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# ---------------------------------------------------------------- libraries, one export set per package component
# core: the core modules and tvcbf::tvcbf (Eigen); sim: fcl, baselines, sim
# (FCL, MuJoCo); io: io (nlohmann_json, yaml-cpp, urdfdom); tool: tvcbf_tool
# (CLI11). A consumer asking for some components needs only their
# dependencies installed.
set(_tvcbf_component_core common geometry collision barrier qp filter estimation kinematics query)
set(_tvcbf_component_sim fcl baselines sim)
set(_tvcbf_component_io hull io)
foreach(_component core sim io tool)
  if(_component STREQUAL "tool")
    set(_targets tvcbf_tool)
  else()
    set(_targets "")
    foreach(_m IN LISTS _tvcbf_component_${_component})
      list(APPEND _targets tvcbf_${_m})
    endforeach()
    if(_component STREQUAL "core")
      list(APPEND _targets tvcbf)
    endif()
  endif()
  install(TARGETS ${_targets} EXPORT tvcbf-${_component}-targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev)
  install(EXPORT tvcbf-${_component}-targets NAMESPACE tvcbf::
    DESTINATION ${TVCBF_INSTALL_CMAKEDIR} COMPONENT dev)
endforeach()

# Headers: src/tvcbf/<module>/*.h and the tool's tools/tvcbf/*.h, both into
# <prefix>/include/tvcbf (the same include paths as in the build tree).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/tvcbf ${PROJECT_SOURCE_DIR}/tools/tvcbf
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
  FILES_MATCHING PATTERN "*.h" PATTERN "test" EXCLUDE)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/tvcbfConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/tvcbfConfig.cmake
  INSTALL_DESTINATION ${TVCBF_INSTALL_CMAKEDIR}
  PATH_VARS TVCBF_INSTALL_DATADIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/tvcbfConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/tvcbfConfig.cmake ${PROJECT_BINARY_DIR}/cmake/tvcbfConfigVersion.cmake
  DESTINATION ${TVCBF_INSTALL_CMAKEDIR} COMPONENT dev)

# ---------------------------------------------------------------- the command, its data, the docs
install(TARGETS tvcbf_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
# share/tvcbf/scenarios and share/tvcbf/models stay siblings: the arm
# scenarios name their robot file as ../models/fr3/collision.yaml.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios ${PROJECT_SOURCE_DIR}/models
  DESTINATION ${TVCBF_INSTALL_DATADIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT doc)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT doc)

# ---------------------------------------------------------------- Python package
# python/ builds the package in the build tree (TVCBF_PYTHON_PACKAGE_DIR:
# the extension module and __init__.py); it is installed as is.
if(TARGET tvcbf_python)
  install(TARGETS tvcbf_python LIBRARY DESTINATION ${TVCBF_INSTALL_PYTHONDIR}/tvcbf COMPONENT python)
  if(DEFINED TVCBF_PYTHON_PACKAGE_DIR)
    install(DIRECTORY ${TVCBF_PYTHON_PACKAGE_DIR}/ DESTINATION ${TVCBF_INSTALL_PYTHONDIR}/tvcbf COMPONENT python
      FILES_MATCHING PATTERN "*.py" PATTERN "*.pyi" PATTERN "py.typed" PATTERN "__pycache__" EXCLUDE)
  endif()
endif()

# ---------------------------------------------------------------- test: install, then build a consumer against the prefix
if(TVCBF_BUILD_TESTS)
  find_program(TVCBF_BASH bash REQUIRED)
  add_test(NAME install_consumer
    COMMAND ${TVCBF_BASH} ${PROJECT_SOURCE_DIR}/tests/install_test.sh
            ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/install_test
            ${PROJECT_SOURCE_DIR}/tests/consumer "${CMAKE_GENERATOR}" ${CMAKE_CXX_COMPILER}
            "${CMAKE_BUILD_TYPE}" ${TVCBF_INSTALL_PYTHONDIR} $<BOOL:${TVCBF_SANITIZE}>
            $<BOOL:${TVCBF_WITH_MUJOCO}>)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 900 LABELS install)
endif()
