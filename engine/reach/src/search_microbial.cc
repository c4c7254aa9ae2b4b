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

namespace {

// The GA's population and what is known of it.
struct Population {
  std::vector<std::vector<double>> genes;
  std::vector<double> latest;   // each individual's most recent fitness
  std::vector<char> evaluated;  // whether it has one yet
  std::vector<int> order;       // the pairing of the current round
};

// Every gene uniform in [0, 1], individual by individual, from `rng`.
Population RandomPopulation(int size, int genes, base::Rng& rng) {
  Population p;
  p.genes.assign(size, std::vector<double>(genes));
  for (auto& individual : p.genes) {
    for (double& gene : individual) gene = rng.Uniform01();
  }
  p.latest.assign(size, 0.0);
  p.evaluated.assign(size, 0);
  p.order.resize(size);
  std::iota(p.order.begin(), p.order.end(), 0);
  return p;
}

// Best, mean and worst of the latest fitness of the individuals evaluated so far.
void SetPopulationStats(const Population& p, EpochStats& stats) {
  bool first = true;
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < p.latest.size(); ++i) {
    if (!p.evaluated[i]) continue;
    stats.best = first ? p.latest[i] : std::max(stats.best, p.latest[i]);
    stats.worst = first ? p.latest[i] : std::min(stats.worst, p.latest[i]);
    first = false;
    sum += p.latest[i];
    ++n;
  }
  stats.mean = n > 0 ? sum / n : 0.0;
}

// One round of `pairs` tournaments, the first numbered first_tournament: a Fisher-Yates shuffle
// pairs the population (pair k is order[2k], order[2k + 1]); both members of pair k are
// evaluated on stream first_tournament + k (the same targets); each loser is varied in pair order.
void PlayRound(const SearchDef& search, const FitnessFn& fitness, int jobs,
               std::int64_t first_tournament, int pairs, Population& p, base::Rng& rng) {
  for (int i = static_cast<int>(p.order.size()) - 1; i > 0; --i) {
    std::swap(p.order[i], p.order[rng.UniformInt(static_cast<std::uint64_t>(i) + 1)]);
  }
  const std::vector<double> values =
      internal::ParallelMap(jobs, 2 * pairs, [&](int item, int worker) {
        const int pair = item / 2;
        return fitness(p.genes[p.order[item]], static_cast<std::uint64_t>(first_tournament + pair),
                       worker);
      });
  for (int k = 0; k < pairs; ++k) {
    const int a = p.order[2 * k];
    const int b = p.order[2 * k + 1];
    REGRASP_DEMAND(!std::isnan(values[2 * k]) && !std::isnan(values[2 * k + 1]));
    p.latest[a] = values[2 * k];
    p.latest[b] = values[2 * k + 1];
    p.evaluated[a] = p.evaluated[b] = 1;
    const bool a_wins = p.latest[a] >= p.latest[b];  // ties: the first of the pair wins
    const int winner = a_wins ? a : b;
    const int loser = a_wins ? b : a;
    internal::MicrobialVariation(search, p.genes[winner], p.genes[loser], rng);
  }
}

}  // namespace

EvolveResult RunMicrobialGa(const SearchDef& search, int genes, const FitnessFn& fitness,
                            const FitnessFn& validate, const EvolveOptions& options) {
  const std::int64_t tournaments = options.tournaments.value_or(search.tournaments);
  internal::CheckSearchInputs(search, genes, tournaments, options);
  const int pairs = internal::PairsPerRound(search);
  const std::int64_t rounds = internal::GaRounds(search, tournaments);

  // All of the search's own randomness comes from Rng(seed) on this thread, in a fixed order
  // (initial population, then per round: the pairing, then each pair's variation in pair order),
  // so it cannot depend on jobs. Targets come from the tournament's stream inside `fitness`.
  base::Rng rng(options.seed);
  Population population = RandomPopulation(search.population, genes, rng);

  EvolveResult result;
  std::int64_t rounds_done = 0;
  int rounds_in_epoch = 0;
  auto close_epoch = [&] {
    EpochStats stats;
    stats.epoch = static_cast<int>(result.epochs.size());
    stats.tournaments = rounds_done * pairs;
    stats.evaluations = result.evaluations;
    SetPopulationStats(population, stats);
    rounds_in_epoch = 0;
    internal::RecordEpoch(stats, options, result);
  };
  for (std::int64_t round = 0; round < rounds; ++round) {
    if (internal::CancelRequested(options, result)) break;
    PlayRound(search, fitness, options.jobs, round * pairs, pairs, population, rng);
    result.evaluations += 2 * pairs;
    ++rounds_done;
    // An epoch is two rounds: population tournaments, one "generation" of Harvey's GA.
    if (++rounds_in_epoch == 2 || round + 1 == rounds) close_epoch();
  }
  if (rounds_in_epoch > 0) close_epoch();  // cancelled half-way through an epoch

  internal::KeepBestByValidation(population.genes, validate, options.jobs, result);
  return result;
}

}  // namespace regrasp::reach
