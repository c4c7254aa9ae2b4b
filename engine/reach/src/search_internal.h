// Private pieces of the searches (search.h), shared by search.cc, search_microbial.cc and
// search_cma_es.cc and tested directly by tests/reach/search_test.cc.
//
// Random streams of one run with seed s (base::Rng):
//   Rng(s).Fork(k), 0 <= k < 2^62   the targets of fitness stream k: GA tournament k, CMA-ES
//                                   generation k (the FitnessFn's `stream`);
//   Rng(s).Fork(2^62 + 1)           the validation targets (kValidationStream);
//   Rng(s) itself                   the search's own draws (initial population, pairings,
//                                   recombination, mutation, CMA-ES samples), taken in a fixed
//                                   order on the calling thread, so they do not depend on jobs.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "regrasp/base/random.h"
#include "regrasp/reach/experiment.h"
#include "regrasp/reach/search.h"

namespace regrasp::reach::internal {

using reach::kValidationStream;  // search.h
/// Validation targets per genotype.
inline constexpr int kValidationTargets = 20;

/// Calls f(index, worker) for every index in [0, count) on min(jobs, count) threads (worker =
/// the thread's number, 0 <= worker < jobs; jobs == 1 runs on the calling thread as worker 0) and
/// returns the values by index, so the result does not depend on scheduling. If calls throw, the
/// exception of the lowest failing index is rethrown after all threads have stopped.
std::vector<double> ParallelMap(int jobs, int count,
                                const std::function<double(int index, int worker)>& f);

/// Evaluates every candidate with validate(candidate, kValidationStream, worker) over `jobs`
/// threads and returns the index of the best (the first on ties) and its validation fitness.
/// candidates must be non-empty.
struct ValidationPick {
  int index = 0;
  double fitness = 0;
};
ValidationPick PickByValidation(const std::vector<std::vector<double>>& candidates,
                                const FitnessFn& validate, int jobs);

/// Validates `candidates` (PickByValidation) and keeps the best as result.best_genes and
/// result.best_fitness: how both searches end.
void KeepBestByValidation(const std::vector<std::vector<double>>& candidates,
                          const FitnessFn& validate, int jobs, EvolveResult& result);

/// True, with result.cancelled set, once options.cancel is raised (checked before each GA round
/// and each CMA-ES generation).
bool CancelRequested(const EvolveOptions& options, EvolveResult& result);

/// Appends `stats` to result.epochs and reports them to options.on_epoch.
void RecordEpoch(const EpochStats& stats, const EvolveOptions& options, EvolveResult& result);

/// Checks the options both searches share; InputError naming the key and value otherwise.
void CheckSearchInputs(const SearchDef& search, int genes, std::int64_t tournaments,
                       const EvolveOptions& options);

/// Tournaments per GA round: population / 2 disjoint pairs (an odd population leaves one out).
int PairsPerRound(const SearchDef& search);
/// GA rounds for a budget of `tournaments`: rounded up to whole rounds.
std::int64_t GaRounds(const SearchDef& search, std::int64_t tournaments);
/// Evaluations the GA spends on `tournaments` (2 per tournament, whole rounds); the CMA-ES gets
/// exactly the same number.
std::int64_t GaEvaluations(const SearchDef& search, std::int64_t tournaments);

/// One microbial tournament's variation of the loser (Harvey 2009): for each gene i in order,
/// with probability search.recombination loser[i] = winner[i] (one Uniform01 draw), then with
/// probability search.mutation_probability (one Uniform01 draw) loser[i] += mutation_sd * N(0, 1)
/// (one Normal draw, only when mutating), clipped to [0, 1]. The winner is not touched.
void MicrobialVariation(const SearchDef& search, std::span<const double> winner,
                        std::span<double> loser, base::Rng& rng);

/// x folded into [0, 1] by mirror reflection at 0 and 1 (period 2: ... 1.2 -> 0.8, -0.3 -> 0.3,
/// 2.5 -> 0.5). Used to evaluate CMA-ES candidates; the distribution itself stays unbounded.
double Reflect01(double x);

/// The CMA-ES default strategy parameters for dimension n (Hansen, "The CMA Evolution Strategy:
/// A Tutorial", arXiv:1604.00772, Table 1), with positive recombination weights only (the
/// tutorial's active negative weights are not used).
struct CmaEsParameters {
  int lambda = 0;               // 4 + floor(3 ln n)
  int mu = 0;                   // floor(lambda / 2)
  std::vector<double> weights;  // mu weights, w_i proportional to ln((lambda+1)/2) - ln i, sum 1
  double mu_eff = 0;            // (sum w)^2 / sum w^2
  double c_sigma = 0;           // (mu_eff + 2) / (n + mu_eff + 5)
  double d_sigma = 0;           // 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
  double c_c = 0;               // (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)
  double c_1 = 0;               // 2 / ((n + 1.3)^2 + mu_eff)
  double c_mu = 0;              // min(1 - c_1, 2 (mu_eff - 2 + 1 / mu_eff) / ((n + 2)^2 + mu_eff))
  double chi_n = 0;             // E||N(0, I)|| ~ sqrt(n) (1 - 1 / (4n) + 1 / (21 n^2))
};
CmaEsParameters DefaultCmaEsParameters(int n);

}  // namespace regrasp::reach::internal
