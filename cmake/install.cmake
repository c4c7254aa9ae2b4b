# The install rules and the CMake package: `cmake --install build --prefix P` puts into P
#   include/regrasp/<layer>/*.h         every layer's public headers
#   include/regrasp/*_t.hpp             the generated LCM C++ types
#   lib/libregrasp_<layer>.a            one static library per layer
#   lib/cmake/regrasp/                  regraspConfig.cmake, regraspConfigVersion.cmake,
#                                       regraspTargets*.cmake: find_package(regrasp)
#   bin/regrasp, bin/regrasp-logger     the programs
#   bin/regrasp-plot                    a relocatable wrapper around share/regrasp/python
#   share/java/regrasp-types.jar        the Java LCM types (with a JDK), for lcm-spy
#   share/regrasp/python/               regrasp_plot.py, plot_*.py, geometry_model.py, plotting/,
#                                       regrasp/ (the generated LCM Python types)
# Imported targets: regrasp::<layer> (the names the build uses), regrasp::lcmtypes,
# regrasp::regrasp and regrasp::regrasp-logger. Included by the top CMakeLists.txt last; nothing
# here changes what the build itself compiles or links.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(REGRASP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/regrasp)
set(REGRASP_INSTALL_PYTHONDIR ${CMAKE_INSTALL_DATADIR}/regrasp/python)

get_property(regrasp_layer_targets GLOBAL PROPERTY REGRASP_LAYER_TARGETS)
get_property(regrasp_layer_include_dirs GLOBAL PROPERTY REGRASP_LAYER_INCLUDE_DIRS)
list(REMOVE_DUPLICATES regrasp_layer_include_dirs)  # formats and formats_reach share one, etc.

# A sanitizer build's archives need the sanitizer runtimes in whatever links them.
if(REGRASP_SANITIZE OR REGRASP_LIBFUZZER)
  set_property(TARGET regrasp_base APPEND PROPERTY INTERFACE_LINK_OPTIONS
               $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
endif()

# The programs link the wheel's liblcm.so, which is in no system directory: the installed
# programs find it through their RUNPATH (the build's own RUNPATH is left as it is).
# Paths into the venv are recorded with symbolic links resolved (a worktree's .venv is often a
# link to another checkout's).
get_target_property(regrasp_lcm_library lcm LOCATION)
get_filename_component(regrasp_lcm_libdir ${regrasp_lcm_library} DIRECTORY)
file(REAL_PATH ${regrasp_lcm_libdir} regrasp_lcm_libdir)
set_property(TARGET regrasp regrasp-logger APPEND PROPERTY INSTALL_RPATH ${regrasp_lcm_libdir})

install(TARGETS ${regrasp_layer_targets} regrasp_lcmtypes
  EXPORT regraspTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS regrasp regrasp-logger EXPORT regraspTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir IN LISTS regrasp_layer_include_dirs)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${REGRASP_LCMTYPES_CPP_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/regrasp)

install(EXPORT regraspTargets NAMESPACE regrasp:: DESTINATION ${REGRASP_INSTALL_CMAKEDIR})
# The LCM config the build used, recorded in regraspConfig.cmake (override: -Dlcm_DIR=...).
file(REAL_PATH ${lcm_DIR} REGRASP_LCM_CMAKE_DIR)
set(REGRASP_LCM_VERSION ${lcm_VERSION})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/regraspConfig.cmake.in
  ${PROJECT_BINARY_DIR}/install/regraspConfig.cmake
  INSTALL_DESTINATION ${REGRASP_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API (semantic versioning gives no promise below 1.0), so
# a request for 0.2 accepts 0.2.z only; SameMajorVersion would let 0.3 satisfy it. From 1.0 on
# this should become SameMajorVersion.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/install/regraspConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/install/regraspConfig.cmake
              ${PROJECT_BINARY_DIR}/install/regraspConfigVersion.cmake
        DESTINATION ${REGRASP_INSTALL_CMAKEDIR})

# regrasp-plot: the Python sources with the layout of tools/ (plotting/cli.py finds plot_batch.py
# and plot_reach.py beside its package), the generated LCM types as the package `regrasp`.
install(FILES ${PROJECT_SOURCE_DIR}/tools/regrasp_plot.py ${PROJECT_SOURCE_DIR}/tools/plot_batch.py
              ${PROJECT_SOURCE_DIR}/tools/plot_reach.py ${PROJECT_SOURCE_DIR}/tools/plot_plan.py
              ${PROJECT_SOURCE_DIR}/tools/geometry_model.py
        DESTINATION ${REGRASP_INSTALL_PYTHONDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/plotting DESTINATION ${REGRASP_INSTALL_PYTHONDIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(FILES ${REGRASP_LCMTYPES_PYTHON_SOURCES} DESTINATION ${REGRASP_INSTALL_PYTHONDIR}/regrasp)
# The wrapper finds the sources from its own location: the path from bin/ to the Python directory.
cmake_path(ABSOLUTE_PATH CMAKE_INSTALL_BINDIR BASE_DIRECTORY /prefix OUTPUT_VARIABLE regrasp_bindir)
cmake_path(ABSOLUTE_PATH REGRASP_INSTALL_PYTHONDIR BASE_DIRECTORY /prefix OUTPUT_VARIABLE regrasp_pythondir)
file(RELATIVE_PATH REGRASP_PLOT_PYTHONDIR_FROM_BIN ${regrasp_bindir} ${regrasp_pythondir})
# The Python recorded for it (REGRASP_PYTHON in the environment overrides it at run time).
file(REAL_PATH ${REGRASP_VENV} regrasp_venv)
set(REGRASP_PLOT_PYTHON ${regrasp_venv}/bin/python)
configure_file(${CMAKE_CURRENT_LIST_DIR}/regrasp-plot.in ${PROJECT_BINARY_DIR}/install/regrasp-plot @ONLY)
install(PROGRAMS ${PROJECT_BINARY_DIR}/install/regrasp-plot DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Java LCM types, when a JDK built them (lcmtypes/CMakeLists.txt): share/java/regrasp-types.jar.
if(REGRASP_TYPES_JAR)
  install(FILES ${REGRASP_TYPES_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
endif()
