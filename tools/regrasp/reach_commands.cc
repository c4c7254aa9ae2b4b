// regrasp evolve | eval-agent | evolve-study: the reaching experiment (docs/reach.md). The
// search and the physics are in the reach layer, the files in formats/experiment_file.h,
// formats/evolve_files.h and bus/evolve_messages.h; this file parses options, installs the stop
// signals, draws the progress and prints the results.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../common/stop_signals.h"
#include "commands.h"
#include "regrasp/app/batch.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/random.h"
#include "regrasp/base/sha256.h"
#include "regrasp/base/version.h"
#include "regrasp/bus/bus.h"
#include "regrasp/bus/evolve_messages.h"
#include "regrasp/formats/evolve_files.h"
#include "regrasp/formats/experiment_file.h"
#include "regrasp/reach/arm_world.h"
#include "regrasp/reach/genotype.h"
#include "regrasp/reach/search.h"
#include "regrasp/reach/statistics.h"
#include "regrasp/reach/trial.h"

namespace {

namespace fs = std::filesystem;
using regrasp::base::InputError;
using regrasp::cli::kExitOk;
using regrasp::cli::kExitStopped;
namespace base = regrasp::base;
namespace bus = regrasp::bus;
namespace formats = regrasp::formats;
namespace reach = regrasp::reach;

// Random streams beyond the search's own: reach::kRetestStream, reach::kRandomGenotypeStream
// (search.h, with the validation stream).
using reach::kRandomGenotypeStream;
using reach::kRetestStream;
using reach::kValidationStream;
// best_eval.csv of `evolve` shows the best agent on the first validation targets.
constexpr int kBestEvalTargets = 5;
// The files of an evolve DIR; any of them present means the DIR holds results.
constexpr const char* kRunFiles[] = {"fitness.csv",   "best_genotype.json", "best_eval.csv",
                                     "evolve.lcmlog", "run.json",           "experiment.yaml"};

void InstallStopSignals() { regrasp::cli::InstallStopSignals({SIGINT, SIGTERM}); }

int CheckJobs(std::optional<int> jobs) {
  if (!jobs) return regrasp::cli::AvailableCpus();
  if (*jobs < 1 || *jobs > 256) {
    throw InputError("--jobs: must be 1..256, got " + std::to_string(*jobs));
  }
  return *jobs;
}

std::optional<std::int64_t> CheckTournaments(std::optional<std::int64_t> t) {
  if (t && (*t < 1 || *t > formats::ExperimentLimits::kMaxTournaments)) {
    throw InputError("--tournaments: must be 1.." +
                     std::to_string(formats::ExperimentLimits::kMaxTournaments) + ", got " +
                     std::to_string(*t));
  }
  return t;
}

std::optional<reach::SearchMethod> CheckMethod(const std::string& method) {
  if (method.empty()) return std::nullopt;
  if (auto m = reach::ParseSearchMethod(method)) return m;
  throw InputError("--method: unknown method '" + method + "' (expected microbial or cma-es)");
}

std::string Fixed(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// An experiment file: its definition, its bytes (copied into every run DIR) and their hash.
struct Experiment {
  std::string file;
  reach::ExperimentDef def;
  std::string bytes;
  std::string sha256;
};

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

// Publishes to several buses at once (the log file, and LCM when --lcm-url is given).
class TeeBus : public bus::MessagePublisher {
 public:
  void Add(std::unique_ptr<bus::MessagePublisher> bus) { buses_.push_back(std::move(bus)); }
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t utime) override {
    for (auto& b : buses_) b->Publish(channel, bytes, utime);
  }

 private:
  std::vector<std::unique_ptr<bus::MessagePublisher>> buses_;
};

// Forwards to a bus owned elsewhere (so that TeeBus can hold it next to the buses it owns).
class Forward : public bus::MessagePublisher {
 public:
  explicit Forward(bus::MessagePublisher& to) : to_(to) {}
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t utime) override {
    to_.Publish(channel, bytes, utime);
  }

 private:
  bus::MessagePublisher& to_;
};

