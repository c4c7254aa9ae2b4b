// The microbial tournament GA (Harvey 2009, "The Microbial Genetic Algorithm"), made parallel by
// rounds: each round shuffles the population into disjoint pairs, so the tournaments of a round
// touch different individuals and can be evaluated at once. Harvey's sequential GA picks each
// pair independently; a round of disjoint pairs keeps his operators (the loser is infected by the
// winner and mutated, the winner survives untouched) and his selection pressure per tournament,
// and only forbids one individual from playing twice in the same round.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/random.h"
#include "regrasp/reach/search.h"
#include "search_internal.h"

namespace regrasp::reach {
namespace internal {

void MicrobialVariation(const SearchDef& search, std::span<const double> winner,
                        std::span<double> loser, base::Rng& rng) {
  REGRASP_DEMAND(winner.size() == loser.size());
  for (std::size_t i = 0; i < loser.size(); ++i) {
    // Both uniforms are always drawn, so the stream advances the same way whatever the rates.
    if (rng.Uniform01() < search.recombination) loser[i] = winner[i];
    if (rng.Uniform01() < search.mutation_probability) {
      loser[i] = std::clamp(loser[i] + search.mutation_sd * rng.Normal(), 0.0, 1.0);
    }
  }
}

}  // namespace internal

EvolveResult RunMicrobialGa(const SearchDef& search, int genes, const FitnessFn& fitness,
                            const FitnessFn& validate, const EvolveOptions& options) {
  const std::int64_t tournaments = options.tournaments.value_or(search.tournaments);
  internal::CheckSearchInputs(search, genes, tournaments, options);
  const int population_size = search.population;
  const int pairs = internal::PairsPerRound(search);
  const std::int64_t rounds = internal::GaRounds(search, tournaments);

  // All of the search's own randomness comes from Rng(seed) on this thread, in a fixed order
  // (initial population, then per round: the pairing, then each pair's variation in pair order),
  // so it cannot depend on jobs. Targets come from the tournament's stream inside `fitness`.
  base::Rng rng(options.seed);
  std::vector<std::vector<double>> population(population_size, std::vector<double>(genes));
  for (auto& individual : population) {
    for (double& gene : individual) gene = rng.Uniform01();
  }
  std::vector<double> latest(population_size, 0.0);  // each individual's most recent fitness
  std::vector<char> evaluated(population_size, 0);
  std::vector<int> order(population_size);
  std::iota(order.begin(), order.end(), 0);

  EvolveResult result;
  std::int64_t rounds_done = 0;
  int rounds_in_epoch = 0;
  auto close_epoch = [&] {
    EpochStats stats;
    stats.epoch = static_cast<int>(result.epochs.size());
    stats.tournaments = rounds_done * pairs;
    stats.evaluations = result.evaluations;
    bool first = true;
    double sum = 0.0;
    int n = 0;
    for (int i = 0; i < population_size; ++i) {
      if (!evaluated[i]) continue;
      stats.best = first ? latest[i] : std::max(stats.best, latest[i]);
      stats.worst = first ? latest[i] : std::min(stats.worst, latest[i]);
      first = false;
      sum += latest[i];
      ++n;
    }
    stats.mean = n > 0 ? sum / n : 0.0;
    result.epochs.push_back(stats);
    rounds_in_epoch = 0;
    if (options.on_epoch) options.on_epoch(stats);
  };

  for (std::int64_t round = 0; round < rounds; ++round) {
    if (options.cancel != nullptr && options.cancel->load()) {
      result.cancelled = true;
      break;
    }
    // Fisher-Yates shuffle; pair k is (order[2k], order[2k + 1]).
    for (int i = population_size - 1; i > 0; --i) {
      std::swap(order[i], order[rng.UniformInt(static_cast<std::uint64_t>(i) + 1)]);
    }
    const std::int64_t first_tournament = round * pairs;
    // Both members of pair k are evaluated on stream first_tournament + k: the same targets.
    const std::vector<double> values =
        internal::ParallelMap(options.jobs, 2 * pairs, [&](int item, int worker) {
          const int pair = item / 2;
          return fitness(population[order[item]],
                         static_cast<std::uint64_t>(first_tournament + pair), worker);
        });
    for (int k = 0; k < pairs; ++k) {
      const int a = order[2 * k];
      const int b = order[2 * k + 1];
      REGRASP_DEMAND(!std::isnan(values[2 * k]) && !std::isnan(values[2 * k + 1]));
      latest[a] = values[2 * k];
      latest[b] = values[2 * k + 1];
      evaluated[a] = evaluated[b] = 1;
      const bool a_wins = latest[a] >= latest[b];  // ties: the first of the pair wins
      const int winner = a_wins ? a : b;
      const int loser = a_wins ? b : a;
      internal::MicrobialVariation(search, population[winner], population[loser], rng);
    }
    result.evaluations += 2 * pairs;
    ++rounds_done;
    // An epoch is two rounds: population tournaments, one "generation" of Harvey's GA.
    if (++rounds_in_epoch == 2 || round + 1 == rounds) close_epoch();
  }
  if (rounds_in_epoch > 0) close_epoch();  // cancelled half-way through an epoch

  const internal::ValidationPick pick =
      internal::PickByValidation(population, validate, options.jobs);
  result.best_genes = population[pick.index];
  result.best_fitness = pick.fitness;
  return result;
}

}  // namespace regrasp::reach
