# Orchestration: the serve daemon, batch jobs and their runner, the atlas, the method comparison.
regrasp_layer(app
  SOURCES
    src/daemon.cc
    src/batch.cc
    src/batch_merge.cc
    src/batch_runner.cc
    src/batch_worker.cc
    src/atlas.cc
    src/compare.cc
  PUBLIC_DEPS regrasp::planner regrasp::bus
  PRIVATE_DEPS regrasp::formats nlohmann_json::nlohmann_json regrasp::lcmtypes lcm)
add_dependencies(regrasp_app regrasp_lcmtypes_gen)
