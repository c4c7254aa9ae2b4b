// How planning cost grows with the object's vertex count: BM_PlanRandomObject/<sides>/<method>
// (method 0: thesis, 1: contact) plans a seeded corpus of random objects with that many
// vertices (kScenesPerCount of them, kContactScenesPerCount for the contact method;
// planner/random_scene.h, default generator options: thesis hand, circumradius 14..28,
// max_nodes kRandomSceneMaxNodes per tree) in-process with planner::PlanScene, without the
// wall-clock limit, so every run does the same work. One iteration plans the whole corpus of
// that vertex count once.
//
// Counters (per scene, averaged over the corpus): method (0 thesis, 1 contact), scenes, nodes
// (both trees), nodes_max, steps (quasi-static increments), found / exhausted / budget
// (fractions of the corpus), plan_s (wall time per scene, seconds). `make scaling` runs these
// into out/scaling.json and draws them (`regrasp-plot scaling`); docs/corpus.md has the numbers.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include "regrasp/planner/planner.h"
#include "regrasp/planner/random_scene.h"

namespace regrasp::planner {
namespace {

// Corpus: scenes 0..kScenesPerCount-1 of seed kScalingSeed for each vertex count (docs/corpus.md);
// the contact method, 5-30 times as costly, plans the first kContactScenesPerCount of them.
constexpr std::uint64_t kScalingSeed = 2024;
constexpr int kScenesPerCount = 10;
constexpr int kContactScenesPerCount = 3;

void BM_PlanRandomObject(benchmark::State& st) {
  const int sides = static_cast<int>(st.range(0));
  const PlannerMethod method = st.range(1) == 0 ? PlannerMethod::kThesis : PlannerMethod::kContact;
  RandomSceneOptions options;
  options.min_sides = sides;
  options.max_sides = sides;
  std::vector<Scene> corpus;
  const int count = method == PlannerMethod::kThesis ? kScenesPerCount : kContactScenesPerCount;
  for (int k = 0; k < count; ++k) {
    corpus.push_back(RandomScene(options, kScalingSeed, static_cast<std::uint64_t>(k)));
    corpus.back().planner.method = method;
  }
  PlanOptions plan_options;
  plan_options.use_time_limit = false;
  double nodes = 0, nodes_max = 0, steps = 0, found = 0, exhausted = 0, budget = 0, seconds = 0;
  int plans = 0;
  for (auto _ : st) {
    for (const Scene& scene : corpus) {
      const auto t0 = std::chrono::steady_clock::now();
      const Plan plan = PlanScene(scene, plan_options);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      benchmark::DoNotOptimize(plan);
      const double n = plan.stats.nodes_start_tree + plan.stats.nodes_goal_tree;
      nodes += n;
      nodes_max = std::max(nodes_max, n);
      steps += static_cast<double>(plan.stats.steps);
      found += plan.status == PlanStatus::kFound ? 1 : 0;
      exhausted += plan.status == PlanStatus::kExhausted ? 1 : 0;
      budget += plan.status == PlanStatus::kBudget ? 1 : 0;
      ++plans;
    }
  }
  st.counters["sides"] = sides;
  st.counters["method"] = static_cast<double>(st.range(1));
  st.counters["scenes"] = count;
  st.counters["nodes"] = nodes / plans;
  st.counters["nodes_max"] = nodes_max;
  st.counters["steps"] = steps / plans;
  st.counters["found"] = found / plans;
  st.counters["exhausted"] = exhausted / plans;
  st.counters["budget"] = budget / plans;
  st.counters["plan_s"] = seconds / plans;
}

BENCHMARK(BM_PlanRandomObject)
    ->ArgsProduct({benchmark::CreateDenseRange(3, 16, 1), {0, 1}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
}  // namespace regrasp::planner
