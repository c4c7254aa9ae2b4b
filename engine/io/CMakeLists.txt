regrasp_layer(io
  SOURCES
    src/scene_file.cc
    src/report.cc
    src/plan_file.cc
    src/bus.cc
    src/plan_messages.cc
    src/daemon.cc
  PUBLIC_DEPS regrasp::planner
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json regrasp::lcmtypes lcm)
add_dependencies(regrasp_io regrasp_lcmtypes_gen)
