#include "regrasp/app/evolve_study.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "tiny_experiment.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using testing::ScratchTest;

class EvolveStudyTest : public ScratchTest {
 protected:
  // One experiment "tiny", seeds 3 and 4, 2 tournaments a run (one GA round), 2 retest targets.
  formats::StudyDef TinyStudy() {
    formats::StudyDef study;
    study.name = "tiny-study";
    study.experiments = {WriteTiny("tiny.yaml")};
    study.seed_count = 2;
    study.first_seed = 3;
    study.tournaments = 2;
    study.retest_targets = 2;
    return study;
  }
  StudyResult Run(const formats::StudyDef& study, const std::atomic<bool>* cancel = nullptr,
                  std::vector<StudyRunEvent::Kind>* kinds = nullptr) {
    const std::vector<Experiment> experiments = LoadStudyExperiments(study, "study.yaml");
    PrepareStudyDir(scratch_ / "out");
    StudyOptions options;
    options.cancel = cancel;
    options.on_event = [kinds](const StudyRunEvent& e) {
      if (kinds) kinds->push_back(e.kind);
    };
    return RunStudy(study, experiments, scratch_ / "out", options);
  }
  fs::path RunDir(std::uint64_t seed) const {
    return scratch_ / "out" / "runs" / "tiny" / ("seed-" + std::to_string(seed));
  }
};

// The runs: per experiment, per method (the study's, else the experiment's own), per seed, each
// in DIR/runs/<group>/seed-<s>; the group names the method only when the study lists methods.
TEST_F(EvolveStudyTest, RunsInOrder) {
  formats::StudyDef study = TinyStudy();
  const std::vector<Experiment> experiments = LoadStudyExperiments(study, "study.yaml");
  std::vector<StudyRun> runs = StudyRuns(study, experiments, "D");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].run, "tiny");
  EXPECT_EQ(runs[0].method, reach::SearchMethod::kMicrobial);
  EXPECT_EQ(runs[1].seed, 4u);
  EXPECT_EQ(runs[1].dir, fs::path("D") / "runs" / "tiny" / "seed-4");
  study.methods = {reach::SearchMethod::kCmaEs, reach::SearchMethod::kMicrobial};
  runs = StudyRuns(study, experiments, "D");
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].run, "tiny.cma-es");
  EXPECT_EQ(runs[1].seed, 4u);
  EXPECT_EQ(runs[2].run, "tiny.microbial");
  EXPECT_EQ(runs[3].dir, fs::path("D") / "runs" / "tiny.microbial" / "seed-4");
}

// Two experiment files with the same name are refused, naming the study file and both files.
TEST_F(EvolveStudyTest, SameNameTwiceIsRefused) {
  formats::StudyDef study = TinyStudy();
  study.experiments.push_back(WriteTiny("copy.yaml"));
  try {
    (void)LoadStudyExperiments(study, "study.yaml");
    ADD_FAILURE() << "two experiments named tiny were accepted";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "study.yaml: experiments " + study.experiments[0].string() +
                                         " and " + study.experiments[1].string() +
                                         " have the same name 'tiny'");
  }
}

// A study runs every run, writes its row and tables and leaves no .partial; called again it
// reuses every row (ran 0, skipped 2) and writes the same tables.
TEST_F(EvolveStudyTest, ResumesFromRecordedRows) {
  const formats::StudyDef study = TinyStudy();
  std::vector<StudyRunEvent::Kind> kinds;
  const StudyResult first = Run(study, nullptr, &kinds);
  EXPECT_EQ(first.runs, 2);
  EXPECT_EQ(first.ran, 2);
  EXPECT_EQ(first.skipped, 0);
  EXPECT_TRUE(first.complete);
  ASSERT_EQ(first.rows.size(), 2u);
  EXPECT_EQ(first.rows[1].seed, 4u);
  EXPECT_EQ(first.rows[0].experiment_sha256, testing::kTinySha256);
  // One round of 2 tournaments is one epoch: epoch, finished, per run.
  using K = StudyRunEvent::Kind;
  EXPECT_EQ(kinds, (std::vector<K>{K::kEpoch, K::kFinished, K::kEpoch, K::kFinished}));
  for (std::uint64_t seed : {3u, 4u}) {
    EXPECT_TRUE(fs::is_regular_file(RunDir(seed) / "study-row.json"));
    EXPECT_TRUE(fs::is_regular_file(RunDir(seed) / "run.json"));
    EXPECT_FALSE(fs::exists(RunDir(seed).string() + ".partial"));
  }
  const std::string csv = base::ReadFile(scratch_ / "out" / "study.csv");
  EXPECT_EQ(csv, formats::StudyCsv(first.rows));

  kinds.clear();
  const StudyResult again = Run(study, nullptr, &kinds);
  EXPECT_EQ(again.ran, 0);
  EXPECT_EQ(again.skipped, 2);
  EXPECT_TRUE(again.complete);
  EXPECT_EQ(kinds, (std::vector<K>{K::kSkipped, K::kSkipped}));
  EXPECT_EQ(base::ReadFile(scratch_ / "out" / "study.csv"), csv);
}

