// Tests of regrasp/reach/search.h. The optimisers are tested on synthetic fitness functions
// (fast, exact); the private helpers of engine/reach/src/search_internal.h (the single-tournament
// variation, reflection, the CMA-ES parameters, the parallel map) are tested directly, which is
// why this file includes that private header.
#include "regrasp/reach/search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "../../engine/reach/src/search_internal.h"
#include "regrasp/base/check.h"
#include "regrasp/base/random.h"
#include "regrasp/reach/arm_world.h"
#include "regrasp/reach/genotype.h"
#include "regrasp/reach/trial.h"

namespace regrasp::reach {
namespace {

using Genes = std::vector<double>;
using Objective = std::function<double(std::span<const double> genes, std::uint64_t stream)>;

// Every call a search makes to its fitness function, in call order.
struct Call {
  Genes genes;
  std::uint64_t stream = 0;
  int worker = 0;
  double value = 0;
};

class Recorder {
 public:
  explicit Recorder(Objective f) : f_(std::move(f)) {}
  FitnessFn Fn() {
    return [this](std::span<const double> genes, std::uint64_t stream, int worker) {
      const double value = f_(genes, stream);
      std::lock_guard lock(mutex_);
      calls_.push_back({Genes(genes.begin(), genes.end()), stream, worker, value});
      return value;
    };
  }
  const std::vector<Call>& calls() const { return calls_; }

 private:
  Objective f_;
  std::mutex mutex_;
  std::vector<Call> calls_;
};

// A separable quadratic with its maximum 1 at c_i = 0.2 + 0.6 i / (n - 1).
double Quadratic(std::span<const double> g) {
  const int n = static_cast<int>(g.size());
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double c = 0.2 + 0.6 * i / std::max(1, n - 1);
    sum += (g[i] - c) * (g[i] - c);
  }
  return 1.0 - sum / n;
}

// A per-stream offset in [0, 10): the same for both members of a tournament (or a CMA-ES
// generation) if and only if they share the stream, so it ruins any search that compares
// candidates across streams.
double StreamOffset(std::uint64_t stream) { return 10.0 * base::Rng(stream).Uniform01(); }

FitnessFn Plain(Objective f) {
  return [f](std::span<const double> g, std::uint64_t s, int) { return f(g, s); };
}

EvolveOptions Options(std::uint64_t seed, int jobs = 1, const std::atomic<bool>* cancel = nullptr) {
  EvolveOptions o;
  o.seed = seed;
  o.jobs = jobs;
  o.cancel = cancel;
  return o;
}

SearchDef Ga(int population, std::int64_t tournaments) {
  SearchDef s;
  s.population = population;
  s.tournaments = tournaments;
  return s;
}

void ExpectSameResult(const EvolveResult& a, const EvolveResult& b) {
  ASSERT_EQ(a.epochs.size(), b.epochs.size());
  for (std::size_t i = 0; i < a.epochs.size(); ++i) {
    EXPECT_EQ(a.epochs[i].epoch, b.epochs[i].epoch);
    EXPECT_EQ(a.epochs[i].tournaments, b.epochs[i].tournaments);
    EXPECT_EQ(a.epochs[i].evaluations, b.epochs[i].evaluations);
    EXPECT_EQ(a.epochs[i].best, b.epochs[i].best);  // exact: byte-identical results
    EXPECT_EQ(a.epochs[i].mean, b.epochs[i].mean);
    EXPECT_EQ(a.epochs[i].worst, b.epochs[i].worst);
  }
  EXPECT_EQ(a.best_genes, b.best_genes);
  EXPECT_EQ(a.best_fitness, b.best_fitness);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.cancelled, b.cancelled);
}

// ---------------------------------------------------------------------------------------------
// The parallel map and the budget arithmetic.

// Values come back by index and every worker number is below jobs, for 1 to 3 jobs.
TEST(ParallelMapTest, ResultsByIndexWorkersBelowJobs) {
  for (int jobs = 1; jobs <= 3; ++jobs) {
    std::mutex m;
    std::set<int> workers;
    const std::vector<double> v = internal::ParallelMap(jobs, 100, [&](int i, int worker) {
      std::lock_guard lock(m);
      workers.insert(worker);
      return 1.0 * i * i;
    });
    ASSERT_EQ(v.size(), 100u);
    for (int i = 0; i < 100; ++i) EXPECT_EQ(v[i], 1.0 * i * i);
    EXPECT_GE(*workers.begin(), 0);
    EXPECT_LT(*workers.rbegin(), jobs);
  }
}

