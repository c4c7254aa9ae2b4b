regrasp_layer(io
  SOURCES
    src/scene_file.cc
    src/report.cc
    src/plan_file.cc
  PUBLIC_DEPS regrasp::planner
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
