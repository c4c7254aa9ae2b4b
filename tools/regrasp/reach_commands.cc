// regrasp evolve | eval-agent | evolve-study: the reaching experiment (docs/reach.md). The
// search and the physics are in the reach layer, runs and studies in app/evolve_run.h and
// app/evolve_study.h, the files in formats/experiment_file.h and formats/evolve_files.h; this
// file parses options, installs the stop signals, draws the progress and prints the results.
#include <signal.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "../common/progress_line.h"
#include "../common/stop_signals.h"
#include "commands.h"
#include "regrasp/app/evolve_run.h"
#include "regrasp/app/evolve_study.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/random.h"
#include "regrasp/bus/bus.h"
#include "regrasp/formats/evolve_files.h"
#include "regrasp/formats/experiment_file.h"
#include "regrasp/reach/search.h"
#include "regrasp/reach/statistics.h"

namespace {

namespace fs = std::filesystem;
using regrasp::base::InputError;
using regrasp::cli::kExitOk;
using regrasp::cli::kExitStopped;
namespace app = regrasp::app;
namespace base = regrasp::base;
namespace bus = regrasp::bus;
namespace formats = regrasp::formats;
namespace reach = regrasp::reach;

// Random controllers of eval-agent draw from their own streams (search.h).
using reach::kRandomGenotypeStream;

void InstallStopSignals() { regrasp::cli::InstallStopSignals({SIGINT, SIGTERM}); }

// --jobs: 1..256 (checked by its option), default the CPUs available.
int Jobs(std::optional<int> jobs) { return jobs.value_or(regrasp::cli::AvailableCpus()); }
CLI::Validator JobsCheck() { return regrasp::cli::IntegerRange(1, 256); }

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

// Runs `f`, naming --out in front of its InputError: for the library's errors about the --out
// DIR, which name DIR first.
template <typename F>
void ForOutDir(F f) {
  try {
    f();
  } catch (const InputError& e) {
    throw InputError(std::string("--out ") + e.what());
  }
}

// The epoch progress of one run (ProgressLine): a bar rewritten in place on a terminal, one
// plain line per epoch otherwise (or nothing, for the runs of a study off a terminal).
class EpochProgress {
 public:
  EpochProgress(regrasp::cli::ProgressLine& line, std::string label, std::int64_t total,
                bool lines_when_not_tty)
      : line_(line),
        label_(std::move(label)),
        total_(std::max<std::int64_t>(total, 1)),
        lines_(lines_when_not_tty) {}

  void operator()(const reach::EpochStats& s) {
    std::ostringstream text;
    text << label_ << " epoch " << s.epoch << ": " << s.tournaments << "/" << total_
         << " tournaments, " << s.evaluations << " evaluations, best " << Fixed(s.best) << " mean "
         << Fixed(s.mean) << " worst " << Fixed(s.worst);
    if (line_.tty()) {
      const double fraction = std::min(1.0, static_cast<double>(s.tournaments) / total_);
      const int width = 20;
      const int filled = static_cast<int>(fraction * width);
      line_.Bar("[" + std::string(filled, '#') + std::string(width - filled, ' ') + "] " +
                std::to_string(static_cast<int>(100 * fraction)) + "% " + text.str());
    } else if (lines_) {
      line_.Line(text.str());
    }
  }

