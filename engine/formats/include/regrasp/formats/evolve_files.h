// Output files of the reaching experiment (docs/reach.md): what `regrasp evolve` writes into its
// DIR, what `regrasp eval-agent` reads back, and the tables of `regrasp evolve-study`.
//
//   fitness.csv         one row per epoch: epoch,tournaments,evaluations,best,mean,worst
//   best_genotype.json  `regrasp.genotype/1`: the best agent, its provenance and decoded genes
//   best_eval.csv       one row per trial step of the best agent (BestEvalCsv)
//   run.json            `regrasp.evolve-run/1`: seed, experiment file and hash, engine, options
//   study.csv, study_summary.csv, study_tests.csv  (evolve-study; StudyCsv and friends)
//
// Every writer is deterministic: the same values give the same bytes (numbers in the shortest
// form that parses back to the same double, keys in a fixed order, lines ending in "\n").
// Fitness values are the paper's (trial.h): per target in [0, 1]; overall mean - std_penalty x
// std. Positions in T (the torso frame, experiment.h), metres; angles radians; torques N m.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "regrasp/reach/experiment.h"
#include "regrasp/reach/search.h"
#include "regrasp/reach/trial.h"

namespace regrasp::formats {

/// fitness.csv: the header `epoch,tournaments,evaluations,best,mean,worst`, then one row per
/// epoch in order.
std::string FitnessCsv(std::span<const reach::EpochStats> epochs);

/// The best genotype and where it came from.
struct GenotypeRecord {
  std::string experiment;         // ExperimentDef::name
  std::string experiment_sha256;  // of the experiment file's bytes
  reach::Variant variant = reach::Variant::kUcu;
  reach::SearchMethod method = reach::SearchMethod::kMicrobial;
  std::uint64_t seed = 0;
  std::string engine_version;  // base::EngineVersion()
  std::int64_t evaluations = 0;
  double validation_fitness = 0;
  std::vector<std::string> gene_names;  // reach::GeneNames
  std::vector<double> genes;            // each in [0, 1]
  std::vector<double> values;           // decoded: the parameter each gene stands for
};

/// A record for `genes` of `def`: names from reach::GeneNames and values from reach::Decode in
/// the gene layout of genotype.h. Genes must fit def (REGRASP_DEMAND: they come from the search).
GenotypeRecord MakeGenotypeRecord(const reach::ExperimentDef& def, std::string experiment_sha256,
                                  std::uint64_t seed, std::string engine_version,
                                  std::int64_t evaluations, double validation_fitness,
                                  std::span<const double> genes);

/// The decoded value of every gene, in gene order (tau in s, motor gains in N m, ...).
std::vector<double> DecodedGeneValues(const reach::ExperimentDef& def,
                                      std::span<const double> genes);

/// best_genotype.json, pretty-printed with 2 spaces:
///   {"format": "regrasp.genotype/1", "experiment", "experiment_sha256", "variant", "method",
///    "seed", "engine_version", "evaluations", "validation_fitness",
///    "genes": [{"name", "gene", "value"}, ...]}
/// "seed" is a JSON integer (up to 2^64 - 1).
std::string GenotypeJson(const GenotypeRecord& record);

/// A genotype file read back for an experiment.
struct LoadedGenotype {
  GenotypeRecord record;  // as stored (values as stored, not re-decoded)
  /// Lines for the user when the file was made for another experiment file: its experiment
  /// name or its experiment_sha256 differ from the given ones. The genes still fit (same gene
  /// names), so the agent can be evaluated; the numbers just are not those of the original run.
  std::vector<std::string> warnings;
};

/// Reads a `regrasp.genotype/1` file for `def` (whose file hashes to `experiment_sha256`).
/// Refused, with InputError "<file>: <what>" naming the entry and value: not JSON, another format,
/// a missing or mistyped key, a gene count or gene names other than def's ("has 90 genes, the
/// experiment reach-ucb needs 180"; "genes[91].name is 'arm1.g[0][0]', expected ..."), a gene that
/// is not a finite number in [0, 1]. A different experiment name or file hash is a warning.
LoadedGenotype ParseGenotype(std::string_view json_text, std::string_view source_name,
                             const reach::ExperimentDef& def, std::string_view experiment_sha256);
/// ParseGenotype of a file (at most 16 MiB).
LoadedGenotype LoadGenotypeFile(const std::filesystem::path& path, const reach::ExperimentDef& def,
                                std::string_view experiment_sha256);

/// best_eval.csv's header for def: target,step,t_s,target_x_m,target_y_m, then per hand k
/// hand<k>_x_m,hand<k>_y_m,distance<k>_m, then per arm k shoulder<k>_rad,elbow<k>_rad,
/// shoulder_torque<k>_nm,elbow_torque<k>_nm,input<k>_0..2,output<k>_0..N-1.
std::string BestEvalCsvHeader(const reach::ExperimentDef& def);
/// One row (ending in "\n") for a trial step; t_s = step x dt_s. The record's sizes must fit def
/// (REGRASP_DEMAND).
std::string BestEvalCsvRow(const reach::ExperimentDef& def, const reach::StepRecord& record);

/// What `regrasp eval-agent` measured.
struct AgentReport {
  std::string experiment;
  std::string genotype_file;
  int targets = 0;
  std::uint64_t seed = 0;
  reach::ReTest agent;                // the genotype on the fresh targets
  int random_genotypes = 0;           // random controllers compared with (0: none)
  double random_mean_per_target = 0;  // mean over them of their mean per-target fitness
  double random_fitness = 0;          // mean over them of their fitness
  /// "Reached": a hand is within reached_within_m of the target when the target disappears
  /// (ReTest::final_distance_m).
  double reached_within_m = 0.05;
  double random_fraction_reached = 0;  // mean over the random controllers
};

/// `regrasp eval-agent --json`: {"format": "regrasp.eval-agent/1", "experiment", "genotype",
/// "targets", "seed", "reached_within_m", "agent": {"mean_per_target", "fitness",
/// "fraction_reached", "median_final_distance_m", "per_target": [...],
/// "final_distance_m": [...]}, "random": {"genotypes", "mean_per_target", "fitness",
/// "fraction_reached"}}, pretty-printed, ending in "\n".
std::string AgentReportJson(const AgentReport& report);

/// How an evolve run ended: its whole budget, or stopped by a request.
enum class RunStatus { kFinished, kCancelled };
/// "finished", "cancelled" (run.json's `status`).
std::string_view ToString(RunStatus status);
/// The status ToString names `name`; nullopt for any other text.
std::optional<RunStatus> ParseRunStatus(std::string_view name);

/// What `regrasp evolve` ran with, for run.json.
struct RunRecord {
  std::string experiment;         // ExperimentDef::name
  std::string experiment_file;    // as given on the command line
  std::string experiment_sha256;  // of its bytes; DIR/experiment.yaml holds a copy
  reach::Variant variant = reach::Variant::kUcu;
  reach::SearchMethod method = reach::SearchMethod::kMicrobial;
  std::uint64_t seed = 0;
  std::string engine_version;
  std::int64_t tournaments = 0;  // the budget used (the experiment's or --tournaments)
  bool tournaments_overridden = false;
  int jobs = 1;  // recorded only: results do not depend on it
  RunStatus status = RunStatus::kFinished;
  int epochs = 0;
  std::int64_t evaluations = 0;
  double validation_fitness = 0;
  double wall_time_s = 0;  // the only value that differs between identical runs
};

/// run.json (`regrasp.evolve-run/1`), pretty-printed with 2 spaces, keys in RunRecord's order.
std::string RunJson(const RunRecord& record);

/// Reads run.json back; nullopt when the file is missing or not a well-formed evolve-run record
/// (a resumable study then reruns that run).
std::optional<RunRecord> ReadRunJson(const std::filesystem::path& path);

/// One run of a study (a row of study.csv).
struct StudyRow {
  /// The group: the experiment name, or "<name>.<method>" when the study lists methods.
  std::string run;
  std::string experiment;
  reach::Variant variant = reach::Variant::kUcu;
  reach::SearchMethod method = reach::SearchMethod::kMicrobial;
  std::uint64_t seed = 0;
  std::int64_t tournaments = 0;
  std::int64_t evaluations = 0;
  double validation_fitness = 0;  // on the 20 validation targets that picked the best agent
  int retest_targets = 0;
  double retest_mean_per_target = 0;  // on fresh targets (reach::EvaluateOnFreshTargets)
  double retest_fitness = 0;
  std::string experiment_sha256;
  std::string engine_version;
};

/// study.csv: header run,experiment,variant,arms,method,seed,tournaments,evaluations,
/// validation_fitness,retest_targets,retest_mean_per_target,retest_fitness,experiment_sha256,
/// engine_version; one row per run in the given order.
std::string StudyCsv(std::span<const StudyRow> rows);
/// One study row as JSON (for the run's study-row.json, the resume record) and back; nullopt when
/// the text is not such a record.
std::string StudyRowJson(const StudyRow& row);
std::optional<StudyRow> ParseStudyRowJson(std::string_view text);

/// study_summary.csv: header run,variant,arms,method,measure,n,mean,ci95_lo,ci95_hi,median; per
/// group (rows with the same `run`, in order of first appearance) two rows, measure
/// validation_fitness and retest_fitness. The interval is reach::MeanConfidenceInterval at 0.95;
/// its cells are empty for n < 2.
std::string StudySummaryCsv(std::span<const StudyRow> rows);

/// The group pairs a study compares, in order: every pair (a, b) of groups, a before b, with the
/// same arm count and either the same method or the same experiment. For the shipped study:
/// (reach-ucu, reach-fsu) and (reach-ucb, reach-fsb).
std::vector<std::pair<std::string, std::string>> StudyPairs(std::span<const StudyRow> rows);

/// study_tests.csv: header a,b,measure,n_a,n_b,median_a,median_b,u,z,p_two_sided,exact; one row
/// per StudyPairs pair: the Mann-Whitney U test (reach::MannWhitneyU, U of a) of retest_fitness,
/// the fresh-target measure (the validation fitness chose the agent, so it is biased upward).
std::string StudyTestsCsv(std::span<const StudyRow> rows);

}  // namespace regrasp::formats
