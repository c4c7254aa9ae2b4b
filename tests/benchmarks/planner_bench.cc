// Whole plans (regrasp plan without writing files) for every shipped scene. The search ends on
// its own (found or exhausted) well inside the time limit, so each iteration does the same work.
#include <benchmark/benchmark.h>

#include <string>

#include "regrasp/io/scene_file.h"
#include "regrasp/planner/planner.h"

namespace regrasp::planner {
namespace {

void BM_PlanScene(benchmark::State& st, const std::string& file) {
  const Scene scene = io::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/" + file);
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

#define REGRASP_PLAN_BENCH(name) \
  BENCHMARK_CAPTURE(BM_PlanScene, name, std::string(#name ".yaml"))->Unit(benchmark::kMillisecond)->Iterations(3)

REGRASP_PLAN_BENCH(heptagon);
REGRASP_PLAN_BENCH(triangle);
REGRASP_PLAN_BENCH(square);
REGRASP_PLAN_BENCH(pentagon);
REGRASP_PLAN_BENCH(irregular);
REGRASP_PLAN_BENCH(dodecagon);
BENCHMARK_CAPTURE(BM_PlanScene, two_link, std::string("two-link.yaml"))->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace regrasp::planner
