regrasp_layer(io
  SOURCES
    src/scene_file.cc
    src/scene_writer.cc
    src/report.cc
    src/plan_file.cc
    src/plan_reader.cc
    src/bus.cc
    src/plan_messages.cc
    src/daemon.cc
    src/version.cc
    src/yaml_reader.cc
    src/temp_file.cc
    src/experiment_file.cc
    src/evolve_files.cc
    src/evolve_messages.cc
    src/batch.cc
    src/batch_sha256.cc
    src/batch_runner.cc
    src/atlas.cc
    src/compare.cc
  PUBLIC_DEPS regrasp::planner regrasp::reach
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json regrasp::lcmtypes lcm)
add_dependencies(regrasp_io regrasp_lcmtypes_gen)

# The git commit, read at every build (cmake/git_commit.cmake) into a generated header.
set(REGRASP_GIT_HEADER ${PROJECT_BINARY_DIR}/generated/regrasp_git_commit.h)
add_custom_target(regrasp_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${REGRASP_GIT_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${REGRASP_GIT_HEADER}
  COMMENT "Reading the git commit")
add_dependencies(regrasp_io regrasp_git_commit)
target_include_directories(regrasp_io PRIVATE ${PROJECT_BINARY_DIR}/generated)
set_source_files_properties(src/version.cc PROPERTIES
  COMPILE_DEFINITIONS REGRASP_PROJECT_VERSION="${PROJECT_VERSION}")
