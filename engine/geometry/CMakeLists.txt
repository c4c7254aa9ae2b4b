regrasp_layer(geometry
  SOURCES
    src/pose2.cc
    src/polygon.cc
    src/hand.cc
  PUBLIC_DEPS regrasp::base
  PRIVATE_DEPS CGAL::CGAL)