// A seed: decimal digits only, up to 2^64 - 1 (CLI11 would wrap "-3" into an unsigned value).
std::optional<std::uint64_t> CheckSeed(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  std::uint64_t seed = 0;
  const char* begin = text->data();
  const char* end = begin + text->size();
  const bool digits =
      !text->empty() && std::all_of(begin, end, [](char c) { return c >= '0' && c <= '9'; });
  const auto [at, ec] = std::from_chars(begin, end, seed);
  if (!digits || ec != std::errc() || at != end) {
    throw InputError("--seed: must be an integer in [0, 18446744073709551615], got '" + *text +
                     "'");
  }
  return seed;
}

// The epoch progress of one run on stderr: a bar rewritten in place on a terminal, one plain
// line per epoch otherwise (or nothing, for the runs of a study off a terminal).
class EpochProgress {
 public:
  EpochProgress(std::string label, std::int64_t total, bool lines_when_not_tty)
      : label_(std::move(label)),
        total_(std::max<std::int64_t>(total, 1)),
        tty_(::isatty(2) == 1),
        lines_(lines_when_not_tty) {}
  ~EpochProgress() { Done(); }

  void operator()(const reach::EpochStats& s) {
    const double fraction = std::min(1.0, static_cast<double>(s.tournaments) / total_);
    std::ostringstream line;
    line << label_ << " epoch " << s.epoch << ": " << s.tournaments << "/" << total_
         << " tournaments, " << s.evaluations << " evaluations, best " << Fixed(s.best) << " mean "
         << Fixed(s.mean) << " worst " << Fixed(s.worst);
    if (tty_) {
      const int width = 20;
      const int filled = static_cast<int>(fraction * width);
      std::cerr << "\r\x1b[K[" << std::string(filled, '#') << std::string(width - filled, ' ')
                << "] " << static_cast<int>(100 * fraction) << "% " << line.str() << std::flush;
      shown_ = true;
    } else if (lines_) {
      std::cerr << line.str() << "\n";
    }
  }
  void Done() {
    if (tty_ && shown_) std::cerr << "\r\x1b[K" << std::flush;
    shown_ = false;
  }

 private:
  std::string label_;
  std::int64_t total_;
  bool tty_;
  bool lines_;
  bool shown_ = false;
};

struct EvolveSettings {
  std::uint64_t seed = 1;
  int jobs = 1;
  std::optional<std::int64_t> tournaments;
  std::optional<reach::SearchMethod> method;
  bus::MessagePublisher* live =
      nullptr;  // also publish here (--lcm-url), besides DIR/evolve.lcmlog
  std::string channel_suffix;
  bool progress_lines = true;  // plain epoch lines off a terminal
};

struct RunOutcome {
  formats::RunRecord record;
  reach::EvolveResult result;
  reach::ExperimentDef def;  // with the overrides applied
};

bool HoldsResults(const fs::path& dir) {
  std::error_code ec;
  for (const char* name : kRunFiles) {
    if (fs::exists(dir / name, ec)) return true;
  }
  return false;
}

void PrepareOut(const fs::path& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError("--out " + dir.string() + ": exists and is not a directory");
  }
  if (!force && HoldsResults(dir)) {
    throw InputError("--out " + dir.string() +
                     ": already holds the results of a run (fitness.csv, best_genotype.json, ...); "
                     "use --force to overwrite them or choose another directory");
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out " + dir.string() + ": cannot create directory: " + ec.message());
  // --force: the earlier run's files go first, so none of them can outlive this run (a stopped
  // run writes no best_genotype.json). Nothing else in DIR is touched.
  for (const char* name : kRunFiles) {
    fs::remove(dir / name, ec);
    if (ec) {
      throw InputError("--out " + dir.string() + ": cannot remove " + name + ": " + ec.message());
    }
  }
}

// best_eval.csv: the agent's every step on `targets`.
std::string RecordTrials(const reach::ExperimentDef& def, std::span<const double> genes,
                         std::span<const reach::Target> targets) {
  std::string csv = formats::BestEvalCsvHeader(def);
  reach::ArmWorld world(def);
  (void)reach::Evaluate(
      def, reach::Decode(def, genes), targets, world,
      [&](const reach::StepRecord& r) { csv += formats::BestEvalCsvRow(def, r); });
  return csv;
}