// When several items throw, the exception of the lowest index is the one rethrown.
TEST(ParallelMapTest, RethrowsLowestFailingIndex) {
  for (int jobs = 1; jobs <= 3; ++jobs) {
    try {
      (void)internal::ParallelMap(jobs, 60, [](int i, int) -> double {
        if (i == 7 || i == 50) throw std::runtime_error("item " + std::to_string(i));
        return i;
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 7");
    }
  }
}

// The budget is rounded up to whole rounds of population / 2 tournaments (hand counts).
TEST(MicrobialGaTest, BudgetRoundsUpToWholeRounds) {
  EXPECT_EQ(internal::GaRounds(Ga(40, 0), 0), 0);
  EXPECT_EQ(internal::GaRounds(Ga(40, 0), 20), 1);
  EXPECT_EQ(internal::GaRounds(Ga(40, 0), 21), 2);
  EXPECT_EQ(internal::GaEvaluations(Ga(40, 0), 21), 80);
  EXPECT_EQ(internal::GaEvaluations(Ga(7, 0), 4), 12);  // 3 pairs a round, 2 rounds
}

// ---------------------------------------------------------------------------------------------
// The microbial GA's single tournament (search_internal.h MicrobialVariation).

// Recombination alone: each loser gene is the winner's with probability 0.6 (200 000 Bernoulli
// trials: tolerance 5 binomial sd = 0.0055), else unchanged; the winner is never written.
TEST(MicrobialGaTest, RecombinationProbability) {
  SearchDef s;
  s.recombination = 0.6;
  s.mutation_probability = 0.0;
  base::Rng rng(3);
  const Genes winner(100, 1.0);
  const int tournaments = 2000;
  long taken = 0;
  for (int t = 0; t < tournaments; ++t) {
    Genes loser(100, 0.0);
    internal::MicrobialVariation(s, winner, loser, rng);
    for (double g : loser) {
      ASSERT_TRUE(g == 0.0 || g == 1.0);
      taken += g == 1.0;
    }
  }
  const double n = 100.0 * tournaments;
  EXPECT_NEAR(taken / n, 0.6, 5 * std::sqrt(0.6 * 0.4 / n));
}

// Mutation alone: a gene is mutated with probability 0.5 (100 000 trials: 5 sd = 0.0079) by
// N(0, 0.01): the changes have mean 0 (5 sd of the mean = 2.2e-4) and sd 0.01 (5 sd of a sample
// sd, sigma / sqrt(2 k) each, = 1.6e-4); far from the bounds, so no clipping.
TEST(MicrobialGaTest, MutationRateAndSd) {
  SearchDef s;
  s.recombination = 0.0;
  s.mutation_probability = 0.5;
  s.mutation_sd = 0.01;
  base::Rng rng(4);
  const Genes winner(100, 0.9);
  std::vector<double> changes;
  const int tournaments = 1000;
  for (int t = 0; t < tournaments; ++t) {
    Genes loser(100, 0.5);
    internal::MicrobialVariation(s, winner, loser, rng);
    for (double g : loser) {
      if (g != 0.5) changes.push_back(g - 0.5);
    }
  }
  const double n = 100.0 * tournaments;
  const double k = static_cast<double>(changes.size());
  EXPECT_NEAR(k / n, 0.5, 5 * std::sqrt(0.25 / n));
  const double mean = std::accumulate(changes.begin(), changes.end(), 0.0) / k;
  double ss = 0;
  for (double c : changes) ss += (c - mean) * (c - mean);
  EXPECT_NEAR(mean, 0.0, 5 * 0.01 / std::sqrt(k));
  EXPECT_NEAR(std::sqrt(ss / (k - 1)), 0.01, 5 * 0.01 / std::sqrt(2 * k));
}

// A huge mutation sd (1e6) still leaves every gene in [0, 1]: clipped to 0 or 1 about half each.
TEST(MicrobialGaTest, HugeMutationStaysInBounds) {
  SearchDef s;
  s.mutation_probability = 1.0;
  s.mutation_sd = 1e6;
  base::Rng rng(5);
  const Genes winner(50, 0.5);
  int at_bound = 0;
  for (int t = 0; t < 200; ++t) {
    Genes loser(50, 0.5);
    internal::MicrobialVariation(s, winner, loser, rng);
    for (double g : loser) {
      ASSERT_GE(g, 0.0);
      ASSERT_LE(g, 1.0);
      at_bound += g == 0.0 || g == 1.0;
    }
  }
  // P(|N(0, 1e6)| < 0.5) ~ 4e-7: every mutated gene lands on a bound.
  EXPECT_EQ(at_bound, 200 * 50);
}

// ---------------------------------------------------------------------------------------------
// The microbial GA's run.

// Over a whole run (jobs 1, so calls arrive in pair order): every tournament's two members are
// evaluated on the same stream, each round evaluates all individuals once, and every winner of
// round r reappears bit-for-bit in round r + 1 (never modified, mutation included), while every
// loser changes.
TEST(MicrobialGaTest, WinnerNeverModifiedSameStreamPerTournament) {
  const int population = 10, pairs = 5, rounds = 12;
  SearchDef s = Ga(population, pairs * rounds);
  s.mutation_probability = 0.5;
  Recorder rec([](std::span<const double> g, std::uint64_t stream) {
    return g[0] + g[1] + StreamOffset(stream);
  });
  // 12 genes: a loser left unchanged (0.2^12) or turned into a copy of its winner (0.3^12) is
  // too rare to blur the check.
  const EvolveResult r =
      RunMicrobialGa(s, 12, rec.Fn(), Plain([](auto g, auto) { return g[0]; }), Options(11));
  const auto& calls = rec.calls();
  ASSERT_EQ(calls.size(), static_cast<std::size_t>(2 * pairs * rounds));
  EXPECT_EQ(r.evaluations, 2 * pairs * rounds);
  for (int round = 0; round + 1 < rounds; ++round) {
    std::vector<Genes> next;
    for (int i = 0; i < 2 * pairs; ++i) next.push_back(calls[(round + 1) * 2 * pairs + i].genes);
    for (int k = 0; k < pairs; ++k) {
      const Call& a = calls[round * 2 * pairs + 2 * k];
      const Call& b = calls[round * 2 * pairs + 2 * k + 1];
      ASSERT_EQ(a.stream, static_cast<std::uint64_t>(round * pairs + k));
      ASSERT_EQ(b.stream, a.stream);
      const Call& winner = a.value >= b.value ? a : b;
      const Call& loser = a.value >= b.value ? b : a;
      EXPECT_EQ(std::count(next.begin(), next.end(), winner.genes), 1)
          << "round " << round << " pair " << k;
      EXPECT_EQ(std::count(next.begin(), next.end(), loser.genes), 0)
          << "round " << round << " pair " << k;
    }
  }
}

// Without mutation, each offspring of round r (the round r + 1 individuals that are not round r
// winners) takes every gene from its own loser or from that loser's winner: it matches some pair
// of round r gene by gene (exactly one pair in round 0, before genes spread through the
// population).
TEST(MicrobialGaTest, OffspringGenesComeFromTheirPair) {
  const int population = 8, pairs = 4, rounds = 6;
  SearchDef s = Ga(population, pairs * rounds);
  s.mutation_probability = 0.0;
  Recorder rec([](std::span<const double> g, std::uint64_t) { return Quadratic(g); });
  (void)RunMicrobialGa(s, 5, rec.Fn(), Plain([](auto g, auto) { return g[0]; }), Options(12));
  const auto& calls = rec.calls();
  for (int round = 0; round + 1 < rounds; ++round) {
    std::vector<std::pair<Genes, Genes>> winner_loser;
    std::vector<Genes> winners;
    for (int k = 0; k < pairs; ++k) {
      const Call& a = calls[round * 2 * pairs + 2 * k];
      const Call& b = calls[round * 2 * pairs + 2 * k + 1];
      const bool a_wins = a.value >= b.value;
      winner_loser.emplace_back(a_wins ? a.genes : b.genes, a_wins ? b.genes : a.genes);
      winners.push_back(winner_loser.back().first);
    }
    int offspring = 0;
    for (int i = 0; i < 2 * pairs; ++i) {
      const Genes& g = calls[(round + 1) * 2 * pairs + i].genes;
      if (std::count(winners.begin(), winners.end(), g) > 0) continue;
      ++offspring;
      int parents = 0;
      for (const auto& [w, l] : winner_loser) {
        bool from_pair = true;
        for (std::size_t j = 0; j < g.size(); ++j) from_pair &= g[j] == w[j] || g[j] == l[j];
        parents += from_pair;
      }
      if (round == 0) {
        EXPECT_EQ(parents, 1) << "individual " << i;
      } else {
        EXPECT_GE(parents, 1) << "round " << round + 1 << " individual " << i;
      }
    }
    EXPECT_LE(offspring, pairs);  // a loser may copy its winner whole (0.6^5 = 8 %)
  }
}

// With a huge mutation sd every gene the fitness function ever sees is within [0, 1].
TEST(MicrobialGaTest, EvaluatedGenesStayInBounds) {
  SearchDef s = Ga(10, 200);
  s.mutation_probability = 1.0;
  s.mutation_sd = 1e3;
  Recorder rec([](std::span<const double> g, std::uint64_t) { return Quadratic(g); });
  (void)RunMicrobialGa(s, 4, rec.Fn(), Plain([](auto g, auto) { return Quadratic(g); }),
                       Options(13));
  ASSERT_EQ(rec.calls().size(), 400u);
  for (const Call& c : rec.calls()) {
    for (double g : c.genes) {
      ASSERT_GE(g, 0.0);
      ASSERT_LE(g, 1.0);
    }
  }
}

// Epochs are two rounds (population tournaments), the last one short when the rounds are odd;
// on_epoch sees the same stats in order on the calling thread; best/mean/worst are those of the
// last round of the epoch (in which every individual of an even population played once).
TEST(MicrobialGaTest, EpochStatsAndCallbacks) {
  SearchDef s = Ga(6, 14);  // 3 pairs a round: 5 rounds = 15 tournaments, epochs of 2, 2, 1 rounds
  Recorder rec([](std::span<const double> g, std::uint64_t) { return Quadratic(g); });
  std::vector<EpochStats> seen;
  const auto caller = std::this_thread::get_id();
  bool on_caller = true;
  EvolveOptions o = Options(14, 2);
  o.on_epoch = [&](const EpochStats& e) {
    seen.push_back(e);
    on_caller &= std::this_thread::get_id() == caller;
  };
  const EvolveResult r =
      RunMicrobialGa(s, 3, rec.Fn(), Plain([](auto g, auto) { return g[0]; }), o);
  EXPECT_TRUE(on_caller);
  ASSERT_EQ(r.epochs.size(), 3u);
  ASSERT_EQ(seen.size(), 3u);
  const int expect_rounds[] = {2, 4, 5};
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(r.epochs[e].epoch, e);
    EXPECT_EQ(seen[e].epoch, e);
    EXPECT_EQ(seen[e].best, r.epochs[e].best);
    EXPECT_EQ(r.epochs[e].tournaments, 3 * expect_rounds[e]);
    EXPECT_EQ(r.epochs[e].evaluations, 6 * expect_rounds[e]);
    // The last round of the epoch: calls [6 (rounds - 1), 6 rounds), grouped by stream because
    // with 2 jobs they may arrive out of order.
    std::vector<double> last;
    for (const Call& c : rec.calls()) {
      const auto round = static_cast<int>(c.stream / 3);
      if (round == expect_rounds[e] - 1) last.push_back(c.value);
    }
    ASSERT_EQ(last.size(), 6u);
    EXPECT_EQ(r.epochs[e].best, *std::max_element(last.begin(), last.end()));
    EXPECT_EQ(r.epochs[e].worst, *std::min_element(last.begin(), last.end()));
    EXPECT_NEAR(r.epochs[e].mean, std::accumulate(last.begin(), last.end(), 0.0) / 6, 1e-15);
  }
  EXPECT_EQ(r.evaluations, 30);
}

// Same seed, same result for jobs 1, 2 and 3 (a noisy fitness that depends on the stream).
TEST(MicrobialGaTest, DeterministicAcrossJobs) {
  const SearchDef s = Ga(12, 300);
  auto f = Plain([](std::span<const double> g, std::uint64_t stream) {
    return Quadratic(g) + 0.01 * StreamOffset(stream);
  });
  auto v = Plain([](std::span<const double> g, std::uint64_t) { return Quadratic(g); });
  const EvolveResult one = RunMicrobialGa(s, 8, f, v, Options(21, 1));
  for (int jobs : {2, 3}) {
    SCOPED_TRACE(jobs);
    ExpectSameResult(one, RunMicrobialGa(s, 8, f, v, Options(21, jobs)));
  }
  // A different seed gives a different run (the seed is used at all).
  EXPECT_NE(one.best_genes, RunMicrobialGa(s, 8, f, v, Options(22, 1)).best_genes);
}

// The best of the final population on the validation function is returned with its value: the
// validation fitness is recomputed here and is the maximum over the final population.
TEST(MicrobialGaTest, BestGenesPickedByValidation) {
  const SearchDef s = Ga(8, 40);
  Recorder val([](std::span<const double> g, std::uint64_t stream) {
    EXPECT_EQ(stream, internal::kValidationStream);
    return -std::abs(g[1] - 0.3);
  });
  const EvolveResult r =
      RunMicrobialGa(s, 4, Plain([](auto g, auto) { return Quadratic(g); }), val.Fn(), Options(5));
  ASSERT_EQ(val.calls().size(), 8u);  // each individual of the final population once
  double best = -1e300;
  for (const Call& c : val.calls()) best = std::max(best, c.value);
  EXPECT_EQ(r.best_fitness, best);
  EXPECT_EQ(r.best_fitness, -std::abs(r.best_genes[1] - 0.3));
}

// The GA on the separable quadratic (10 genes, 4000 evaluations, the default operators) ends far
// closer to the optimum than the best of 4000 uniform random genotypes: asserted at least 10x
// smaller error. Measured: 4.1e-5 against 1.3e-2 here; at most 0.0057x over seeds 1-30.
TEST(MicrobialGaTest, BeatsRandomSearchOnQuadratic) {
  const int n = 10;
  const SearchDef s = Ga(40, 2000);
  auto f = Plain([](std::span<const double> g, std::uint64_t) { return Quadratic(g); });
  const EvolveResult r = RunMicrobialGa(s, n, f, f, Options(31));
  ASSERT_EQ(r.evaluations, 4000);
  base::Rng rng(99);
  double random_best = -1e300;
  Genes g(n);
  for (int i = 0; i < 4000; ++i) {
    for (double& x : g) x = rng.Uniform01();
    random_best = std::max(random_best, Quadratic(g));
  }
  const double ga_error = 1.0 - r.best_fitness, random_error = 1.0 - random_best;
  RecordProperty("ga_error", std::to_string(ga_error));
  RecordProperty("random_error", std::to_string(random_error));
  EXPECT_LT(ga_error, random_error / 10) << "GA " << ga_error << " random " << random_error;
  // The epochs' best climbs: the last epoch is better than the first.
  EXPECT_GT(r.epochs.back().best, r.epochs.front().best);
}

// Cancellation is checked between rounds: set during epoch 1's callback it stops the search at
// once, keeping the two epochs done and validating the population it has.
TEST(MicrobialGaTest, CancelStopsBetweenRounds) {
  std::atomic<bool> cancel{false};
  EvolveOptions o = Options(7, 2, &cancel);
  o.on_epoch = [&](const EpochStats& e) {
    if (e.epoch == 1) cancel = true;
  };
  auto f = Plain([](std::span<const double> g, std::uint64_t) { return Quadratic(g); });
  const EvolveResult r = RunMicrobialGa(Ga(10, 1000), 3, f, f, o);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.epochs.size(), 2u);
  EXPECT_EQ(r.evaluations, 40);  // 4 rounds of 5 pairs
  EXPECT_EQ(r.best_genes.size(), 3u);
  EXPECT_EQ(r.best_fitness, Quadratic(r.best_genes));
}

