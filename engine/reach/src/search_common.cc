// The pieces both optimisers share: the parallel map, the validation pick and the budget
// arithmetic (search_internal.h).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "regrasp/base/check.h"
#include "search_internal.h"

namespace regrasp::reach {
namespace internal {

std::vector<double> ParallelMap(int jobs, int count,
                                const std::function<double(int index, int worker)>& f) {
  REGRASP_DEMAND(jobs >= 1 && count >= 0);
  std::vector<double> values(static_cast<std::size_t>(count));
  const int threads = std::min(jobs, count);
  if (threads <= 1) {
    for (int i = 0; i < count; ++i) values[i] = f(i, 0);
    return values;
  }
  // Threads are started per batch: a batch (a GA round, a CMA-ES generation) holds tens of
  // evaluations of milliseconds each, so starting threads costs well under 1 % and no pool has
  // to outlive a search. Items are taken from a shared counter (a slow trial does not hold the
  // others up) and stored by index, so which thread ran an item never shows in the result.
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(count));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  {
    std::vector<std::jthread> pool;
    pool.reserve(static_cast<std::size_t>(threads));
    for (int worker = 0; worker < threads; ++worker) {
      pool.emplace_back([&, worker] {
        for (int i = next++; i < count && !failed.load(); i = next++) {
          try {
            values[i] = f(i, worker);
          } catch (...) {
            errors[i] = std::current_exception();
            failed = true;
          }
        }
      });
    }
  }  // joins
  for (const auto& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return values;
}

ValidationPick PickByValidation(const std::vector<std::vector<double>>& candidates,
                                const FitnessFn& validate, int jobs) {
  REGRASP_DEMAND(!candidates.empty());
  const std::vector<double> fitness = ParallelMap(
      jobs, static_cast<int>(candidates.size()),
      [&](int i, int worker) { return validate(candidates[i], kValidationStream, worker); });
  ValidationPick pick{0, fitness[0]};
  for (int i = 1; i < static_cast<int>(fitness.size()); ++i) {
    if (fitness[i] > pick.fitness) pick = {i, fitness[i]};
  }
  return pick;
}

void KeepBestByValidation(const std::vector<std::vector<double>>& candidates,
                          const FitnessFn& validate, int jobs, EvolveResult& result) {
  const ValidationPick pick = PickByValidation(candidates, validate, jobs);
  result.best_genes = candidates[pick.index];
  result.best_fitness = pick.fitness;
}

bool CancelRequested(const EvolveOptions& options, EvolveResult& result) {
  if (options.cancel != nullptr && options.cancel->load()) result.cancelled = true;
  return result.cancelled;
}

void RecordEpoch(const EpochStats& stats, const EvolveOptions& options, EvolveResult& result) {
  result.epochs.push_back(stats);
  if (options.on_epoch) options.on_epoch(stats);
}

void CheckSearchInputs(const SearchDef& search, int genes, std::int64_t tournaments,
                       const EvolveOptions& options) {
  REGRASP_DEMAND(genes >= 1);
  auto fail = [](const std::string& key, const std::string& what) {
    throw base::InputError(key + ": " + what);
  };
  if (search.population < 2) {
    fail("search.population", "must be at least 2, got " + std::to_string(search.population));
  }
  if (tournaments < 0) {
    fail("search.tournaments", "must be at least 0, got " + std::to_string(tournaments));
  }
  if (!(search.recombination >= 0.0 && search.recombination <= 1.0)) {
    fail("search.recombination",
         "must be a probability in [0, 1], got " + std::to_string(search.recombination));
  }
  if (!(search.mutation_probability >= 0.0 && search.mutation_probability <= 1.0)) {
    fail("search.mutation_probability",
         "must be a probability in [0, 1], got " + std::to_string(search.mutation_probability));
  }
  if (!(search.mutation_sd >= 0.0 && std::isfinite(search.mutation_sd))) {
    fail("search.mutation_sd",
         "must be finite and at least 0, got " + std::to_string(search.mutation_sd));
  }
  if (options.jobs < 1) fail("jobs", "must be at least 1, got " + std::to_string(options.jobs));
}

int PairsPerRound(const SearchDef& search) { return search.population / 2; }

std::int64_t GaRounds(const SearchDef& search, std::int64_t tournaments) {
  const std::int64_t pairs = PairsPerRound(search);
  REGRASP_DEMAND(pairs >= 1 && tournaments >= 0);
  return (tournaments + pairs - 1) / pairs;
}

std::int64_t GaEvaluations(const SearchDef& search, std::int64_t tournaments) {
  return 2 * PairsPerRound(search) * GaRounds(search, tournaments);
}

}  // namespace internal

}  // namespace regrasp::reach