// One evolution into `dir` (already prepared): every file of the run, run.json last.
RunOutcome EvolveInto(const Experiment& experiment, const EvolveSettings& settings,
                      const fs::path& dir, const std::string& label) {
  RunOutcome out;
  out.def = experiment.def;
  reach::ExperimentDef& def = out.def;
  if (settings.method) def.search.method = *settings.method;
  def.seed = settings.seed;
  const std::int64_t tournaments = settings.tournaments.value_or(def.search.tournaments);

  base::WriteFileAtomically(dir / "experiment.yaml", experiment.bytes);
  TeeBus bus;
  bus.Add(bus::OpenLogFileBus(dir / "evolve.lcmlog"));
  if (settings.live != nullptr) bus.Add(std::make_unique<Forward>(*settings.live));
  bus::EvolveRunInfo info;
  info.experiment = def.name;
  info.variant = def.variant;
  info.method = def.search.method;
  info.seed = settings.seed;
  info.tournaments_total = tournaments;
  bus::EvolveProgressPublisher publisher(bus, bus::Channels{settings.channel_suffix}, info);
  EpochProgress progress(label, tournaments, settings.progress_lines);

  reach::EvolveOptions options;
  options.seed = settings.seed;
  options.jobs = settings.jobs;
  options.tournaments = settings.tournaments;
  options.cancel = &regrasp::cli::StopRequested();
  options.on_epoch = [&](const reach::EpochStats& s) {
    publisher.Epoch(s);
    progress(s);
  };
  const auto start = std::chrono::steady_clock::now();
  out.result = reach::Evolve(def, options);
  progress.Done();
  const reach::EvolveResult& r = out.result;

  base::WriteFileAtomically(dir / "fitness.csv", formats::FitnessCsv(r.epochs));
  if (!r.best_genes.empty()) {
    base::WriteFileAtomically(
        dir / "best_genotype.json",
        formats::GenotypeJson(formats::MakeGenotypeRecord(
            def, experiment.sha256, settings.seed, std::string(base::EngineVersion()),
            r.evaluations, r.best_fitness, r.best_genes)));
    regrasp::base::Rng validation = regrasp::base::Rng(settings.seed).Fork(kValidationStream);
    const std::vector<reach::Target> targets =
        reach::SampleTargets(def, validation, kBestEvalTargets);
    base::WriteFileAtomically(dir / "best_eval.csv", RecordTrials(def, r.best_genes, targets));
  }
  formats::RunRecord& rec = out.record;
  rec.experiment = def.name;
  rec.experiment_file = experiment.file;
  rec.experiment_sha256 = experiment.sha256;
  rec.variant = def.variant;
  rec.method = def.search.method;
  rec.seed = settings.seed;
  rec.engine_version = std::string(base::EngineVersion());
  rec.tournaments = tournaments;
  rec.tournaments_overridden = settings.tournaments.has_value();
  rec.jobs = settings.jobs;
  rec.status = r.cancelled ? "cancelled" : "finished";
  rec.epochs = static_cast<int>(r.epochs.size());
  rec.evaluations = r.evaluations;
  rec.validation_fitness = r.best_genes.empty() ? 0.0 : r.best_fitness;
  rec.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  base::WriteFileAtomically(dir / "run.json", formats::RunJson(rec));
  return out;
}