// Bad search settings are input errors naming the key and the value.
TEST(MicrobialGaTest, BadSettingsAreInputErrors) {
  auto f = Plain([](std::span<const double> g, std::uint64_t) { return g[0]; });
  auto expect_error = [&](SearchDef s, int jobs, const std::string& pattern) {
    try {
      (void)RunMicrobialGa(s, 2, f, f, Options(1, jobs));
      ADD_FAILURE() << "no error for " << pattern;
    } catch (const base::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(pattern), std::string::npos) << e.what();
    }
  };
  expect_error(Ga(1, 10), 1, "search.population: must be at least 2, got 1");
  expect_error(Ga(4, -1), 1, "search.tournaments: must be at least 0, got -1");
  SearchDef s = Ga(4, 10);
  s.recombination = 1.5;
  expect_error(s, 1, "search.recombination");
  s = Ga(4, 10);
  s.mutation_sd = -1;
  expect_error(s, 1, "search.mutation_sd");
  expect_error(Ga(4, 10), 0, "jobs: must be at least 1, got 0");
}

// ---------------------------------------------------------------------------------------------
// CMA-ES.

// Reflection into [0, 1] at both bounds, with period 2 (hand values).
TEST(CmaEsTest, Reflect01) {
  EXPECT_EQ(internal::Reflect01(0.25), 0.25);
  EXPECT_EQ(internal::Reflect01(0.0), 0.0);
  EXPECT_EQ(internal::Reflect01(1.0), 1.0);
  EXPECT_NEAR(internal::Reflect01(1.2), 0.8, 1e-15);
  EXPECT_NEAR(internal::Reflect01(-0.3), 0.3, 1e-15);
  EXPECT_NEAR(internal::Reflect01(2.5), 0.5, 1e-15);
  EXPECT_NEAR(internal::Reflect01(-1.7), 0.3, 1e-15);
  EXPECT_NEAR(internal::Reflect01(7.1), 0.9, 1e-14);
  EXPECT_EQ(internal::Reflect01(-1e-300), 1e-300);
  EXPECT_EQ(internal::Reflect01(-2.0), 0.0);
}

