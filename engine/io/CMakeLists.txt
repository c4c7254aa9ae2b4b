regrasp_layer(io
  SOURCES
    src/scene_file.cc
    src/scene_writer.cc
    src/report.cc
    src/plan_file.cc
    src/plan_reader.cc
    src/bus.cc
    src/plan_messages.cc
    src/daemon.cc
    src/yaml_reader.cc
    src/experiment_file.cc
    src/evolve_files.cc
    src/evolve_messages.cc
    src/batch.cc
    src/batch_runner.cc
    src/atlas.cc
    src/compare.cc
  PUBLIC_DEPS regrasp::planner regrasp::reach
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json regrasp::lcmtypes lcm)
add_dependencies(regrasp_io regrasp_lcmtypes_gen)

