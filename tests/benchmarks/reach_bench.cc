// Benchmarks of the reaching experiment's inner loop (docs/reach-engine.md): simulated steps per
// second (world step + controller, one and two arms) and full evaluations per second (5 targets
// of 800-1400 steps, as the search runs them). Random genotypes from a fixed seed.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "regrasp/base/random.h"
#include "regrasp/reach/arm_world.h"
#include "regrasp/reach/genotype.h"
#include "regrasp/reach/trial.h"

namespace regrasp::reach {
namespace {

ExperimentDef Def(Variant v) {
  ExperimentDef def;
  def.variant = v;
  return def;
}

Agent RandomAgent(const ExperimentDef& def, std::uint64_t seed) {
  base::Rng rng(seed);
  std::vector<double> genes(GenotypeLength(def));
  for (double& g : genes) g = rng.Uniform01();
  return Decode(def, genes);
}

// One simulated step as Evaluate runs it: controller inputs, CTRNN step and torques for every
// arm, one world step, the hand distances. The world is reset every 1000 steps (a new target).
void BM_ArmSteps(benchmark::State& st) {
  const ExperimentDef def = Def(static_cast<Variant>(st.range(0)));
  const int arms = ArmCount(def.variant);
  const Agent agent = RandomAgent(def, 3);
  ArmWorld world(def);
  std::vector<Ctrnn> nets;
  for (const ArmController& c : agent.arms) nets.emplace_back(c.ctrnn);
  const geometry::Vec2 p_T{0.3, 0.9};
  std::vector<double> torques(2 * arms);
  double sink = 0.0;
  int step = 0;
  for (auto _ : st) {
    if (++step == 1000) {
      st.PauseTiming();
      world.Reset();
      for (Ctrnn& n : nets) n.Reset();
      step = 0;
      st.ResumeTiming();
    }
    for (int a = 0; a < arms; ++a) {
      nets[a].Step(def.trials.dt_s, ControllerInputs(def, world.State(a), a, p_T));
      const std::array<double, 2> tau = ArmTorques(def, agent.arms[a], nets[a]);
      torques[2 * a] = tau[0];
      torques[2 * a + 1] = tau[1];
    }
    world.Step(torques);
    for (int a = 0; a < arms; ++a) sink += world.HandDistance(a, p_T);
  }
  benchmark::DoNotOptimize(sink);
  st.SetItemsProcessed(st.iterations());
  st.SetLabel(std::string(VariantName(def.variant)) + ": items = steps");
}
BENCHMARK(BM_ArmSteps)
    ->Arg(static_cast<int>(Variant::kUcu))
    ->Arg(static_cast<int>(Variant::kFsu))
    ->Arg(static_cast<int>(Variant::kUcb))
    ->Arg(static_cast<int>(Variant::kFsb));

// One full evaluation (Evaluate: 5 targets, resets, 50 settle steps each, 800-1400 steps each).
void BM_Evaluation(benchmark::State& st) {
  const ExperimentDef def = Def(static_cast<Variant>(st.range(0)));
  const Agent agent = RandomAgent(def, 4);
  base::Rng rng(5);
  const std::vector<Target> targets = SampleTargets(def, rng, def.trials.targets);
  std::int64_t steps = 0;
  for (const Target& t : targets) steps += t.steps;
  ArmWorld world(def);
  for (auto _ : st) benchmark::DoNotOptimize(Evaluate(def, agent, targets, world).fitness);
  st.SetItemsProcessed(st.iterations());
  st.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps) * st.iterations(), benchmark::Counter::kIsRate);
  st.SetLabel(std::string(VariantName(def.variant)) + ": items = evaluations");
}
BENCHMARK(BM_Evaluation)
    ->Arg(static_cast<int>(Variant::kUcu))
    ->Arg(static_cast<int>(Variant::kUcb))
    ->Arg(static_cast<int>(Variant::kFsb))
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace regrasp::reach