// Table 1 of the tutorial for n = 10, the values computed separately (Python, from the
// tutorial's formulas): lambda 10, mu 5, mu_eff 3.1673, c_sigma 0.2844, ...
TEST(CmaEsTest, DefaultParametersN10) {
  const internal::CmaEsParameters p = internal::DefaultCmaEsParameters(10);
  EXPECT_EQ(p.lambda, 10);
  EXPECT_EQ(p.mu, 5);
  const double w[] = {0.456272646903406, 0.270753097001785, 0.16223111715867, 0.0852335471001645,
                      0.0255095918359748};
  ASSERT_EQ(p.weights.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(p.weights[i], w[i], 1e-14);
  EXPECT_NEAR(p.mu_eff, 3.1672992814107, 1e-12);
  EXPECT_NEAR(p.c_sigma, 0.284428587946367, 1e-14);
  EXPECT_NEAR(p.d_sigma, 1.28442858794637, 1e-13);
  EXPECT_NEAR(p.c_c, 0.294990383035622, 1e-14);
  EXPECT_NEAR(p.c_1, 0.0152838245247517, 1e-15);
  EXPECT_NEAR(p.c_mu, 0.0201542827612084, 1e-15);
  EXPECT_NEAR(p.chi_n, std::sqrt(10.0) * (1 - 1 / 40.0 + 1 / 2100.0), 1e-15);
  // The reaching genotype (106 genes, ucu): lambda 4 + floor(3 ln 106) = 17, mu 8.
  EXPECT_EQ(internal::DefaultCmaEsParameters(106).lambda, 17);
  EXPECT_EQ(internal::DefaultCmaEsParameters(106).mu, 8);
}

// Optimum of the synthetic CMA-ES functions: c_i = 0.3 + 0.4 i / (n - 1), inside the box.
double Centre(int i, int n) { return 0.3 + 0.4 * i / (n - 1); }

double Sphere(std::span<const double> g) {
  const int n = static_cast<int>(g.size());
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += (g[i] - Centre(i, n)) * (g[i] - Centre(i, n));
  return -sum;
}

// A random rotation (Gram-Schmidt of a Gaussian matrix, rows orthonormal), fixed by its seed.
std::vector<std::vector<double>> Rotation(int n, std::uint64_t seed) {
  base::Rng rng(seed);
  std::vector<std::vector<double>> r(n, std::vector<double>(n));
  for (auto& row : r) {
    for (double& x : row) x = rng.Normal();
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) {
      double dot = 0;
      for (int k = 0; k < n; ++k) dot += r[i][k] * r[j][k];
      for (int k = 0; k < n; ++k) r[i][k] -= dot * r[j][k];
    }
    double norm = 0;
    for (double x : r[i]) norm += x * x;
    for (double& x : r[i]) x /= std::sqrt(norm);
  }
  return r;
}

