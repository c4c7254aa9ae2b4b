# One library per layer. Dependencies point one way only (checked by tests/layering_test.py):
#   base <- geometry <- contact <- mechanics <- planner <- formats <- bus <- app <- tools
#   base <- geometry <- reach;  formats + reach <- formats_reach;  bus + reach <- bus_reach
function(regrasp_layer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(regrasp_${name} STATIC ${ARG_SOURCES})
  add_library(regrasp::${name} ALIAS regrasp_${name})
  # Installed as regrasp::<name> too (cmake/install.cmake), headers under <prefix>/include.
  set_target_properties(regrasp_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(regrasp_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(regrasp_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_property(GLOBAL APPEND PROPERTY REGRASP_LAYER_TARGETS regrasp_${name})
  set_property(GLOBAL APPEND PROPERTY REGRASP_LAYER_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)
endfunction()

add_subdirectory(base)
add_subdirectory(geometry)
add_subdirectory(reach)
add_subdirectory(contact)
add_subdirectory(mechanics)
add_subdirectory(planner)
add_subdirectory(formats)
add_subdirectory(bus)
add_subdirectory(app)
