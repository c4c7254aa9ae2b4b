// Whole plans (regrasp plan without writing files) for every shipped scene, by both planner
// methods side by side (the scene's own planner.method overridden). Every search ends on its own
// — found, exhausted, or the node budget of scenes/two-link.yaml — with no wall-clock limit, so
// each iteration does the same work.
#include <benchmark/benchmark.h>

#include <string>

#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/planner.h"

namespace regrasp::planner {
namespace {

void BM_PlanScene(benchmark::State& st, const std::string& file, PlannerMethod method) {
  Scene scene = formats::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/" + file);
  scene.planner.method = method;
  PlanOptions options;
  options.use_time_limit = false;
  Plan plan;
  for (auto _ : st) {
    plan = PlanScene(scene, options);
    benchmark::DoNotOptimize(plan);
  }
  st.counters["nodes"] = plan.stats.nodes_start_tree + plan.stats.nodes_goal_tree;
  st.counters["steps"] = static_cast<double>(plan.stats.steps);
  st.counters["cf_transitions"] = plan.stats.cf_transitions;
  st.SetLabel(std::string(ToString(plan.status)));
}

#define REGRASP_PLAN_BENCH(name, file)                                                        \
  BENCHMARK_CAPTURE(BM_PlanScene, name##_thesis, std::string(file), PlannerMethod::kThesis)   \
      ->Unit(benchmark::kMillisecond)                                                         \
      ->Iterations(3);                                                                        \
  BENCHMARK_CAPTURE(BM_PlanScene, name##_contact, std::string(file), PlannerMethod::kContact) \
      ->Unit(benchmark::kMillisecond)                                                         \
      ->Iterations(1)

REGRASP_PLAN_BENCH(heptagon, "heptagon.yaml");
REGRASP_PLAN_BENCH(heptagon_slide, "heptagon-slide.yaml");
REGRASP_PLAN_BENCH(hexagon_roll, "hexagon-roll.yaml");
REGRASP_PLAN_BENCH(triangle, "triangle.yaml");
REGRASP_PLAN_BENCH(square, "square.yaml");
REGRASP_PLAN_BENCH(pentagon, "pentagon.yaml");
REGRASP_PLAN_BENCH(irregular, "irregular.yaml");
REGRASP_PLAN_BENCH(dodecagon, "dodecagon.yaml");
REGRASP_PLAN_BENCH(two_link, "two-link.yaml");

}  // namespace
}  // namespace regrasp::planner
