// A study of the reaching experiment (docs/reach.md): every experiment of a study file
// (regrasp.study/1), with each of its methods, evolved from many seeds into one directory, each
// run re-tested on fresh targets and the groups compared. Resumable: a run that finished before
// is read back, not run again.
//
// A study DIR holds
//   runs/<run>/seed-<s>/  one run DIR (app/evolve_run.h) plus study-row.json, its row of the
//                         study; <run> is the experiment's name, or "<name>.<method>" when the
//                         study lists methods;
//   study.csv, study_summary.csv, study_tests.csv   the tables of the rows so far
//                         (formats::StudyCsv, StudySummaryCsv, StudyTestsCsv), rewritten after
//                         every run.
// A run is evolved into runs/<run>/seed-<s>.partial and renamed to seed-<s> only once its
// study-row.json is written, so a killed study never leaves a run that looks finished.
//
// The resume rule: runs/<run>/seed-<s>/study-row.json is reused when it parses and matches the
// run's group, seed, method, the study's tournaments and retest_targets, and the SHA-256 of the
// experiment file's bytes; otherwise that run is evolved again (its old directory replaced).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "regrasp/app/evolve_run.h"
#include "regrasp/formats/evolve_files.h"
#include "regrasp/formats/experiment_file.h"
#include "regrasp/reach/search.h"

namespace regrasp::app {

/// The experiments of `study`, in its order. InputError from each file, or
/// "<study_file>: experiments A and B have the same name 'N'".
std::vector<Experiment> LoadStudyExperiments(const formats::StudyDef& study,
                                             const std::string& study_file);

/// One run of a study.
struct StudyRun {
  const Experiment* experiment = nullptr;
  std::string run;  // the group: the experiment's name, or "<name>.<method>"
  reach::SearchMethod method = reach::SearchMethod::kMicrobial;
  std::uint64_t seed = 0;
  std::filesystem::path dir;  // <study DIR>/runs/<run>/seed-<seed>
};

/// Every run of `study` under `dir`, in order: per experiment, per method (the study's list, or
/// the experiment's own method), seeds first_seed .. first_seed + seed_count - 1.
std::vector<StudyRun> StudyRuns(const formats::StudyDef& study,
                                const std::vector<Experiment>& experiments,
                                const std::filesystem::path& dir);

/// The seed of a run's fresh retest targets: the first draw of Rng(run_seed)'s retest stream.
std::uint64_t RetestSeed(std::uint64_t run_seed);

/// The run's study-row.json when the resume rule (above) lets it be reused, else nullopt.
std::optional<formats::StudyRow> RecordedRow(const StudyRun& run, std::int64_t tournaments,
                                             int retest_targets);

/// Creates `dir` and dir/runs. InputError naming `dir` first: "<dir>: exists and is not a
/// directory", "<dir>: cannot create directory: ...".
void PrepareStudyDir(const std::filesystem::path& dir);

/// What happened to one run, for progress lines.
struct StudyRunEvent {
  enum class Kind {
    kSkipped,   // its recorded row was reused
    kEpoch,     // one epoch of its evolution (epoch set)
    kStopped,   // cancelled: the study ends here
    kFinished,  // evolved and re-tested (row and wall_time_s set)
  };
  Kind kind = Kind::kSkipped;
  std::size_t index = 0;  // 0-based, in StudyRuns order
  std::size_t total = 0;  // runs in the study
  const StudyRun* run = nullptr;
  std::int64_t tournaments = 0;              // the run's budget
  const reach::EpochStats* epoch = nullptr;  // kEpoch
  const formats::StudyRow* row = nullptr;    // kSkipped, kFinished
  double wall_time_s = 0;                    // kFinished: the evolution's
};

struct StudyOptions {
  int jobs = 1;                               // evaluation threads; results do not depend on it
  const std::atomic<bool>* cancel = nullptr;  // stops the study at the next round when true
  std::function<void(const StudyRunEvent&)> on_event;  // on the calling thread, in order
};

struct StudyResult {
  std::vector<formats::StudyRow> rows;  // in StudyRuns order: the reused and the new ones
  int runs = 0;                         // in the study
  int ran = 0;                          // evolved now
  int skipped = 0;                      // reused from an earlier call
  bool complete = false;                // every run has its row (not stopped)
};

/// Runs `study` (its experiments loaded by LoadStudyExperiments) into `dir` (prepared by
/// PrepareStudyDir), writing the tables after every run and once more at the end when there are
/// rows. Stops before the next run, or inside one, when options.cancel becomes true; the run
/// being evolved is then left as seed-<s>.partial. InputError naming a directory that cannot be
/// made or renamed.
StudyResult RunStudy(const formats::StudyDef& study, const std::vector<Experiment>& experiments,
                     const std::filesystem::path& dir, const StudyOptions& options);

}  // namespace regrasp::app