// Ellipsoid with condition number 1e6 in a rotated frame: -sum_i 1e6^(i/(n-1)) (R (g - c))_i^2.
Objective RotatedEllipsoid(int n) {
  return [n, r = Rotation(n, 77)](std::span<const double> g, std::uint64_t) {
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      double z = 0;
      for (int k = 0; k < n; ++k) z += r[i][k] * (g[k] - Centre(k, n));
      sum += std::pow(1e6, i / (n - 1.0)) * z * z;
    }
    return -sum;
  };
}

// Rosenbrock on x = 4 g - 2 in [-2, 2]^n, negated: optimum 0 at g = 0.75.
double Rosenbrock(std::span<const double> g) {
  double sum = 0;
  for (std::size_t i = 0; i + 1 < g.size(); ++i) {
    const double x = 4 * g[i] - 2, y = 4 * g[i + 1] - 2;
    sum += 100 * (y - x * x) * (y - x * x) + (1 - x) * (1 - x);
  }
  return -sum;
}

// Evaluations until a fitness within tol of the optimum 0 was first seen (-1: never).
std::int64_t EvaluationsToReach(const std::vector<Call>& calls, double tol) {
  for (std::size_t i = 0; i < calls.size(); ++i) {
    if (calls[i].value >= -tol) return static_cast<std::int64_t>(i) + 1;
  }
  return -1;
}

