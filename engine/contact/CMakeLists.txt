regrasp_layer(contact
  SOURCES
    src/contact.cc
    src/contact_finder.cc
    src/contact_formation.cc
  PUBLIC_DEPS regrasp::geometry
  PRIVATE_DEPS box2d::box2d)
