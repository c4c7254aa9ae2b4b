#include "regrasp/app/evolve_run.h"

#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>
#include <system_error>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/random.h"
#include "regrasp/base/sha256.h"
#include "regrasp/base/version.h"
#include "regrasp/bus/evolve_messages.h"
#include "regrasp/bus/tee_publisher.h"
#include "regrasp/formats/experiment_file.h"
#include "regrasp/reach/arm_world.h"
#include "regrasp/reach/genotype.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using base::InputError;

formats::RunRecord MakeRunRecord(const Experiment& experiment, const EvolveRunOptions& options,
                                 const reach::ExperimentDef& def, std::int64_t tournaments,
                                 const reach::EvolveResult& r) {
  formats::RunRecord rec;
  rec.experiment = def.name;
  rec.experiment_file = experiment.file;
  rec.experiment_sha256 = experiment.sha256;
  rec.variant = def.variant;
  rec.method = def.search.method;
  rec.seed = options.seed;
  rec.engine_version = std::string(base::EngineVersion());
  rec.tournaments = tournaments;
  rec.tournaments_overridden = options.tournaments.has_value();
  rec.jobs = options.jobs;
  rec.status = r.cancelled ? formats::RunStatus::kCancelled : formats::RunStatus::kFinished;
  rec.epochs = static_cast<int>(r.epochs.size());
  rec.evaluations = r.evaluations;
  rec.validation_fitness = r.best_genes.empty() ? 0.0 : r.best_fitness;
  return rec;
}

// best_genotype.json and best_eval.csv of a run that has a best agent.
void WriteBestAgent(const Experiment& experiment, const reach::ExperimentDef& def,
                    std::uint64_t seed, const reach::EvolveResult& r, const fs::path& dir) {
  base::WriteFileAtomically(dir / "best_genotype.json",
                            formats::GenotypeJson(formats::MakeGenotypeRecord(
                                def, experiment.sha256, seed, std::string(base::EngineVersion()),
                                r.evaluations, r.best_fitness, r.best_genes)));
  base::Rng validation = base::Rng(seed).Fork(reach::kValidationStream);
  const std::vector<reach::Target> targets =
      reach::SampleTargets(def, validation, kBestEvalTargets);
  base::WriteFileAtomically(dir / "best_eval.csv", RecordTrials(def, r.best_genes, targets));
}

}  // namespace

Experiment LoadExperiment(const std::string& file) {
  Experiment e;
  e.file = file;
  e.def = formats::LoadExperimentFile(file);
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw InputError(file + ": cannot read experiment file");
  e.bytes = text.str();
  e.sha256 = base::Sha256Hex(e.bytes);
  return e;
}

bool HoldsRunResults(const fs::path& dir) {
  std::error_code ec;
  for (const char* name : kRunFiles) {
    if (fs::exists(dir / name, ec)) return true;
  }
  return false;
}

void PrepareRunDir(const fs::path& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": exists and is not a directory");
  }
  if (!force && HoldsRunResults(dir)) {
    throw InputError(dir.string() +
                     ": already holds the results of a run (fitness.csv, best_genotype.json, ...)");
  }
  if (const std::string problem = base::MakeOutputDirectory(dir); !problem.empty())
    throw InputError(dir.string() + ": " + problem);
  base::RemoveStaleTemporaries(dir);
  // The earlier run's files go first, so none of them can outlive this run.
  for (const char* name : kRunFiles) {
    fs::remove(dir / name, ec);
    if (ec) throw InputError(dir.string() + ": cannot remove " + name + ": " + ec.message());
  }
}

std::string RecordTrials(const reach::ExperimentDef& def, std::span<const double> genes,
                         std::span<const reach::Target> targets) {
  std::string csv = formats::BestEvalCsvHeader(def);
  reach::ArmWorld world(def);
  (void)reach::Evaluate(
      def, reach::Decode(def, genes), targets, world,
      [&](const reach::StepRecord& r) { csv += formats::BestEvalCsvRow(def, r); });
  return csv;
}

EvolveRun EvolveInto(const Experiment& experiment, const EvolveRunOptions& options,
                     const fs::path& dir) {
  EvolveRun out;
  out.def = experiment.def;
  reach::ExperimentDef& def = out.def;
  if (options.method) def.search.method = *options.method;
  def.seed = options.seed;
  const std::int64_t tournaments = options.tournaments.value_or(def.search.tournaments);

  base::WriteFileAtomically(dir / "experiment.yaml", experiment.bytes);
  const auto start = std::chrono::steady_clock::now();
  {
    // The log is closed (flushed) when the search ends, before the files that follow it.
    bus::TeePublisher tee;
    tee.Add(bus::OpenLogFileBus(dir / "evolve.lcmlog"));
    if (options.live != nullptr) tee.AddBorrowed(*options.live);
    bus::EvolveRunInfo info;
    info.experiment = def.name;
    info.variant = def.variant;
    info.method = def.search.method;
    info.seed = options.seed;
    info.tournaments_total = tournaments;
    bus::EvolveProgressPublisher publisher(tee, bus::Channels{options.channel_suffix}, info);

    reach::EvolveOptions search;
    search.seed = options.seed;
    search.jobs = options.jobs;
    search.tournaments = options.tournaments;
    search.cancel = options.cancel;
    search.on_epoch = [&](const reach::EpochStats& s) {
      publisher.Epoch(s);
      if (options.on_epoch) options.on_epoch(s);
    };
    out.result = reach::Evolve(def, search);
  }
  const reach::EvolveResult& r = out.result;

  base::WriteFileAtomically(dir / "fitness.csv", formats::FitnessCsv(r.epochs));
  if (!r.best_genes.empty()) WriteBestAgent(experiment, def, options.seed, r, dir);
  out.record = MakeRunRecord(experiment, options, def, tournaments, r);
  out.record.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  base::WriteFileAtomically(dir / "run.json", formats::RunJson(out.record));
  return out;
}

}  // namespace regrasp::app
