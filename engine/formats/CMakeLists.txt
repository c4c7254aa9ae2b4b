# The planner's files: scene files (yaml-cpp) and the scene writer, reports, plan files (JSON, CSV;
# plan.json read back), the CSV field quoting every CSV file uses, the SVG writer and the grasp
# pictures of `regrasp show`.
regrasp_layer(formats
  SOURCES
    src/yaml_reader.cc
    src/scene_file.cc
    src/scene_writer.cc
    src/report.cc
    src/plan_file.cc
    src/plan_reader.cc
    src/csv.cc
    src/svg.cc
    src/grasp_svg.cc
  PUBLIC_DEPS regrasp::planner
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)

# The reaching experiment's files, in their own library so that the planner's programs do not
# link the Box2D arms of engine/reach.
regrasp_layer(formats_reach
  SOURCES
    src/experiment_file.cc
    src/evolve_files.cc
  PUBLIC_DEPS regrasp::formats regrasp::reach
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
