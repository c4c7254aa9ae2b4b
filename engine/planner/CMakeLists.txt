regrasp_layer(planner
  SOURCES
    src/inspect.cc
  PUBLIC_DEPS regrasp::mechanics)
