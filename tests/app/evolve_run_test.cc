#include "regrasp/app/evolve_run.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/bus/bus.h"
#include "tiny_experiment.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using testing::ScratchTest;

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n' ? 1 : 0;
  return n;
}

using EvolveRunTest = ScratchTest;

// The experiment's bytes are kept as read and hashed: the hash sha256sum gives for the text.
TEST_F(EvolveRunTest, LoadExperimentKeepsBytesAndHash) {
  const Experiment e = LoadExperiment(WriteTiny("tiny.yaml"));
  EXPECT_EQ(e.def.name, "tiny");
  EXPECT_EQ(e.def.search.population, 4);
  EXPECT_EQ(e.bytes, testing::TinyExperimentText("tiny"));
  EXPECT_EQ(e.sha256, testing::kTinySha256);
  EXPECT_THROW(LoadExperiment((scratch_ / "missing.yaml").string()), base::InputError);
}

// A run of 4 tournaments (population 4: 2 a round, so 2 rounds = 1 epoch of 8 evaluations)
// writes every run file; run.json records what it ran with; the epoch went to the callback, the
// log and the live publisher on the suffixed channel.
TEST_F(EvolveRunTest, EvolveIntoWritesEveryFileRunJsonLast) {
  const Experiment e = LoadExperiment(WriteTiny("tiny.yaml"));
  const fs::path dir = scratch_ / "run";
  PrepareRunDir(dir, false);
  bus::InMemoryBus live;
  EvolveRunOptions options;
  options.seed = 5;
  options.tournaments = 4;
  options.live = &live;
  options.channel_suffix = "t";
  std::vector<reach::EpochStats> epochs;
  options.on_epoch = [&](const reach::EpochStats& s) { epochs.push_back(s); };
  const EvolveRun run = EvolveInto(e, options, dir);

  for (const char* name : kRunFiles) EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
  EXPECT_EQ(base::ReadFile(dir / "experiment.yaml"), e.bytes);
  ASSERT_EQ(epochs.size(), 1u);
  EXPECT_EQ(epochs[0].tournaments, 4);
  EXPECT_EQ(epochs[0].evaluations, 8);
  ASSERT_EQ(live.messages().size(), 1u);
  EXPECT_EQ(live.messages()[0].channel, "REGRASP_EVO_PROGRESS_t");
  EXPECT_GT(fs::file_size(dir / "evolve.lcmlog"), 0u);
  EXPECT_EQ(Lines(base::ReadFile(dir / "fitness.csv")), 1 + 1);  // header + one epoch
  // best_eval.csv: a header, then one row per step of kBestEvalTargets trials of 20..30 steps.
  const int rows = Lines(base::ReadFile(dir / "best_eval.csv")) - 1;
  EXPECT_GE(rows, kBestEvalTargets * 20);
  EXPECT_LE(rows, kBestEvalTargets * 30);

  const std::optional<formats::RunRecord> rec = formats::ReadRunJson(dir / "run.json");
  ASSERT_TRUE(rec.has_value());
  EXPECT_EQ(rec->experiment, "tiny");
  EXPECT_EQ(rec->experiment_sha256, testing::kTinySha256);
  EXPECT_EQ(rec->seed, 5u);
  EXPECT_EQ(rec->tournaments, 4);
  EXPECT_TRUE(rec->tournaments_overridden);
  EXPECT_EQ(rec->status, formats::RunStatus::kFinished);
  EXPECT_EQ(rec->epochs, 1);
  EXPECT_EQ(rec->evaluations, 8);
  EXPECT_EQ(rec->method, reach::SearchMethod::kMicrobial);
  EXPECT_DOUBLE_EQ(rec->validation_fitness, run.result.best_fitness);
  EXPECT_EQ(run.def.seed, 5u);
  // run.json is the last file written: no other run file is newer.
  for (const char* name : kRunFiles) {
    EXPECT_LE(fs::last_write_time(dir / name), fs::last_write_time(dir / "run.json")) << name;
  }
}

// A DIR holding results is refused unless forced; forced, the old run files go and other files
// stay. A file where the DIR should be is refused by name.
TEST_F(EvolveRunTest, PrepareRunDirRefusesResultsUnlessForced) {
  const fs::path dir = scratch_ / "run";
  PrepareRunDir(dir, false);
  EXPECT_FALSE(HoldsRunResults(dir));
  std::ofstream(dir / "fitness.csv") << "old\n";
  std::ofstream(dir / "notes.txt") << "mine\n";
  EXPECT_TRUE(HoldsRunResults(dir));
  try {
    PrepareRunDir(dir, false);
    ADD_FAILURE() << "a DIR with results was accepted";
  } catch (const base::InputError& err) {
    EXPECT_EQ(std::string(err.what()),
              dir.string() +
                  ": already holds the results of a run (fitness.csv, best_genotype.json, ...)");
  }
  EXPECT_TRUE(fs::exists(dir / "fitness.csv"));
  PrepareRunDir(dir, true);
  EXPECT_FALSE(fs::exists(dir / "fitness.csv"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));

  const fs::path file = scratch_ / "file";
  std::ofstream(file) << "x";
  try {
    PrepareRunDir(file, true);
    ADD_FAILURE() << "a file was accepted as DIR";
  } catch (const base::InputError& err) {
    EXPECT_EQ(std::string(err.what()), file.string() + ": exists and is not a directory");
  }
}

// A run stopped before its first round records status "cancelled" with no epoch and no
// evaluation in run.json and fitness.csv (its header only); its best agent is still the best of
// the (initial) population on the validation targets, so best_genotype.json is written.
TEST_F(EvolveRunTest, CancelledRunRecordsCancelled) {
  const Experiment e = LoadExperiment(WriteTiny("tiny.yaml"));
  const fs::path dir = scratch_ / "run";
  PrepareRunDir(dir, false);
  const std::atomic<bool> stop{true};
  EvolveRunOptions options;
  options.tournaments = 4;
  options.cancel = &stop;
  const EvolveRun run = EvolveInto(e, options, dir);
  EXPECT_TRUE(run.result.cancelled);
  const std::optional<formats::RunRecord> rec = formats::ReadRunJson(dir / "run.json");
  ASSERT_TRUE(rec.has_value());
  EXPECT_EQ(rec->status, formats::RunStatus::kCancelled);
  EXPECT_EQ(rec->evaluations, 0);
  EXPECT_EQ(rec->epochs, 0);
  EXPECT_EQ(Lines(base::ReadFile(dir / "fitness.csv")), 1);
  EXPECT_FALSE(run.result.best_genes.empty());
  EXPECT_TRUE(fs::is_regular_file(dir / "best_genotype.json"));
}

// The method override and the seed reach the run's definition; the experiment keeps its own.
TEST_F(EvolveRunTest, OverridesApplyToTheRunOnly) {
  const Experiment e = LoadExperiment(WriteTiny("tiny.yaml"));
  const fs::path dir = scratch_ / "run";
  PrepareRunDir(dir, false);
  EvolveRunOptions options;
  options.seed = 9;
  options.tournaments = 2;
  options.method = reach::SearchMethod::kCmaEs;
  const EvolveRun run = EvolveInto(e, options, dir);
  EXPECT_EQ(run.def.search.method, reach::SearchMethod::kCmaEs);
  EXPECT_EQ(run.record.method, reach::SearchMethod::kCmaEs);
  EXPECT_EQ(run.def.seed, 9u);
  EXPECT_EQ(e.def.search.method, reach::SearchMethod::kMicrobial);
  EXPECT_EQ(e.def.seed, 11u);
}

}  // namespace
}  // namespace regrasp::app
