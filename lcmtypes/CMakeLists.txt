# LCM types: C++ and Python bindings generated at build time by the lcm wheel's lcm-gen.
lcm_wrap_types(
  CPP_HEADERS regrasp_lcmtypes_cpp
  PYTHON_SOURCES regrasp_lcmtypes_py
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
# The generated files, for the install rules (cmake/install.cmake).
set(REGRASP_LCMTYPES_CPP_HEADERS ${regrasp_lcmtypes_cpp} PARENT_SCOPE)
set(REGRASP_LCMTYPES_PYTHON_SOURCES ${regrasp_lcmtypes_py} PARENT_SCOPE)