int RunEvolve(const std::string& file, const std::string& out_dir,
              const std::optional<std::string>& seed_text, std::optional<int> jobs,
              std::optional<std::int64_t> tournaments, const std::string& method,
              const std::string& lcm_url, const std::string& channel_suffix, bool force) {
  const Experiment experiment = LoadExperiment(file);
  EvolveSettings settings;
  settings.seed = CheckSeed(seed_text).value_or(experiment.def.seed);
  settings.jobs = CheckJobs(jobs);
  settings.tournaments = CheckTournaments(tournaments);
  settings.method = CheckMethod(method);
  settings.channel_suffix = channel_suffix;
  // Everything that can be refused is checked before DIR is touched.
  std::unique_ptr<bus::MessageBus> live;
  if (!lcm_url.empty()) live = bus::OpenLcmBus(lcm_url);
  settings.live = live.get();
  PrepareOut(out_dir, force);
  InstallStopSignals();
  const std::string label = experiment.def.name + " seed " + std::to_string(settings.seed);
  const RunOutcome o = EvolveInto(experiment, settings, out_dir, label);
  const formats::RunRecord& rec = o.record;
  std::cout << label << " (" << reach::VariantName(rec.variant) << ", "
            << reach::SearchMethodName(rec.method) << "): " << rec.status << " after " << rec.epochs
            << " epochs, " << rec.evaluations << " evaluations, "
            << regrasp::cli::Seconds(rec.wall_time_s) << "\n";
  if (!o.result.best_genes.empty()) {
    std::cout << "best agent: validation fitness " << Fixed(rec.validation_fitness) << " (mean - "
              << o.def.fitness.std_penalty << " std over 20 validation targets)\n";
  }
  std::cout << "wrote " << out_dir << "/{fitness.csv, best_genotype.json, best_eval.csv, "
            << "evolve.lcmlog, run.json, experiment.yaml}\n";
  return o.result.cancelled ? kExitStopped : kExitOk;
}

int RunEvalAgent(const std::string& file, const std::string& genotype_file, int targets,
                 const std::optional<std::string>& seed_text, std::optional<int> jobs_opt,
                 int random_count, bool json, const std::string& out_dir, bool force) {
  if (targets < 1 || targets > 100000) {
    throw InputError("--targets: must be 1..100000, got " + std::to_string(targets));
  }
  const std::optional<std::uint64_t> seed = CheckSeed(seed_text);
  if (!seed) throw InputError("--seed: required (the fresh targets are drawn from it)");
  if (random_count < 0 || random_count > 1000) {
    throw InputError("--random: must be 0..1000, got " + std::to_string(random_count));
  }
  const int jobs = CheckJobs(jobs_opt);
  const Experiment experiment = LoadExperiment(file);
  const reach::ExperimentDef& def = experiment.def;
  const formats::LoadedGenotype genotype =
      formats::LoadGenotypeFile(genotype_file, def, experiment.sha256);
  for (const std::string& w : genotype.warnings) std::cerr << "regrasp: warning: " << w << "\n";
  if (!out_dir.empty()) {
    std::error_code ec;
    if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
      throw InputError("--out " + out_dir + ": exists and is not a directory");
    }
    fs::create_directories(out_dir, ec);
    if (ec) throw InputError("--out " + out_dir + ": cannot create directory: " + ec.message());
    // An evolve run's DIR holds its own best_eval.csv: never replaced without being asked.
    if (!force && fs::exists(fs::path(out_dir) / "best_eval.csv", ec)) {
      throw InputError("--out " + out_dir +
                       ": best_eval.csv exists; use --force to overwrite it "
                       "or choose another directory");
    }
  }
  const std::vector<double>& genes = genotype.record.genes;
  const reach::ReTest agent = reach::EvaluateOnFreshTargets(def, genes, targets, *seed, jobs);
  // Random controllers on the same targets: what the agent's numbers must be compared with.
  std::vector<double> random_means, random_fitness, random_reached;
  constexpr double kReachedWithinM = 0.05;  // half the default hand's side
  const regrasp::base::Rng root(*seed);
  for (int i = 0; i < random_count; ++i) {
    regrasp::base::Rng rng = root.Fork(kRandomGenotypeStream + static_cast<std::uint64_t>(i));
    std::vector<double> g(genes.size());
    for (double& x : g) x = rng.Uniform01();
    const reach::ReTest r = reach::EvaluateOnFreshTargets(def, g, targets, *seed, jobs);
    random_means.push_back(r.mean_per_target);
    random_fitness.push_back(r.fitness);
    random_reached.push_back(reach::FractionReached(r, kReachedWithinM));
  }
  auto mean = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v;
    return x.empty() ? 0.0 : s / static_cast<double>(x.size());
  };
  if (!out_dir.empty()) {
    regrasp::base::Rng rng(*seed);
    const std::vector<reach::Target> t = reach::SampleTargets(def, rng, targets);
    base::WriteFileAtomically(fs::path(out_dir) / "best_eval.csv", RecordTrials(def, genes, t));
  }
  if (json) {
    formats::AgentReport report;
    report.experiment = def.name;
    report.genotype_file = genotype_file;
    report.targets = targets;
    report.seed = *seed;
    report.agent = agent;
    report.random_genotypes = random_count;
    report.random_mean_per_target = mean(random_means);
    report.random_fitness = mean(random_fitness);
    report.reached_within_m = kReachedWithinM;
    report.random_fraction_reached = mean(random_reached);
    std::cout << formats::AgentReportJson(report);
  } else {
    std::cout << "agent " << genotype_file << " on " << targets << " fresh targets (seed " << *seed
              << ") of " << def.name << ":\n  mean per-target fitness "
              << Fixed(agent.mean_per_target) << ", fitness (mean - " << def.fitness.std_penalty
              << " std) " << Fixed(agent.fitness) << "\n  a hand within " << kReachedWithinM
              << " m of the target at the trial's end: "
              << Fixed(100.0 * reach::FractionReached(agent, kReachedWithinM), 1)
              << " % of the targets\n";
    if (random_count > 0) {
      std::cout << "random controllers (mean of " << random_count
                << " random genotypes on the same targets):\n  mean per-target fitness "
                << Fixed(mean(random_means)) << ", fitness " << Fixed(mean(random_fitness))
                << "\n  a hand within " << kReachedWithinM
                << " m of the target at the trial's end: " << Fixed(100.0 * mean(random_reached), 1)
                << " % of the targets\n";
    }
    if (!out_dir.empty()) std::cout << "wrote " << out_dir << "/best_eval.csv\n";
  }
  return kExitOk;
}