 private:
  regrasp::cli::ProgressLine& line_;
  std::string label_;
  std::int64_t total_;
  bool lines_;
};

int RunEvolve(const std::string& file, const std::string& out_dir,
              const std::optional<std::string>& seed_text, std::optional<int> jobs,
              std::optional<std::int64_t> tournaments, const std::string& method,
              const std::string& lcm_url, const std::string& channel_suffix, bool force) {
  const app::Experiment experiment = app::LoadExperiment(file);
  app::EvolveRunOptions options;
  options.seed = seed_text ? regrasp::cli::DecimalU64Value(*seed_text) : experiment.def.seed;
  options.jobs = Jobs(jobs);
  options.tournaments = tournaments;
  options.method = CheckMethod(method);
  options.channel_suffix = channel_suffix;
  // Everything that can be refused is checked before DIR is touched.
  std::unique_ptr<bus::MessageBus> live;
  if (!lcm_url.empty()) live = bus::OpenLcmBus(lcm_url);
  options.live = live.get();
  if (!force && app::HoldsRunResults(out_dir)) {
    throw InputError("--out " + out_dir +
                     ": already holds the results of a run (fitness.csv, best_genotype.json, ...); "
                     "use --force to overwrite them or choose another directory");
  }
  ForOutDir([&] { app::PrepareRunDir(out_dir, force); });
  InstallStopSignals();
  options.cancel = &regrasp::cli::StopRequested();
  const std::string label = experiment.def.name + " seed " + std::to_string(options.seed);
  regrasp::cli::ProgressLine line;
  EpochProgress progress(line, label, tournaments.value_or(experiment.def.search.tournaments),
                         true);
  options.on_epoch = [&progress](const reach::EpochStats& s) { progress(s); };
  const app::EvolveRun o = app::EvolveInto(experiment, options, out_dir);
  line.End();
  const formats::RunRecord& rec = o.record;
  std::cout << label << " (" << reach::VariantName(rec.variant) << ", "
            << reach::SearchMethodName(rec.method) << "): " << formats::ToString(rec.status)
            << " after " << rec.epochs << " epochs, " << rec.evaluations << " evaluations, "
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
  if (!seed_text) throw InputError("--seed: required (the fresh targets are drawn from it)");
  const std::uint64_t seed = regrasp::cli::DecimalU64Value(*seed_text);
  const int jobs = Jobs(jobs_opt);
  const app::Experiment experiment = app::LoadExperiment(file);
  const reach::ExperimentDef& def = experiment.def;
  const formats::LoadedGenotype genotype =
      formats::LoadGenotypeFile(genotype_file, def, experiment.sha256);
  for (const std::string& w : genotype.warnings) std::cerr << "regrasp: warning: " << w << "\n";
  if (!out_dir.empty()) {
    std::error_code ec;
    if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
      throw InputError("--out " + out_dir + ": exists and is not a directory");
    }
    if (const std::string problem = regrasp::base::MakeOutputDirectory(out_dir); !problem.empty())
      throw InputError("--out " + out_dir + ": " + problem);
    // An evolve run's DIR holds its own best_eval.csv: never replaced without being asked.
    if (!force && fs::exists(fs::path(out_dir) / "best_eval.csv", ec)) {
      throw InputError("--out " + out_dir +
                       ": best_eval.csv exists; use --force to overwrite it "
                       "or choose another directory");
    }
  }
  const std::vector<double>& genes = genotype.record.genes;
  const reach::ReTest agent = reach::EvaluateOnFreshTargets(def, genes, targets, seed, jobs);
  // Random controllers on the same targets: what the agent's numbers must be compared with.
  std::vector<double> random_means, random_fitness, random_reached;
  constexpr double kReachedWithinM = 0.05;  // half the default hand's side
  const regrasp::base::Rng root(seed);
  for (int i = 0; i < random_count; ++i) {
    regrasp::base::Rng rng = root.Fork(kRandomGenotypeStream + static_cast<std::uint64_t>(i));
    std::vector<double> g(genes.size());
    for (double& x : g) x = rng.Uniform01();
    const reach::ReTest r = reach::EvaluateOnFreshTargets(def, g, targets, seed, jobs);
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
    regrasp::base::Rng rng(seed);
    const std::vector<reach::Target> t = reach::SampleTargets(def, rng, targets);
    base::WriteFileAtomically(fs::path(out_dir) / "best_eval.csv",
                              app::RecordTrials(def, genes, t));
  }
  if (json) {
    formats::AgentReport report;
    report.experiment = def.name;
    report.genotype_file = genotype_file;
    report.targets = targets;
    report.seed = seed;
    report.agent = agent;
    report.random_genotypes = random_count;
    report.random_mean_per_target = mean(random_means);
    report.random_fitness = mean(random_fitness);
    report.reached_within_m = kReachedWithinM;
    report.random_fraction_reached = mean(random_reached);
    std::cout << formats::AgentReportJson(report);
  } else {
    std::cout << "agent " << genotype_file << " on " << targets << " fresh targets (seed " << seed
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

// One line per run on stderr ("[ 3/12] ucu seed 3: ..."), and on a terminal the epoch bar of
// the run being evolved.
void ShowStudyEvent(regrasp::cli::ProgressLine& line, const app::StudyRunEvent& e) {
  const int width = static_cast<int>(std::to_string(e.total).size());
  char counter[32];
  std::snprintf(counter, sizeof counter, "[%*zu/%zu] ", width, e.index + 1, e.total);
  const std::string label = counter + e.run->run + " seed " + std::to_string(e.run->seed);
  switch (e.kind) {
    case app::StudyRunEvent::Kind::kSkipped:
      line.Line(label + ": finished earlier (skipped)");
      break;
    case app::StudyRunEvent::Kind::kEpoch:
      EpochProgress(line, label, e.tournaments, false)(*e.epoch);
      break;
    case app::StudyRunEvent::Kind::kStopped:
      line.Line(label + ": stopped");
      break;
    case app::StudyRunEvent::Kind::kFinished:
      line.Line(label + ": validation " + Fixed(e.row->validation_fitness) + ", retest " +
                Fixed(e.row->retest_fitness) + " (" + regrasp::cli::Seconds(e.wall_time_s) + ")");
      break;
  }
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
  app::StudyOptions options;
  options.jobs = Jobs(jobs);
  const std::vector<app::Experiment> experiments = app::LoadStudyExperiments(study, study_file);
  ForOutDir([&] { app::PrepareStudyDir(out_dir); });
  InstallStopSignals();
  options.cancel = &regrasp::cli::StopRequested();
  regrasp::cli::ProgressLine line;
  options.on_event = [&line](const app::StudyRunEvent& e) { ShowStudyEvent(line, e); };
  const app::StudyResult result = app::RunStudy(study, experiments, out_dir, options);
  line.End();
  std::cout << "study " << study.name << ": " << result.runs << " runs, " << result.ran
            << " run now, " << result.skipped << " finished earlier"
            << (result.complete ? "" : ", stopped before the end") << "\n";
  if (!result.rows.empty()) {
    PrintStudySummary(result.rows);
    std::cout << "wrote " << out_dir << "/{study.csv, study_summary.csv, study_tests.csv}\n";
  }
  return result.complete ? kExitOk : kExitStopped;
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
  evolve->add_option("--seed", o->seed, "Seed of the run (default: the experiment's seed)")
      ->check(regrasp::cli::DecimalU64());
  evolve
      ->add_option("--jobs", o->jobs,
                   "Evaluation threads (default: the CPUs available; results do not depend "
                   "on it)")
      ->check(JobsCheck());
  evolve
      ->add_option("--tournaments", o->tournaments,
                   "Budget in tournaments, overriding the experiment's search.tournaments")
      ->check(
          regrasp::cli::IntegerRange<std::int64_t>(1, formats::ExperimentLimits::kMaxTournaments));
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
  eval->add_option("--targets", o->targets, "Number of fresh targets")
      ->required()
      ->check(regrasp::cli::IntegerRange(1, 100000));
  eval->add_option("--seed", o->seed, "Seed the fresh targets are drawn from")
      ->required()
      ->check(regrasp::cli::DecimalU64());
  eval->add_option("--jobs", o->jobs, "Evaluation threads (default: the CPUs available)")
      ->check(JobsCheck());
  eval->add_option("--random", o->random, "Random genotypes to compare with (0: none)")
      ->capture_default_str()
      ->check(regrasp::cli::IntegerRange(0, 1000));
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
  study->add_option("--jobs", o->jobs, "Evaluation threads (default: the CPUs available)")
      ->check(JobsCheck());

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
