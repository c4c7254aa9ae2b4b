// consumer SCENE OUT_DIR: plans a scene file through regrasp's public API, as `regrasp plan`
// does, writes OUT_DIR/plan.json and trajectory.csv and prints the status ("found", ...).
// Built against an installed regrasp by tests/tools/install_test.py.
#include <cstdio>
#include <exception>
#include <string>

#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/planner.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer SCENE OUT_DIR\n");
    return 1;
  }
  try {
    const regrasp::planner::Scene scene = regrasp::formats::LoadSceneFile(argv[1]);
    const regrasp::planner::Plan plan = regrasp::planner::PlanScene(scene);
    regrasp::formats::WritePlanFiles(plan, argv[2]);
    std::printf("%s\n", std::string(regrasp::planner::ToString(plan.status)).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: error: %s\n", e.what());
    return 1;
  }
}
