# The message bus (LCM, in-memory, log file) and the plan messages.
regrasp_layer(bus
  SOURCES
    src/bus.cc
    src/plan_messages.cc
    src/tee_publisher.cc
    src/wire_check.cc
  PUBLIC_DEPS regrasp::planner
  PRIVATE_DEPS regrasp::formats yaml-cpp regrasp::lcmtypes lcm)
add_dependencies(regrasp_bus regrasp_lcmtypes_gen)

# The reaching experiment's progress messages, in their own library (see formats_reach).
regrasp_layer(bus_reach
  SOURCES
    src/evolve_messages.cc
  PUBLIC_DEPS regrasp::bus regrasp::reach
  PRIVATE_DEPS regrasp::lcmtypes lcm)
add_dependencies(regrasp_bus_reach regrasp_lcmtypes_gen)