// A CMA-ES run with a budget of `evaluations` (population 40: a multiple of 40 is exact).
EvolveResult RunCma(int n, std::int64_t evaluations, Recorder& rec, const Objective& validate,
                    int jobs = 1, std::uint64_t seed = 1) {
  SearchDef s = Ga(40, evaluations / 2);
  s.method = SearchMethod::kCmaEs;
  return RunCmaEs(s, n, rec.Fn(), Plain(validate), Options(seed, jobs));
}

// The sphere in 10-D reaches 1e-6 of its optimum, for each of 5 seeds. With step-size control
// alone (C stays near I) f falls log-linearly, so this easy case sits at the low end, 100 n =
// 1000, of the 100 n to 300 n^2 evaluations Hansen's CMA-ES notes expect of a run on a hard
// problem; the budget is 2000. Measured (seeds 1-30): 887 on average, 1018 at worst.
TEST(CmaEsTest, ConvergesOnSphere10) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    Recorder rec([](std::span<const double> g, std::uint64_t) { return Sphere(g); });
    const EvolveResult r = RunCma(
        10, 2000, rec, [](std::span<const double> g, std::uint64_t) { return Sphere(g); }, 1, seed);
    EXPECT_GT(EvaluationsToReach(rec.calls(), 1e-6), 0);
    EXPECT_GE(r.best_fitness, -1e-6);
    for (int i = 0; i < 10; ++i) EXPECT_NEAR(r.best_genes[i], Centre(i, 10), 1e-3);
  }
}

// The rotated ellipsoid (condition 1e6) in 10-D reaches 1e-6 of its optimum, for each of 5
// seeds: C must first learn the Hessian, with the small rates c_1 + c_mu ~ 0.035 (Table 1), so
// it takes several times the sphere's work, well inside 100 n to 300 n^2 (1000-30 000)
// evaluations; the budget is 12 000. Measured (seeds 1-30): 5751 on average, 6960 at
// worst.
TEST(CmaEsTest, ConvergesOnRotatedEllipsoid10) {
  const Objective f = RotatedEllipsoid(10);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    Recorder rec(f);
    const EvolveResult r = RunCma(10, 12000, rec, f, 1, seed);
    EXPECT_GT(EvaluationsToReach(rec.calls(), 1e-6), 0);
    EXPECT_GE(r.best_fitness, -1e-6);
  }
}

// Rosenbrock in 5-D (scaled into [0, 1], 8000 evaluations) from 10 seeds: every run ends at the
// optimum g = 0.75 (f >= -1e-6) or in the function's known local minimum (f = -3.9308 at
// x ~ (-0.962, 0.936, 0.881, 0.778, 0.605)), and at least 8 of 10 at the optimum. Measured
// (seeds 1-30): 27 at the optimum after 2003 evaluations on average (3232 at worst), 3 local.
TEST(CmaEsTest, ReachesRosenbrockOptimum5) {
  int at_optimum = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(seed);
    Recorder rec([](std::span<const double> g, std::uint64_t) { return Rosenbrock(g); });
    const EvolveResult r = RunCma(
        5, 8000, rec, [](std::span<const double> g, std::uint64_t) { return Rosenbrock(g); }, 1,
        seed);
    if (r.best_fitness >= -1e-6) {
      ++at_optimum;
      for (double g : r.best_genes) EXPECT_NEAR(g, 0.75, 1e-3);
    } else {
      EXPECT_NEAR(r.best_fitness, -3.9308, 1e-4);
      EXPECT_NEAR(4 * r.best_genes[0] - 2, -0.962, 1e-3);
    }
  }
  EXPECT_GE(at_optimum, 8);
}

