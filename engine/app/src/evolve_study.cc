#include "regrasp/app/evolve_study.h"

#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/random.h"
#include "regrasp/base/version.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using base::InputError;

void WriteStudyTables(const fs::path& dir, const std::vector<formats::StudyRow>& rows) {
  base::WriteFileAtomically(dir / "study.csv", formats::StudyCsv(rows));
  base::WriteFileAtomically(dir / "study_summary.csv", formats::StudySummaryCsv(rows));
  base::WriteFileAtomically(dir / "study_tests.csv", formats::StudyTestsCsv(rows));
}

formats::StudyRow MakeStudyRow(const StudyRun& run, const EvolveRun& o, std::int64_t tournaments,
                               int retest_targets, const reach::ReTest& retest) {
  formats::StudyRow row;
  row.run = run.run;
  row.experiment = o.def.name;
  row.variant = o.def.variant;
  row.method = run.method;
  row.seed = run.seed;
  row.tournaments = tournaments;
  row.evaluations = o.result.evaluations;
  row.validation_fitness = o.result.best_fitness;
  row.retest_targets = retest_targets;
  row.retest_mean_per_target = retest.mean_per_target;
  row.retest_fitness = retest.fitness;
  row.experiment_sha256 = run.experiment->sha256;
  row.engine_version = std::string(base::EngineVersion());
  return row;
}

struct FinishedRun {
  formats::StudyRow row;
  double wall_time_s = 0;  // the evolution's
};

// Evolves one run into <dir>.partial, re-tests its best agent, writes study-row.json and renames
// the directory to <dir>: nullopt (and the .partial left as it is) when the run was stopped.
std::optional<FinishedRun> EvolveStudyRun(const formats::StudyDef& study, const StudyRun& run,
                                          const StudyOptions& options, const StudyRunEvent& event) {
  const fs::path partial = run.dir.string() + ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  if (const std::string problem = base::MakeOutputDirectory(partial); !problem.empty())
    throw InputError(partial.string() + ": " + problem);
  EvolveRunOptions settings;
  settings.seed = run.seed;
  settings.jobs = options.jobs;
  settings.tournaments = study.tournaments;
  settings.method = run.method;
  settings.cancel = options.cancel;
  settings.on_epoch = [&](const reach::EpochStats& s) {
    if (!options.on_event) return;
    StudyRunEvent e = event;
    e.kind = StudyRunEvent::Kind::kEpoch;
    e.epoch = &s;
    options.on_event(e);
  };
  const EvolveRun o = EvolveInto(*run.experiment, settings, partial);
  if (o.result.cancelled || o.result.best_genes.empty()) return std::nullopt;
  const reach::ReTest retest = reach::EvaluateOnFreshTargets(
      o.def, o.result.best_genes, study.retest_targets, RetestSeed(run.seed), options.jobs);
  formats::StudyRow row = MakeStudyRow(run, o, event.tournaments, study.retest_targets, retest);
  base::WriteFileAtomically(partial / "study-row.json", formats::StudyRowJson(row));
  fs::remove_all(run.dir, ec);
  fs::rename(partial, run.dir, ec);
  if (ec) throw InputError(run.dir.string() + ": cannot rename the finished run: " + ec.message());
  return FinishedRun{std::move(row), o.record.wall_time_s};
}

}  // namespace

std::vector<Experiment> LoadStudyExperiments(const formats::StudyDef& study,
                                             const std::string& study_file) {
  std::vector<Experiment> experiments;
  for (const fs::path& p : study.experiments) {
    experiments.push_back(LoadExperiment(p.string()));
    for (std::size_t i = 0; i + 1 < experiments.size(); ++i) {
      if (experiments[i].def.name == experiments.back().def.name) {
        throw InputError(study_file + ": experiments " + experiments[i].file + " and " +
                         p.string() + " have the same name '" + experiments.back().def.name + "'");
      }
    }
  }
  return experiments;
}

std::vector<StudyRun> StudyRuns(const formats::StudyDef& study,
                                const std::vector<Experiment>& experiments, const fs::path& dir) {
  std::vector<StudyRun> runs;
  for (const Experiment& e : experiments) {
    std::vector<std::optional<reach::SearchMethod>> methods;
    for (reach::SearchMethod m : study.methods) methods.push_back(m);
    if (methods.empty()) methods.push_back(std::nullopt);
    for (const auto& m : methods) {
      const reach::SearchMethod method = m.value_or(e.def.search.method);
      const std::string run =
          m ? e.def.name + "." + std::string(reach::SearchMethodName(method)) : e.def.name;
      for (int k = 0; k < study.seed_count; ++k) {
        const std::uint64_t seed = study.first_seed + static_cast<std::uint64_t>(k);
        runs.push_back(
            {&e, run, method, seed, dir / "runs" / run / ("seed-" + std::to_string(seed))});
      }
    }
  }
  return runs;
}

std::uint64_t RetestSeed(std::uint64_t run_seed) {
  return base::Rng(run_seed).Fork(reach::kRetestStream).NextU64();
}

std::optional<formats::StudyRow> RecordedRow(const StudyRun& run, std::int64_t tournaments,
                                             int retest_targets) {
  std::ifstream in(run.dir / "study-row.json");
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  std::optional<formats::StudyRow> row = formats::ParseStudyRowJson(text.str());
  if (!row || row->run != run.run || row->seed != run.seed || row->method != run.method ||
      row->tournaments != tournaments || row->retest_targets != retest_targets ||
      row->experiment_sha256 != run.experiment->sha256) {
    return std::nullopt;
  }
  return row;
}

void PrepareStudyDir(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": exists and is not a directory");
  }
  for (const fs::path& d : {dir, dir / "runs"}) {
    if (const std::string problem = base::MakeOutputDirectory(d); !problem.empty())
      throw InputError(d.string() + ": " + problem);
  }
  base::RemoveStaleTemporaries(dir);
}

StudyResult RunStudy(const formats::StudyDef& study, const std::vector<Experiment>& experiments,
                     const fs::path& dir, const StudyOptions& options) {
  const std::vector<StudyRun> runs = StudyRuns(study, experiments, dir);
  StudyResult result;
  result.runs = static_cast<int>(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    StudyRunEvent event;
    event.index = i;
    event.total = runs.size();
    event.run = &runs[i];
    event.tournaments = study.tournaments.value_or(runs[i].experiment->def.search.tournaments);
    if (std::optional<formats::StudyRow> row =
            RecordedRow(runs[i], event.tournaments, study.retest_targets)) {
      result.rows.push_back(*row);
      ++result.skipped;
      event.row = &result.rows.back();
      if (options.on_event) options.on_event(event);
      continue;
    }
    if (options.cancel != nullptr && options.cancel->load()) break;
    std::optional<FinishedRun> finished = EvolveStudyRun(study, runs[i], options, event);
    if (!finished) {
      event.kind = StudyRunEvent::Kind::kStopped;
      if (options.on_event) options.on_event(event);
      break;
    }
    result.rows.push_back(std::move(finished->row));
    ++result.ran;
    WriteStudyTables(dir, result.rows);
    event.kind = StudyRunEvent::Kind::kFinished;
    event.row = &result.rows.back();
    event.wall_time_s = finished->wall_time_s;
    if (options.on_event) options.on_event(event);
  }
  if (!result.rows.empty()) WriteStudyTables(dir, result.rows);
  result.complete = result.rows.size() == runs.size();
  return result;
}

}  // namespace regrasp::app
