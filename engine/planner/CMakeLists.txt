regrasp_layer(planner
  SOURCES
    src/inspect.cc
    src/random_scene.cc
    src/cf_tree.cc
    src/planner.cc
    src/replay.cc
  PUBLIC_DEPS regrasp::mechanics)
