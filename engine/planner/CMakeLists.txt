regrasp_layer(planner
  SOURCES
    src/inspect.cc
    src/random_scene.cc
    src/cf_tree.cc
    src/planner.cc
    src/search.cc
    src/expansion.cc
    src/connection.cc
    src/verification.cc
    src/replay.cc
  PUBLIC_DEPS regrasp::mechanics)