// ------------------------------------------------------------------------------------------
// evolve-study

struct StudyRun {
  const Experiment* experiment;
  std::string run;  // group name
  reach::SearchMethod method;
  std::uint64_t seed;
  fs::path dir;
};

std::uint64_t RetestSeed(std::uint64_t run_seed) {
  return regrasp::base::Rng(run_seed).Fork(kRetestStream).NextU64();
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

void WriteStudyTables(const fs::path& dir, const std::vector<formats::StudyRow>& rows) {
  base::WriteFileAtomically(dir / "study.csv", formats::StudyCsv(rows));
  base::WriteFileAtomically(dir / "study_summary.csv", formats::StudySummaryCsv(rows));
  base::WriteFileAtomically(dir / "study_tests.csv", formats::StudyTestsCsv(rows));
}

void PrintStudySummary(const std::vector<formats::StudyRow>& rows) {
  std::map<std::string, std::vector<double>> by_run;
  std::vector<std::string> order;
  for (const formats::StudyRow& r : rows) {
    if (!by_run.count(r.run)) order.push_back(r.run);
    by_run[r.run].push_back(r.retest_fitness);
  }
  std::cout << "final fitness on fresh targets (retest_fitness), per experiment:\n";
  for (const std::string& run : order) {
    const std::vector<double>& x = by_run[run];
    std::cout << "  " << run << ": n " << x.size();
    if (x.size() >= 2) {
      const reach::MeanInterval m = reach::MeanConfidenceInterval(x);
      std::cout << ", mean " << Fixed(m.mean) << " (95% CI " << Fixed(m.lo) << " .. " << Fixed(m.hi)
                << ")";
    } else {
      std::cout << ", value " << Fixed(x[0]);
    }
    std::cout << ", median " << Fixed(reach::Median(x)) << "\n";
  }
  const auto pairs = formats::StudyPairs(rows);
  if (!pairs.empty()) std::cout << "Mann-Whitney U tests (two-sided):\n";
  for (const auto& [a, b] : pairs) {
    const reach::RankTest t = reach::MannWhitneyU(by_run[a], by_run[b]);
    std::cout << "  " << a << " vs " << b << ": U " << t.u << ", p " << Fixed(t.p_two_sided, 4)
              << (t.exact ? " (exact)" : " (normal approximation)") << "\n";
  }
}

int RunStudy(const std::string& study_file, const std::string& out_dir, std::optional<int> jobs) {
  const formats::StudyDef study = formats::LoadStudyFile(study_file);
  EvolveSettings base;
  base.jobs = CheckJobs(jobs);
  base.tournaments = study.tournaments;
  base.progress_lines = false;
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
  const fs::path dir(out_dir);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError("--out " + out_dir + ": exists and is not a directory");
  }
  fs::create_directories(dir / "runs", ec);
  if (ec) throw InputError("--out " + out_dir + ": cannot create directory: " + ec.message());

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
  InstallStopSignals();
  std::vector<formats::StudyRow> rows;
  int ran = 0, skipped = 0;
  const int width = static_cast<int>(std::to_string(runs.size()).size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const StudyRun& run = runs[i];
    const std::int64_t tournaments =
        study.tournaments.value_or(run.experiment->def.search.tournaments);
    char counter[32];
    std::snprintf(counter, sizeof counter, "[%*zu/%zu] ", width, i + 1, runs.size());
    const std::string label = run.run + " seed " + std::to_string(run.seed);
    if (std::optional<formats::StudyRow> row =
            RecordedRow(run, tournaments, study.retest_targets)) {
      rows.push_back(*row);
      ++skipped;
      std::cerr << counter << label << ": finished earlier (skipped)\n";
      continue;
    }
    if (regrasp::cli::StopRequested().load()) break;
    // Into <dir>.partial, renamed when complete: a killed study never leaves a run that looks done.
    const fs::path partial = run.dir.string() + ".partial";
    fs::remove_all(partial, ec);
    fs::create_directories(partial, ec);
    if (ec) throw InputError(partial.string() + ": cannot create directory: " + ec.message());
    EvolveSettings settings = base;
    settings.seed = run.seed;
    settings.method = run.method;
    const RunOutcome o = EvolveInto(*run.experiment, settings, partial, counter + label);
    if (o.result.cancelled || o.result.best_genes.empty()) {
      std::cerr << counter << label << ": stopped\n";
      break;
    }
    const reach::ReTest retest = reach::EvaluateOnFreshTargets(
        o.def, o.result.best_genes, study.retest_targets, RetestSeed(run.seed), base.jobs);
    formats::StudyRow row;
    row.run = run.run;
    row.experiment = o.def.name;
    row.variant = o.def.variant;
    row.method = run.method;
    row.seed = run.seed;
    row.tournaments = tournaments;
    row.evaluations = o.result.evaluations;
    row.validation_fitness = o.result.best_fitness;
    row.retest_targets = study.retest_targets;
    row.retest_mean_per_target = retest.mean_per_target;
    row.retest_fitness = retest.fitness;
    row.experiment_sha256 = run.experiment->sha256;
    row.engine_version = std::string(base::EngineVersion());
    base::WriteFileAtomically(partial / "study-row.json", formats::StudyRowJson(row));
    fs::remove_all(run.dir, ec);
    fs::rename(partial, run.dir, ec);
    if (ec) {
      throw InputError(run.dir.string() + ": cannot rename the finished run: " + ec.message());
    }
    rows.push_back(row);
    ++ran;
    WriteStudyTables(dir, rows);
    std::cerr << counter << label << ": validation " << Fixed(row.validation_fitness) << ", retest "
              << Fixed(row.retest_fitness) << " (" << regrasp::cli::Seconds(o.record.wall_time_s)
              << ")\n";
  }
  if (!rows.empty()) WriteStudyTables(dir, rows);
  const bool complete = rows.size() == runs.size();
  std::cout << "study " << study.name << ": " << runs.size() << " runs, " << ran << " run now, "
            << skipped << " finished earlier" << (complete ? "" : ", stopped before the end")
            << "\n";
  if (!rows.empty()) {
    PrintStudySummary(rows);
    std::cout << "wrote " << out_dir << "/{study.csv, study_summary.csv, study_tests.csv}\n";
  }
  return complete ? kExitOk : kExitStopped;
}

}  // namespace

