// The searches of the reaching experiment: the microbial GA (Harvey) and CMA-ES (Hansen), on a
// generic fitness function and on the experiment itself (reach.md; defects 6, 8, 9).
// docs/reach-search.md gives the details and the measurements; in short:
//
// Microbial GA (Harvey 2009). A round shuffles the population into population/2 disjoint pairs
// (Fisher-Yates on Rng(seed)) = population/2 tournaments, evaluated in parallel; both members of
// pair k are scored on the targets of stream (first tournament of the round + k). The loser takes
// each gene from the winner with probability `recombination`, then each gene is creep-mutated
// with probability `mutation_probability` by N(0, mutation_sd) and clipped to [0, 1]; the winner
// is never modified; ties go to the first of the pair. An epoch is two rounds (population
// tournaments); the budget is rounded up to whole rounds. EpochStats are over each individual's
// most recent fitness.
//
// CMA-ES (Hansen, arXiv:1604.00772, Table 1 defaults, positive weights). Mean 0.5, sigma 0.3;
// candidates are reflected into [0, 1] to be scored (the distribution itself is unbounded); the
// lambda candidates of generation g share the targets of stream g. The evaluation budget is the
// GA's (2 x tournaments, after its rounding); an epoch is 2 x population evaluations' worth of
// generations. EpochStats are over the current generation.
//
// Both: the search's own draws come from Rng(seed) on the calling thread in a fixed order, the
// targets from Rng(seed).Fork(stream); evaluations run on `jobs` threads and are gathered by
// index, so results are identical for any jobs. The returned best_genes is the best of the final
// population (CMA-ES: the final mean and the best candidate of each of the last generations) on
// the validation targets, stream kValidationStream = 2^62 + 1 (20 targets). Bad search
// settings throw InputError naming the key.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "regrasp/reach/experiment.h"

namespace regrasp::reach {

/// Random streams of a run with seed s (base::Rng(s).Fork(stream)); streams 0 <= k < 2^62 are the
/// fitness targets of GA tournament / CMA-ES generation k.
/// The validation targets (the best genotype's pick, the evolve run's best_eval.csv).
inline constexpr std::uint64_t kValidationStream = (std::uint64_t{1} << 62) + 1;
/// Its NextU64() seeds a study's fresh-target re-test.
inline constexpr std::uint64_t kRetestStream = (std::uint64_t{1} << 62) + 2;
/// kRandomGenotypeStream + i: eval-agent's random genotype i (seed --seed).
inline constexpr std::uint64_t kRandomGenotypeStream = (std::uint64_t{1} << 62) + 3;

/// The generic optimisers see only this: fitness of genes (each in [0, 1]) on the targets of
/// substream `stream`, evaluated by worker thread `worker` (0 <= worker < jobs; lets the caller
/// keep one ArmWorld per worker). Called concurrently from different workers.
using FitnessFn =
    std::function<double(std::span<const double> genes, std::uint64_t stream, int worker)>;

/// Statistics of one epoch.
struct EpochStats {
  int epoch = 0;
  std::int64_t tournaments = 0;  // cumulative
  std::int64_t evaluations = 0;  // cumulative
  double best = 0, mean = 0, worst = 0;
};

struct EvolveOptions {
  std::uint64_t seed = 1;
  int jobs = 1;
  std::optional<std::int64_t> tournaments;          // overrides def.search.tournaments
  std::function<void(const EpochStats&)> on_epoch;  // called in order, on the calling thread
  const std::atomic<bool>* cancel = nullptr;
};

struct EvolveResult {
  std::vector<EpochStats> epochs;
  std::vector<double> best_genes;
  double best_fitness = 0;  // on the validation targets
  std::int64_t evaluations = 0;
  bool cancelled = false;
};

/// The two optimisers on a generic fitness (tested on synthetic functions). `validate` gives the
/// validation fitness used to pick best_genes.
EvolveResult RunMicrobialGa(const SearchDef& search, int genes, const FitnessFn& fitness,
                            const FitnessFn& validate, const EvolveOptions& options);
EvolveResult RunCmaEs(const SearchDef& search, int genes, const FitnessFn& fitness,
                      const FitnessFn& validate, const EvolveOptions& options);

/// The experiment: def.search.method on Evaluate() with one ArmWorld per worker. Result
/// independent of jobs (same numbers, byte for byte).
EvolveResult Evolve(const ExperimentDef& def, const EvolveOptions& options);

/// Validation/re-test: mean per-target fitness (and the paper's fitness) of genes over `count`
/// fresh targets drawn from Rng(seed), evaluated one target at a time over `jobs` threads.
struct ReTest {
  double mean_per_target = 0;
  double fitness = 0;
  std::vector<double> per_target;
  /// Per target, where the hands are when it disappears: the smaller D_T (distance from a hand's
  /// surface to the target) of the hands at the trial's last step, m; 0 = touching it.
  std::vector<double> final_distance_m;
};
/// The share of targets reached and held: `final_distance_m` at or below `within_m` (0 for none).
double FractionReached(const ReTest& retest, double within_m);
ReTest EvaluateOnFreshTargets(const ExperimentDef& def, std::span<const double> genes, int count,
                              std::uint64_t seed, int jobs = 1);

}  // namespace regrasp::reach
