# LCM types: C++ and Python bindings generated at build time by the lcm wheel's lcm-gen, and
# Java bindings when a JDK is present (tools/apt-packages.txt installs one), packed with the
# wheel's lcm.jar on the class path into build/lcmtypes/regrasp-types.jar: on lcm-spy's class
# path (CLASSPATH) it decodes every regrasp channel (README "Over LCM").
find_package(Java 11 COMPONENTS Development)
set(regrasp_lcmtypes_java_arg)
if(Java_Development_FOUND AND TARGET lcm-java)
  set(regrasp_lcmtypes_java_arg JAVA_SOURCES regrasp_lcmtypes_java)
endif()
lcm_wrap_types(
  CPP_HEADERS regrasp_lcmtypes_cpp
  PYTHON_SOURCES regrasp_lcmtypes_py
  ${regrasp_lcmtypes_java_arg}
  CPP11
  regrasp/contact_t.lcm
  regrasp/pose2_t.lcm
  regrasp/plan_request_t.lcm
  regrasp/plan_node_t.lcm
  regrasp/trajectory_sample_t.lcm
  regrasp/path_node_t.lcm
  regrasp/trajectory_t.lcm
  regrasp/plan_status_t.lcm
  regrasp/cancel_t.lcm
  regrasp/heartbeat_t.lcm
  regrasp/evo_progress_t.lcm)
add_library(regrasp_lcmtypes INTERFACE ${regrasp_lcmtypes_cpp})
add_library(regrasp::lcmtypes ALIAS regrasp_lcmtypes)
set_target_properties(regrasp_lcmtypes PROPERTIES EXPORT_NAME lcmtypes)
target_include_directories(regrasp_lcmtypes INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
target_link_libraries(regrasp_lcmtypes INTERFACE lcm-coretypes)
add_custom_target(regrasp_lcmtypes_gen ALL DEPENDS ${regrasp_lcmtypes_cpp} ${regrasp_lcmtypes_py})
set(REGRASP_LCMTYPES_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)

if(regrasp_lcmtypes_java_arg)
  include(UseJava)
  get_target_property(REGRASP_LCM_JAR lcm-java JAR_FILE)
  add_jar(regrasp_lcmtypes_jar SOURCES ${regrasp_lcmtypes_java} INCLUDE_JARS ${REGRASP_LCM_JAR}
          OUTPUT_NAME regrasp-types OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
  set(REGRASP_LCM_JAR ${REGRASP_LCM_JAR} PARENT_SCOPE)
  set(REGRASP_TYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/regrasp-types.jar PARENT_SCOPE)
else()
  message(STATUS "regrasp: no JDK (javac) found: the Java LCM types (regrasp-types.jar) are not built")
endif()
# The generated files, for the install rules (cmake/install.cmake).
set(REGRASP_LCMTYPES_CPP_HEADERS ${regrasp_lcmtypes_cpp} PARENT_SCOPE)
set(REGRASP_LCMTYPES_PYTHON_SOURCES ${regrasp_lcmtypes_py} PARENT_SCOPE)