namespace regrasp::cli {

void AddReachCommands(CLI::App& app, Commands& out) {
  struct Options {
    std::string experiment;
    std::string out_dir;
    std::optional<std::string> seed;
    std::optional<int> jobs;
    std::optional<std::int64_t> tournaments;
    std::string method;
    std::string lcm_url;
    std::string channel_suffix;
    bool force = false;
    std::string genotype;
    int targets = 0;
    int random = 20;
    bool json = false;
    std::string study;
  };
  auto o = std::make_shared<Options>();

  CLI::App* evolve = app.add_subcommand(
      "evolve",
      "Evolve a reaching controller (docs/reach.md); writes DIR/fitness.csv, "
      "best_genotype.json, best_eval.csv, evolve.lcmlog, run.json, experiment.yaml; "
      "exit 0 finished, 3 stopped (SIGINT/SIGTERM)");
  evolve->add_option("EXPERIMENT", o->experiment, "Experiment file (YAML, regrasp.experiment/1)")
      ->required();
  evolve->add_option("--out", o->out_dir, "Output directory (created if missing)")->required();
  evolve->add_option("--seed", o->seed, "Seed of the run (default: the experiment's seed)");
  evolve->add_option("--jobs", o->jobs,
                     "Evaluation threads (default: the CPUs available; results do not depend "
                     "on it)");
  evolve->add_option("--tournaments", o->tournaments,
                     "Budget in tournaments, overriding the experiment's search.tournaments");
  evolve->add_option("--method", o->method,
                     "Search method: microbial or cma-es (default: the "
                     "experiment's search.method)");
  evolve->add_option("--lcm-url", o->lcm_url, "Also publish the epochs' progress on this LCM URL");
  evolve->add_option("--channel-suffix", o->channel_suffix, "Append _SUFFIX to the channel name");
  evolve->add_flag("--force", o->force, "Overwrite the results of an earlier run in DIR");

  CLI::App* eval = app.add_subcommand(
      "eval-agent", "Re-test an evolved agent on fresh targets, next to random controllers");
  eval->add_option("EXPERIMENT", o->experiment, "Experiment file (YAML, regrasp.experiment/1)")
      ->required();
  eval->add_option("GENOTYPE", o->genotype, "best_genotype.json of an evolve run")->required();
  eval->add_option("--targets", o->targets, "Number of fresh targets")->required();
  eval->add_option("--seed", o->seed, "Seed the fresh targets are drawn from")->required();
  eval->add_option("--jobs", o->jobs, "Evaluation threads (default: the CPUs available)");
  eval->add_option("--random", o->random, "Random genotypes to compare with (0: none)")
      ->capture_default_str();
  eval->add_flag("--json", o->json, "Print one regrasp.eval-agent/1 JSON object");
  eval->add_option("--out", o->out_dir,
                   "Also write DIR/best_eval.csv: every step on these targets");
  eval->add_flag("--force", o->force, "Overwrite an existing DIR/best_eval.csv");

  CLI::App* study =
      app.add_subcommand("evolve-study",
                         "Evolve every experiment of a study (regrasp.study/1) from many seeds and "
                         "compare them; resumable; writes DIR/runs/, study.csv, study_summary.csv, "
                         "study_tests.csv");
  study->add_option("STUDY", o->study, "Study file (YAML, regrasp.study/1)")->required();
  study->add_option("--out", o->out_dir, "Output directory (created if missing)")->required();
  study->add_option("--jobs", o->jobs, "Evaluation threads (default: the CPUs available)");

  out.push_back({evolve, [o] {
                   return RunEvolve(o->experiment, o->out_dir, o->seed, o->jobs, o->tournaments,
                                    o->method, o->lcm_url, o->channel_suffix, o->force);
                 }});
  out.push_back({eval, [o] {
                   return RunEvalAgent(o->experiment, o->genotype, o->targets, o->seed, o->jobs,
                                       o->random, o->json, o->out_dir, o->force);
                 }});
  out.push_back({study, [o] { return RunStudy(o->study, o->out_dir, o->jobs); }});
}

}  // namespace regrasp::cli
