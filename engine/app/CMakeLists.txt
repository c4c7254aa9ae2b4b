# Orchestration: the serve daemon, batch jobs, their runner and worker, one scene planned into a
# directory, the atlas, the method comparison.
regrasp_layer(app
  SOURCES
    src/daemon.cc
    src/batch.cc
    src/batch_records.cc
    src/batch_merge.cc
    src/batch_runner.cc
    src/worker_process.cc
    src/batch_worker.cc
    src/plan_directory.cc
    src/atlas.cc
    src/compare.cc
  PUBLIC_DEPS regrasp::planner regrasp::bus
  PRIVATE_DEPS regrasp::formats nlohmann_json::nlohmann_json regrasp::lcmtypes lcm)
add_dependencies(regrasp_app regrasp_lcmtypes_gen)

# The reaching experiment's runs and studies, in their own library (see formats_reach), so that
# the planner's programs do not link the Box2D arms of engine/reach.
regrasp_layer(app_reach
  SOURCES
    src/evolve_run.cc
    src/evolve_study.cc
  PUBLIC_DEPS regrasp::formats_reach regrasp::bus_reach)
