regrasp_layer(mechanics
  SOURCES
    src/grasp.cc
  PUBLIC_DEPS regrasp::contact)