// A recorded row is reused only when run, seed, method, tournaments, retest_targets and the
// experiment's hash all match; a study with other tournaments evolves every run again.
TEST_F(EvolveStudyTest, MismatchingRowIsRunAgain) {
  formats::StudyDef study = TinyStudy();
  const StudyResult first = Run(study);
  ASSERT_TRUE(first.complete);
  const std::vector<Experiment> experiments = LoadStudyExperiments(study, "study.yaml");
  const StudyRun run = StudyRuns(study, experiments, scratch_ / "out")[0];
  ASSERT_TRUE(RecordedRow(run, 2, 2).has_value());
  EXPECT_FALSE(RecordedRow(run, 3, 2).has_value());  // tournaments
  EXPECT_FALSE(RecordedRow(run, 2, 5).has_value());  // retest_targets
  StudyRun other = run;
  other.seed = 4;
  EXPECT_FALSE(RecordedRow(other, 2, 2).has_value());  // seed-3's row read as seed 4
  other = run;
  other.run = "tiny.microbial";
  EXPECT_FALSE(RecordedRow(other, 2, 2).has_value());
  other = run;
  other.method = reach::SearchMethod::kCmaEs;
  EXPECT_FALSE(RecordedRow(other, 2, 2).has_value());
  Experiment changed = experiments[0];
  changed.sha256 = std::string(64, '0');
  other = run;
  other.experiment = &changed;
  EXPECT_FALSE(RecordedRow(other, 2, 2).has_value());

  // seed-4's row says another seed: seed 4 is evolved again, seed 3 reused.
  formats::StudyRow row = first.rows[1];
  row.seed = 99;
  base::WriteFileAtomically(RunDir(4) / "study-row.json", formats::StudyRowJson(row));
  StudyResult again = Run(study);
  EXPECT_EQ(again.ran, 1);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_EQ(again.rows[1].seed, 4u);
  study.tournaments = 4;
  again = Run(study);
  EXPECT_EQ(again.ran, 2);
  EXPECT_EQ(again.rows[0].tournaments, 4);
}

// A cancel inside a run stops the study: complete false, the run left as seed-<s>.partial and
// never as seed-<s>; the next call evolves it and removes the .partial.
TEST_F(EvolveStudyTest, CancelStopsWithoutAFinishedLookingRun) {
  formats::StudyDef study = TinyStudy();
  study.tournaments = 8;  // four rounds, two epochs: the cancel after the first epoch stops it
  std::atomic<bool> stop{false};
  const std::vector<Experiment> experiments = LoadStudyExperiments(study, "study.yaml");
  PrepareStudyDir(scratch_ / "out");
  StudyOptions options;
  options.cancel = &stop;
  std::vector<StudyRunEvent::Kind> kinds;
  options.on_event = [&](const StudyRunEvent& e) {
    kinds.push_back(e.kind);
    if (e.kind == StudyRunEvent::Kind::kEpoch) stop = true;
  };
  const StudyResult stopped = RunStudy(study, experiments, scratch_ / "out", options);
  EXPECT_FALSE(stopped.complete);
  EXPECT_EQ(stopped.ran, 0);
  EXPECT_TRUE(stopped.rows.empty());
  using K = StudyRunEvent::Kind;
  EXPECT_EQ(kinds, (std::vector<K>{K::kEpoch, K::kStopped}));
  EXPECT_FALSE(fs::exists(RunDir(3)));
  EXPECT_TRUE(fs::is_directory(RunDir(3).string() + ".partial"));
  EXPECT_FALSE(fs::exists(scratch_ / "out" / "study.csv"));

  // Cancelled before it starts: nothing runs.
  EXPECT_FALSE(RunStudy(study, experiments, scratch_ / "out", options).complete);
  stop = false;
  options.on_event = nullptr;
  const StudyResult resumed = RunStudy(study, experiments, scratch_ / "out", options);
  EXPECT_TRUE(resumed.complete);
  EXPECT_EQ(resumed.ran, 2);
  EXPECT_FALSE(fs::exists(RunDir(3).string() + ".partial"));
  EXPECT_TRUE(fs::is_regular_file(RunDir(3) / "study-row.json"));
}

// The study DIR is refused when it is a file, naming it.
TEST_F(EvolveStudyTest, PrepareStudyDirRefusesAFile) {
  const fs::path file = scratch_ / "file";
  std::ofstream(file) << "x";
  try {
    PrepareStudyDir(file);
    ADD_FAILURE() << "a file was accepted";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ": exists and is not a directory");
  }
  PrepareStudyDir(scratch_ / "new");
  EXPECT_TRUE(fs::is_directory(scratch_ / "new" / "runs"));
}

}  // namespace
}  // namespace regrasp::app