// Same seed, same result for jobs 1, 2 and 3 on a noisy function; a generation shares a stream.
TEST(CmaEsTest, DeterministicAcrossJobs) {
  const Objective f = [](std::span<const double> g, std::uint64_t stream) {
    return Sphere(g) + 0.01 * StreamOffset(stream);
  };
  const Objective v = [](std::span<const double> g, std::uint64_t) { return Sphere(g); };
  Recorder rec1(f);
  const EvolveResult one = RunCma(6, 800, rec1, v, 1, 41);
  for (int jobs : {2, 3}) {
    SCOPED_TRACE(jobs);
    Recorder rec(f);
    ExpectSameResult(one, RunCma(6, 800, rec, v, jobs, 41));
  }
  // lambda = 4 + floor(3 ln 6) = 9: calls 9g .. 9g + 8 are generation g, on stream g.
  for (std::size_t i = 0; i < rec1.calls().size(); ++i) {
    EXPECT_EQ(rec1.calls()[i].stream, i / 9);
  }
}

// The budget is the GA's evaluations exactly (count the calls): 3 rounds of 20 pairs = 120
// evaluations = 13 generations of lambda = 9 (n = 7) and a last one of 3. The validation sees the
// final mean and the best of each of the 14 generations.
TEST(CmaEsTest, RespectsBudgetExactly) {
  SearchDef s = Ga(40, 45);
  s.method = SearchMethod::kCmaEs;
  Recorder rec([](std::span<const double> g, std::uint64_t) { return Sphere(g); });
  Recorder val([](std::span<const double> g, std::uint64_t) { return Sphere(g); });
  const EvolveResult r = RunCmaEs(s, 7, rec.Fn(), val.Fn(), Options(3, 2));
  EXPECT_EQ(rec.calls().size(), 120u);
  EXPECT_EQ(r.evaluations, 120);
  std::map<std::uint64_t, int> per_stream;
  for (const Call& c : rec.calls()) ++per_stream[c.stream];
  ASSERT_EQ(per_stream.size(), 14u);
  for (std::uint64_t g = 0; g < 13; ++g) EXPECT_EQ(per_stream[g], 9);
  EXPECT_EQ(per_stream[13], 3);
  EXPECT_EQ(val.calls().size(), 15u);
  // Epochs close at the first generation reaching 80 evaluations (81), then at the end (120).
  ASSERT_EQ(r.epochs.size(), 2u);
  EXPECT_EQ(r.epochs[0].evaluations, 81);
  EXPECT_EQ(r.epochs[1].evaluations, 120);
  EXPECT_EQ(r.epochs[1].tournaments, 60);
}

// Epoch stats are those of the epoch's last generation.
TEST(CmaEsTest, EpochStatsOverCurrentGeneration) {
  Recorder rec([](std::span<const double> g, std::uint64_t) { return Sphere(g); });
  const EvolveResult r =
      RunCma(10, 400, rec, [](std::span<const double> g, std::uint64_t) { return Sphere(g); });
  ASSERT_EQ(r.epochs.size(), 5u);  // lambda 10: every 8 generations = 80 evaluations
  for (int e = 0; e < 5; ++e) {
    EXPECT_EQ(r.epochs[e].evaluations, 80 * (e + 1));
    std::vector<double> last;
    for (const Call& c : rec.calls()) {
      if (c.stream == static_cast<std::uint64_t>(8 * (e + 1) - 1)) last.push_back(c.value);
    }
    ASSERT_EQ(last.size(), 10u);
    EXPECT_EQ(r.epochs[e].best, *std::max_element(last.begin(), last.end()));
    EXPECT_EQ(r.epochs[e].worst, *std::min_element(last.begin(), last.end()));
    EXPECT_NEAR(r.epochs[e].mean, std::accumulate(last.begin(), last.end(), 0.0) / 10, 1e-15);
  }
}

// Maximising sum(g) drives the unbounded distribution past the bound 1, yet every evaluated
// point is within [0, 1], and the result is at the corner.
TEST(CmaEsTest, EvaluatedPointsStayInBounds) {
  const Objective f = [](std::span<const double> g, std::uint64_t) {
    return std::accumulate(g.begin(), g.end(), 0.0);
  };
  Recorder rec(f);
  const EvolveResult r = RunCma(4, 2000, rec, f);
  ASSERT_EQ(rec.calls().size(), 2000u);
  for (const Call& c : rec.calls()) {
    for (double g : c.genes) {
      ASSERT_GE(g, 0.0);
      ASSERT_LE(g, 1.0);
    }
  }
  EXPECT_GT(r.best_fitness, 4 - 1e-3);
}

