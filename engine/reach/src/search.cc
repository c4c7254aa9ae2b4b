// The experiment's searches on the reach engine (the optimisers are in search_microbial.cc and
// search_cma_es.cc, their shared pieces in search_common.cc).
#include "regrasp/reach/search.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/random.h"
#include "regrasp/reach/arm_world.h"
#include "regrasp/reach/genotype.h"
#include "regrasp/reach/trial.h"
#include "search_internal.h"

namespace regrasp::reach {
namespace {

// One ArmWorld per worker thread: a world is not thread-safe, and Evaluate() resets it per
// target, so which world runs a trial never changes the result.
class Worlds {
 public:
  Worlds(const ExperimentDef& def, int jobs) {
    for (int w = 0; w < jobs; ++w) worlds_.push_back(std::make_unique<ArmWorld>(def));
  }
  ArmWorld& operator[](int worker) {
    REGRASP_DEMAND(worker >= 0 && worker < static_cast<int>(worlds_.size()));
    return *worlds_[worker];
  }

 private:
  std::vector<std::unique_ptr<ArmWorld>> worlds_;
};

}  // namespace

EvolveResult Evolve(const ExperimentDef& def, const EvolveOptions& options) {
  if (options.jobs < 1)
    throw base::InputError("jobs: must be at least 1, got " + std::to_string(options.jobs));
  if (def.trials.targets < 1) {
    throw base::InputError("trials.targets: must be at least 1, got " +
                           std::to_string(def.trials.targets));
  }
  Worlds worlds(def, options.jobs);
  // options.seed, not def.seed: the caller resolves def.seed against a --seed override.
  const base::Rng root(options.seed);
  // The same function serves the search (def.trials.targets targets of stream k) and the
  // validation (kValidationTargets targets of kValidationStream): both are Rng(seed).Fork(stream).
  auto on_targets = [&](int count) -> FitnessFn {
    return [&def, &worlds, root, count](std::span<const double> genes, std::uint64_t stream,
                                        int worker) {
      base::Rng rng = root.Fork(stream);
      const std::vector<Target> targets = SampleTargets(def, rng, count);
      return Evaluate(def, Decode(def, genes), targets, worlds[worker]).fitness;
    };
  };
  const FitnessFn fitness = on_targets(def.trials.targets);
  const FitnessFn validate = on_targets(internal::kValidationTargets);
  const int genes = GenotypeLength(def);
  switch (def.search.method) {
    case SearchMethod::kMicrobial:
      return RunMicrobialGa(def.search, genes, fitness, validate, options);
    case SearchMethod::kCmaEs:
      return RunCmaEs(def.search, genes, fitness, validate, options);
  }
  REGRASP_DEMAND(false);
  return {};
}

ReTest EvaluateOnFreshTargets(const ExperimentDef& def, std::span<const double> genes, int count,
                              std::uint64_t seed, int jobs) {
  if (count < 1)
    throw base::InputError("targets: must be at least 1, got " + std::to_string(count));
  if (jobs < 1) throw base::InputError("jobs: must be at least 1, got " + std::to_string(jobs));
  base::Rng rng(seed);
  const std::vector<Target> targets = SampleTargets(def, rng, count);
  const Agent agent = Decode(def, genes);
  Worlds worlds(def, std::min(jobs, count));
  ReTest result;
  result.final_distance_m.assign(static_cast<std::size_t>(count), 0.0);
  result.per_target = internal::ParallelMap(jobs, count, [&](int i, int worker) {
    const Evaluation e = Evaluate(def, agent, std::span(&targets[i], 1), worlds[worker]);
    result.final_distance_m[static_cast<std::size_t>(i)] =
        e.final_distance_m.at(0);  // one writer per index
    return e.per_target.at(0);
  });
  double sum = 0.0;
  for (double f : result.per_target) sum += f;
  result.mean_per_target = sum / count;
  result.fitness = CombineFitness(def.fitness, result.per_target);
  return result;
}

double FractionReached(const ReTest& retest, double within_m) {
  if (retest.final_distance_m.empty()) return 0.0;
  std::size_t n = 0;
  for (double d : retest.final_distance_m) n += d <= within_m ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(retest.final_distance_m.size());
}

}  // namespace regrasp::reach
