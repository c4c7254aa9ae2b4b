// One run of the reaching experiment (docs/reach.md) into a run directory: the experiment file
// as loaded (bytes and SHA-256), the directory's protocol and every file a run writes. Progress
// goes to a callback and a stop request comes in as a flag, so the caller draws and handles
// signals; `regrasp evolve` and `regrasp evolve-study` are two such callers.
//
// A run directory DIR holds kRunFiles:
//   experiment.yaml     the experiment file's bytes, as they were read (first written);
//   evolve.lcmlog       one regrasp.evo_progress_t per epoch (bus/evolve_messages.h);
//   fitness.csv         one row per epoch (formats::FitnessCsv);
//   best_genotype.json  the best agent by validation fitness (formats::GenotypeJson); a
//                       stopped run's too: the best of the population it had reached;
//   best_eval.csv       that agent's every step on kBestEvalTargets validation targets;
//   run.json            what the run ran with and how it ended (formats::RunJson), written
//                       last: a DIR with run.json holds a whole run.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "regrasp/bus/bus.h"
#include "regrasp/formats/evolve_files.h"
#include "regrasp/reach/experiment.h"
#include "regrasp/reach/search.h"
#include "regrasp/reach/trial.h"

namespace regrasp::app {

/// An experiment file: its definition, its bytes (copied into every run DIR) and their SHA-256
/// (lower-case hex), which genotype files and study rows record.
struct Experiment {
  std::string file;  // as given
  reach::ExperimentDef def;
  std::string bytes;
  std::string sha256;
};

/// Loads and checks `file` (formats::LoadExperimentFile). InputError naming the file, the key
/// and the value; "<file>: cannot read experiment file" when its bytes cannot be read.
Experiment LoadExperiment(const std::string& file);

/// The files of a run DIR; any of them present means DIR holds results.
inline constexpr std::array<const char*, 6> kRunFiles = {"fitness.csv",   "best_genotype.json",
                                                         "best_eval.csv", "evolve.lcmlog",
                                                         "run.json",      "experiment.yaml"};
/// best_eval.csv shows the best agent on this many of the run's validation targets.
inline constexpr int kBestEvalTargets = 5;

/// True when any of kRunFiles exists in `dir`.
bool HoldsRunResults(const std::filesystem::path& dir);

/// Makes `dir` ready for a run: created if missing; refused when it holds results, unless
/// `force`, in which case the earlier run's kRunFiles are removed (so none of them can outlive
/// the new run); nothing else in `dir` is touched. InputError, each naming `dir` first:
/// "<dir>: exists and is not a directory", "<dir>: already holds the results of a run
/// (fitness.csv, best_genotype.json, ...)", "<dir>: cannot create directory: ...",
/// "<dir>: cannot remove <file>: ...".
void PrepareRunDir(const std::filesystem::path& dir, bool force);

/// best_eval.csv (formats::BestEvalCsvHeader/Row): the agent `genes` of `def`, every step of
/// its trials on `targets`, in order.
std::string RecordTrials(const reach::ExperimentDef& def, std::span<const double> genes,
                         std::span<const reach::Target> targets);

struct EvolveRunOptions {
  std::uint64_t seed = 1;
  int jobs = 1;                               // evaluation threads; results do not depend on it
  std::optional<std::int64_t> tournaments;    // overrides def.search.tournaments
  std::optional<reach::SearchMethod> method;  // overrides def.search.method
  bus::MessagePublisher* live = nullptr;      // also publish the epochs here (besides the log)
  std::string channel_suffix;                 // bus::Channels' suffix of the progress channel
  const std::atomic<bool>* cancel = nullptr;  // stops the search at its next round when true
  /// Called after each epoch's message is published, in order, on the calling thread.
  std::function<void(const reach::EpochStats&)> on_epoch;
};

/// What one run did.
struct EvolveRun {
  formats::RunRecord record;  // as written to run.json
  reach::EvolveResult result;
  reach::ExperimentDef def;  // the experiment with the seed and the overrides applied
};

/// Evolves `experiment` with `options` into `dir` (prepared by PrepareRunDir, or empty): every
/// file of kRunFiles, run.json last. A stopped run (result.cancelled) writes its files too,
/// status "cancelled". InputError when a file cannot be written (naming it).
EvolveRun EvolveInto(const Experiment& experiment, const EvolveRunOptions& options,
                     const std::filesystem::path& dir);

}  // namespace regrasp::app