// Cancellation is checked between generations: set in the first epoch's callback, the run ends
// right after it.
TEST(CmaEsTest, CancelStopsBetweenGenerations) {
  std::atomic<bool> cancel{false};
  SearchDef s = Ga(40, 1000);
  s.method = SearchMethod::kCmaEs;
  EvolveOptions o = Options(2, 1, &cancel);
  o.on_epoch = [&](const EpochStats&) { cancel = true; };
  auto f = Plain([](std::span<const double> g, std::uint64_t) { return Sphere(g); });
  const EvolveResult r = RunCmaEs(s, 10, f, f, o);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.epochs.size(), 1u);
  EXPECT_EQ(r.evaluations, 80);
  EXPECT_EQ(r.best_fitness, Sphere(r.best_genes));
}

// ---------------------------------------------------------------------------------------------
// The experiment.

ExperimentDef TinyExperiment(SearchMethod method) {
  ExperimentDef def;
  def.search.method = method;
  def.search.population = 4;
  def.search.tournaments = 10;  // 5 rounds = 20 evaluations: one full CMA-ES generation (17)
  def.trials.targets = 2;
  def.trials.min_steps = 20;
  def.trials.max_steps = 30;
  return def;
}

// A tiny evolve run (population 4, 10 tournaments, 2 targets of 20-30 steps) is identical for
// jobs 1 and 2, for both searches; its best_fitness is the paper's fitness of best_genes on the
// 20 validation targets of Rng(seed).Fork(2^62 + 1), recomputed here.
TEST(EvolveTest, TinyRunIndependentOfJobs) {
  for (SearchMethod method : {SearchMethod::kMicrobial, SearchMethod::kCmaEs}) {
    SCOPED_TRACE(std::string(SearchMethodName(method)));
    const ExperimentDef def = TinyExperiment(method);
    const EvolveResult one = Evolve(def, Options(5, 1));
    ExpectSameResult(one, Evolve(def, Options(5, 2)));
    EXPECT_EQ(one.evaluations, 20);
    ASSERT_EQ(static_cast<int>(one.best_genes.size()), GenotypeLength(def));
    base::Rng rng = base::Rng(5).Fork((std::uint64_t{1} << 62) + 1);
    const std::vector<Target> targets = SampleTargets(def, rng, 20);
    ArmWorld world(def);
    EXPECT_EQ(one.best_fitness, Evaluate(def, Decode(def, one.best_genes), targets, world).fitness);
  }
}

// The re-test draws its targets from Rng(seed) and scores each one alone: equal to Evaluate on
// each target separately, combined by the paper's rule, the same for 1 and 3 jobs.
TEST(EvolveTest, EvaluateOnFreshTargets) {
  const ExperimentDef def = TinyExperiment(SearchMethod::kMicrobial);
  base::Rng genes_rng(8);
  Genes genes(GenotypeLength(def));
  for (double& g : genes) g = genes_rng.Uniform01();
  const ReTest one = EvaluateOnFreshTargets(def, genes, 5, 123, 1);
  base::Rng rng(123);
  const std::vector<Target> targets = SampleTargets(def, rng, 5);
  ArmWorld world(def);
  ASSERT_EQ(one.per_target.size(), 5u);
  ASSERT_EQ(one.final_distance_m.size(), 5u);
  double sum = 0;
  for (int i = 0; i < 5; ++i) {
    // The final distance is the nearer hand's distance at the trial's last recorded step.
    double last = -1.0;
    int last_step = 0;
    const Evaluation e = Evaluate(def, Decode(def, genes), std::span(&targets[i], 1), world,
                                  [&](const StepRecord& r) {
                                    last = std::min(r.distance_m.front(), r.distance_m.back());
                                    last_step = r.step;
                                  });
    EXPECT_EQ(last_step, targets[i].steps);
    EXPECT_EQ(one.per_target[i], e.fitness);
    EXPECT_EQ(one.final_distance_m[i], last);
    sum += e.fitness;
  }
  EXPECT_NEAR(one.mean_per_target, sum / 5, 1e-15);
  EXPECT_EQ(one.fitness, CombineFitness(def.fitness, one.per_target));
  const ReTest three = EvaluateOnFreshTargets(def, genes, 5, 123, 3);
  EXPECT_EQ(three.per_target, one.per_target);
  EXPECT_EQ(three.fitness, one.fitness);
  EXPECT_EQ(three.final_distance_m, one.final_distance_m);
}

// FractionReached counts the final distances at or below the threshold (hand-made values).
TEST(EvolveTest, FractionReached) {
  ReTest r;
  EXPECT_EQ(FractionReached(r, 0.05), 0.0);
  r.final_distance_m = {0.0, 0.05, 0.0500001, 0.3};
  EXPECT_EQ(FractionReached(r, 0.05), 0.5);
  EXPECT_EQ(FractionReached(r, 1.0), 1.0);
  EXPECT_EQ(FractionReached(r, -1.0), 0.0);
}

}  // namespace
}  // namespace regrasp::reach
