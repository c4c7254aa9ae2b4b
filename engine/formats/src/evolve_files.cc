#include "regrasp/formats/evolve_files.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <system_error>
#include <utility>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/text.h"
#include "regrasp/formats/csv.h"
#include "regrasp/reach/genotype.h"
#include "regrasp/reach/statistics.h"
#include "yaml_reader.h"

namespace regrasp::formats {
namespace {

using nlohmann::ordered_json;

constexpr std::string_view kGenotypeFormat = "regrasp.genotype/1";
constexpr std::string_view kRunFormat = "regrasp.evolve-run/1";
constexpr std::string_view kStudyRowFormat = "regrasp.study-row/1";
constexpr std::uintmax_t kMaxGenotypeBytes = 16u << 20;

// The shortest text that parses back to the same double (std::to_chars), e.g. "0.1", "1e-05".
void AppendNumber(std::string& out, double v) {
  REGRASP_DEMAND_MSG(std::isfinite(v), "a non-finite number in an experiment output");
  out += base::ShortestDouble(v);
}

std::string Number(double v) {
  std::string s;
  AppendNumber(s, v);
  return s;
}

// The record `read` returns, or nullopt when the text is not one (bad JSON, a missing or mistyped
// key): the callers treat an unreadable record as absent.
template <typename Read>
auto OrNothing(Read read) -> decltype(read()) {
  try {
    return read();
  } catch (const base::InputError&) {
    return std::nullopt;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

std::string VariantText(reach::Variant v) { return std::string(reach::VariantName(v)); }
std::string MethodText(reach::SearchMethod m) { return std::string(reach::SearchMethodName(m)); }

// A group of study rows (one `run`), in order of first appearance.
struct Group {
  std::string run;
  std::string experiment;
  reach::Variant variant;
  reach::SearchMethod method;
  std::vector<double> validation;
  std::vector<double> retest;
};

std::vector<Group> Groups(std::span<const StudyRow> rows) {
  std::vector<Group> groups;
  for (const StudyRow& r : rows) {
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.run == r.run; });
    if (it == groups.end()) {
      groups.push_back({r.run, r.experiment, r.variant, r.method, {}, {}});
      it = groups.end() - 1;
    }
    it->validation.push_back(r.validation_fitness);
    it->retest.push_back(r.retest_fitness);
  }
  return groups;
}

// --- JSON reading helpers: every problem names the entry and what is wrong. -------------------

class JsonReader {
 public:
  explicit JsonReader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void Fail(const std::string& what) const {
    throw base::InputError(base::OneLine(internal::Printable(source_, 4096) + ": " + what));
  }
  const nlohmann::json& Key(const nlohmann::json& j, const char* key) const {
    if (!j.contains(key)) Fail(std::string("missing key '") + key + "'");
    return j.at(key);
  }
  std::string String(const nlohmann::json& j, const char* key) const {
    const nlohmann::json& v = Key(j, key);
    if (!v.is_string()) Fail(std::string(key) + ": expected a string, got " + Show(v));
    return v.get<std::string>();
  }
  double Double(const nlohmann::json& j, const char* key) const {
    const nlohmann::json& v = Key(j, key);
    if (!v.is_number()) Fail(std::string(key) + ": expected a number, got " + Show(v));
    return v.get<double>();
  }
  std::int64_t Int(const nlohmann::json& j, const char* key) const {
    const nlohmann::json& v = Key(j, key);
    if (!v.is_number_integer()) Fail(std::string(key) + ": expected an integer, got " + Show(v));
    return v.get<std::int64_t>();
  }
  std::uint64_t Unsigned(const nlohmann::json& j, const char* key) const {
    const nlohmann::json& v = Key(j, key);
    if (!v.is_number_unsigned()) {
      Fail(std::string(key) + ": expected a non-negative integer, got " + Show(v));
    }
    return v.get<std::uint64_t>();
  }
  static std::string Show(const nlohmann::json& v) { return internal::Printable(v.dump(), 40); }

 private:
  std::string source_;
};

nlohmann::json ParseJson(const JsonReader& r, std::string_view text, std::string_view what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string message = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, ..." without the bracketed id.
    if (const auto at = message.find("] "); at != std::string::npos) message.erase(0, at + 2);
    r.Fail("not a " + std::string(what) + " (not JSON: " + message + ")");
  }
}

void CheckFormat(const JsonReader& r, const nlohmann::json& j, std::string_view format,
                 std::string_view what) {
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string()) {
    r.Fail("not a " + std::string(what) + " (no \"format\": \"" + std::string(format) + "\")");
  }
  if (j["format"].get<std::string>() != format) {
    r.Fail("not a " + std::string(what) + ": format is '" +
           internal::Printable(j["format"].get<std::string>()) + "', expected '" +
           std::string(format) + "'");
  }
}

}  // namespace

std::string FitnessCsv(std::span<const reach::EpochStats> epochs) {
  std::string out = "epoch,tournaments,evaluations,best,mean,worst\n";
  for (const reach::EpochStats& e : epochs) {
    out += std::to_string(e.epoch) + "," + std::to_string(e.tournaments) + "," +
           std::to_string(e.evaluations) + ",";
    AppendNumber(out, e.best);
    out += ",";
    AppendNumber(out, e.mean);
    out += ",";
    AppendNumber(out, e.worst);
    out += "\n";
  }
  return out;
}

std::vector<double> DecodedGeneValues(const reach::ExperimentDef& def,
                                      std::span<const double> genes) {
  // The order of genotype.h's layout, read back out of the decoded agent.
  const reach::Agent agent = reach::Decode(def, genes);
  std::vector<double> values;
  values.reserve(genes.size());
  for (const reach::ArmController& arm : agent.arms) {
    const reach::CtrnnParams& p = arm.ctrnn;
    values.insert(values.end(), p.input_gain.begin(), p.input_gain.end());
    values.insert(values.end(), p.tau_s.begin(), p.tau_s.end());
    values.insert(values.end(), p.bias.begin(), p.bias.end());
    values.insert(values.end(), p.weight.begin(), p.weight.end());
    values.push_back(arm.shoulder_gain);
    values.push_back(arm.elbow_gain);
    if (arm.synergy) values.push_back(*arm.synergy);
  }
  REGRASP_DEMAND(values.size() == genes.size());
  return values;
}

GenotypeRecord MakeGenotypeRecord(const reach::ExperimentDef& def, std::string experiment_sha256,
                                  std::uint64_t seed, std::string engine_version,
                                  std::int64_t evaluations, double validation_fitness,
                                  std::span<const double> genes) {
  GenotypeRecord r;
  r.experiment = def.name;
  r.experiment_sha256 = std::move(experiment_sha256);
  r.variant = def.variant;
  r.method = def.search.method;
  r.seed = seed;
  r.engine_version = std::move(engine_version);
  r.evaluations = evaluations;
  r.validation_fitness = validation_fitness;
  r.gene_names = reach::GeneNames(def);
  r.genes.assign(genes.begin(), genes.end());
  r.values = DecodedGeneValues(def, genes);
  return r;
}

std::string GenotypeJson(const GenotypeRecord& record) {
  REGRASP_DEMAND(record.gene_names.size() == record.genes.size() &&
                 record.values.size() == record.genes.size());
  ordered_json j;
  j["format"] = kGenotypeFormat;
  j["experiment"] = record.experiment;
  j["experiment_sha256"] = record.experiment_sha256;
  j["variant"] = VariantText(record.variant);
  j["method"] = MethodText(record.method);
  j["seed"] = record.seed;
  j["engine_version"] = record.engine_version;
  j["evaluations"] = record.evaluations;
  REGRASP_DEMAND(std::isfinite(record.validation_fitness));
  j["validation_fitness"] = record.validation_fitness;
  ordered_json genes = ordered_json::array();
  for (std::size_t i = 0; i < record.genes.size(); ++i) {
    REGRASP_DEMAND(std::isfinite(record.genes[i]) && std::isfinite(record.values[i]));
    genes.push_back(
        {{"name", record.gene_names[i]}, {"gene", record.genes[i]}, {"value", record.values[i]}});
  }
  j["genes"] = genes;
  return j.dump(2) + "\n";
}

LoadedGenotype ParseGenotype(std::string_view json_text, std::string_view source_name,
                             const reach::ExperimentDef& def, std::string_view experiment_sha256) {
  const JsonReader r{std::string(source_name)};
  const nlohmann::json j = ParseJson(r, json_text, "genotype file");
  CheckFormat(r, j, kGenotypeFormat, "genotype file");
  LoadedGenotype out;
  GenotypeRecord& g = out.record;
  g.experiment = r.String(j, "experiment");
  g.experiment_sha256 = r.String(j, "experiment_sha256");
  const std::string variant = r.String(j, "variant");
  const auto v = reach::ParseVariant(variant);
  if (!v) r.Fail("variant: unknown variant '" + internal::Printable(variant) + "'");
  g.variant = *v;
  const std::string method = r.String(j, "method");
  const auto m = reach::ParseSearchMethod(method);
  if (!m) r.Fail("method: unknown method '" + internal::Printable(method) + "'");
  g.method = *m;
  g.seed = r.Unsigned(j, "seed");
  g.engine_version = r.String(j, "engine_version");
  g.evaluations = r.Int(j, "evaluations");
  g.validation_fitness = r.Double(j, "validation_fitness");

  const nlohmann::json& genes = r.Key(j, "genes");
  if (!genes.is_array()) r.Fail("genes: expected a list, got " + JsonReader::Show(genes));
  const std::vector<std::string> names = reach::GeneNames(def);
  if (genes.size() != names.size()) {
    r.Fail("has " + std::to_string(genes.size()) + " genes, the experiment " + def.name +
           " (variant " + VariantText(def.variant) + ", " + std::to_string(def.controller.neurons) +
           " neurons) needs " + std::to_string(names.size()));
  }
  if (g.variant != def.variant) {
    r.Fail("variant: the genotype is for variant " + variant + ", the experiment " + def.name +
           " is " + VariantText(def.variant));
  }
  for (std::size_t i = 0; i < genes.size(); ++i) {
    const std::string at = "genes[" + std::to_string(i) + "]";
    const nlohmann::json& e = genes[i];
    if (!e.is_object()) r.Fail(at + ": expected an object, got " + JsonReader::Show(e));
    const JsonReader ri{std::string(source_name) + ": " + at};
    const std::string name = ri.String(e, "name");
    if (name != names[i]) {
      r.Fail(at + ".name is '" + internal::Printable(name) + "', expected '" + names[i] +
             "' (the gene layout of this experiment)");
    }
    const nlohmann::json& gene = ri.Key(e, "gene");
    if (!gene.is_number()) r.Fail(at + ".gene: expected a number, got " + JsonReader::Show(gene));
    const double x = gene.get<double>();
    if (!(x >= 0.0 && x <= 1.0)) {
      r.Fail(at + ".gene (" + name + "): " + JsonReader::Show(gene) + " is outside [0, 1]");
    }
    g.gene_names.push_back(name);
    g.genes.push_back(x);
    g.values.push_back(e.contains("value") && e["value"].is_number() ? e["value"].get<double>()
                                                                     : std::nan(""));
  }
  if (g.experiment != def.name) {
    out.warnings.push_back(std::string(source_name) + ": made for experiment '" +
                           internal::Printable(g.experiment) + "', evaluating it on '" + def.name +
                           "'");
  } else if (!experiment_sha256.empty() && g.experiment_sha256 != experiment_sha256) {
    out.warnings.push_back(std::string(source_name) +
                           ": made from a different version of the experiment file (sha256 " +
                           internal::Printable(g.experiment_sha256, 12) + "... vs " +
                           std::string(experiment_sha256.substr(0, 12)) + "...)");
  }
  return out;
}

LoadedGenotype LoadGenotypeFile(const std::filesystem::path& path, const reach::ExperimentDef& def,
                                std::string_view experiment_sha256) {
  return ParseGenotype(base::ReadFile(path, {"genotype", kMaxGenotypeBytes}), path.string(), def,
                       experiment_sha256);
}

std::string BestEvalCsvHeader(const reach::ExperimentDef& def) {
  const int arms = reach::ArmCount(def.variant);
  std::string out = "target,step,t_s,target_x_m,target_y_m";
  for (int k = 0; k < arms; ++k) {
    const std::string s = std::to_string(k);
    out += ",hand" + s + "_x_m,hand" + s + "_y_m,distance" + s + "_m";
  }
  for (int k = 0; k < arms; ++k) {
    const std::string s = std::to_string(k);
    out += ",shoulder" + s + "_rad,elbow" + s + "_rad,shoulder_torque" + s + "_nm,elbow_torque" +
           s + "_nm";
    for (int i = 0; i < reach::kControllerInputs; ++i) {
      out += ",input" + s + "_" + std::to_string(i);
    }
    for (int i = 0; i < def.controller.neurons; ++i) {
      out += ",output" + s + "_" + std::to_string(i);
    }
  }
  return out + "\n";
}

std::string BestEvalCsvRow(const reach::ExperimentDef& def, const reach::StepRecord& r) {
  const std::size_t arms = static_cast<std::size_t>(reach::ArmCount(def.variant));
  const std::size_t n = static_cast<std::size_t>(def.controller.neurons);
  const std::size_t in = reach::kControllerInputs;
  REGRASP_DEMAND(r.p_TH.size() == arms && r.distance_m.size() == arms &&
                 r.torque_nm.size() == 2 * arms && r.joint_rad.size() == 2 * arms &&
                 r.inputs.size() == in * arms && r.outputs.size() == n * arms);
  std::string out = std::to_string(r.target) + "," + std::to_string(r.step) + ",";
  AppendNumber(out, r.step * def.trials.dt_s);
  for (double v : {r.p_T.x, r.p_T.y}) {
    out += ",";
    AppendNumber(out, v);
  }
  for (std::size_t k = 0; k < arms; ++k) {
    for (double v : {r.p_TH[k].x, r.p_TH[k].y, r.distance_m[k]}) {
      out += ",";
      AppendNumber(out, v);
    }
  }
  for (std::size_t k = 0; k < arms; ++k) {
    for (double v :
         {r.joint_rad[2 * k], r.joint_rad[2 * k + 1], r.torque_nm[2 * k], r.torque_nm[2 * k + 1]}) {
      out += ",";
      AppendNumber(out, v);
    }
    for (std::size_t i = 0; i < in; ++i) {
      out += ",";
      AppendNumber(out, r.inputs[k * in + i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      out += ",";
      AppendNumber(out, r.outputs[k * n + i]);
    }
  }
  return out + "\n";
}

std::string AgentReportJson(const AgentReport& report) {
  ordered_json j;
  j["format"] = "regrasp.eval-agent/1";
  j["experiment"] = report.experiment;
  j["genotype"] = report.genotype_file;
  j["targets"] = report.targets;
  j["seed"] = report.seed;
  j["reached_within_m"] = report.reached_within_m;
  const std::vector<double>& final_m = report.agent.final_distance_m;
  const double median = final_m.empty() ? 0.0 : reach::Median(final_m);
  j["agent"] = {{"mean_per_target", report.agent.mean_per_target},
                {"fitness", report.agent.fitness},
                {"fraction_reached", reach::FractionReached(report.agent, report.reached_within_m)},
                {"median_final_distance_m", median},
                {"per_target", report.agent.per_target},
                {"final_distance_m", report.agent.final_distance_m}};
  j["random"] = {{"genotypes", report.random_genotypes},
                 {"mean_per_target", report.random_mean_per_target},
                 {"fitness", report.random_fitness},
                 {"fraction_reached", report.random_fraction_reached}};
  return j.dump(2) + "\n";
}

std::string_view ToString(RunStatus status) {
  return status == RunStatus::kCancelled ? "cancelled" : "finished";
}

std::optional<RunStatus> ParseRunStatus(std::string_view name) {
  for (const RunStatus status : {RunStatus::kFinished, RunStatus::kCancelled}) {
    if (ToString(status) == name) return status;
  }
  return std::nullopt;
}

std::string RunJson(const RunRecord& r) {
  ordered_json j;
  j["format"] = kRunFormat;
  j["experiment"] = r.experiment;
  j["experiment_file"] = r.experiment_file;
  j["experiment_copy"] = "experiment.yaml";
  j["experiment_sha256"] = r.experiment_sha256;
  j["variant"] = VariantText(r.variant);
  j["method"] = MethodText(r.method);
  j["seed"] = r.seed;
  j["engine_version"] = r.engine_version;
  j["options"] = {{"tournaments", r.tournaments},
                  {"tournaments_overridden", r.tournaments_overridden},
                  {"jobs", r.jobs}};
  j["status"] = ToString(r.status);
  j["epochs"] = r.epochs;
  j["evaluations"] = r.evaluations;
  REGRASP_DEMAND(std::isfinite(r.validation_fitness) && std::isfinite(r.wall_time_s));
  j["validation_fitness"] = r.validation_fitness;
  j["wall_time_s"] = r.wall_time_s;
  return j.dump(2) + "\n";
}

std::optional<RunRecord> ReadRunJson(const std::filesystem::path& path) {
  return OrNothing([&]() -> std::optional<RunRecord> {
    const std::string text = base::ReadFile(path, {"run", 1u << 20});
    const JsonReader r{path.string()};
    const nlohmann::json j = ParseJson(r, text, "run record");
    CheckFormat(r, j, kRunFormat, "run record");
    RunRecord out;
    out.experiment = r.String(j, "experiment");
    out.experiment_file = r.String(j, "experiment_file");
    out.experiment_sha256 = r.String(j, "experiment_sha256");
    const auto v = reach::ParseVariant(r.String(j, "variant"));
    const auto m = reach::ParseSearchMethod(r.String(j, "method"));
    if (!v || !m) return std::nullopt;
    out.variant = *v;
    out.method = *m;
    out.seed = r.Unsigned(j, "seed");
    out.engine_version = r.String(j, "engine_version");
    const nlohmann::json& options = r.Key(j, "options");
    out.tournaments = r.Int(options, "tournaments");
    const nlohmann::json& over = r.Key(options, "tournaments_overridden");
    if (!over.is_boolean()) return std::nullopt;
    out.tournaments_overridden = over.get<bool>();
    out.jobs = static_cast<int>(r.Int(options, "jobs"));
    const auto status = ParseRunStatus(r.String(j, "status"));
    if (!status) return std::nullopt;
    out.status = *status;
    out.epochs = static_cast<int>(r.Int(j, "epochs"));
    out.evaluations = r.Int(j, "evaluations");
    out.validation_fitness = r.Double(j, "validation_fitness");
    out.wall_time_s = r.Double(j, "wall_time_s");
    return out;
  });
}

std::string StudyCsv(std::span<const StudyRow> rows) {
  std::string out =
      "run,experiment,variant,arms,method,seed,tournaments,evaluations,validation_fitness,"
      "retest_targets,retest_mean_per_target,retest_fitness,experiment_sha256,engine_version\n";
  for (const StudyRow& r : rows) {
    out += CsvLine({r.run, r.experiment, VariantText(r.variant),
                    std::to_string(reach::ArmCount(r.variant)), MethodText(r.method),
                    std::to_string(r.seed), std::to_string(r.tournaments),
                    std::to_string(r.evaluations), Number(r.validation_fitness),
                    std::to_string(r.retest_targets), Number(r.retest_mean_per_target),
                    Number(r.retest_fitness), r.experiment_sha256, r.engine_version});
  }
  return out;
}

std::string StudyRowJson(const StudyRow& r) {
  ordered_json j;
  j["format"] = kStudyRowFormat;
  j["run"] = r.run;
  j["experiment"] = r.experiment;
  j["variant"] = VariantText(r.variant);
  j["method"] = MethodText(r.method);
  j["seed"] = r.seed;
  j["tournaments"] = r.tournaments;
  j["evaluations"] = r.evaluations;
  j["validation_fitness"] = r.validation_fitness;
  j["retest_targets"] = r.retest_targets;
  j["retest_mean_per_target"] = r.retest_mean_per_target;
  j["retest_fitness"] = r.retest_fitness;
  j["experiment_sha256"] = r.experiment_sha256;
  j["engine_version"] = r.engine_version;
  return j.dump(2) + "\n";
}

std::optional<StudyRow> ParseStudyRowJson(std::string_view text) {
  return OrNothing([&]() -> std::optional<StudyRow> {
    const JsonReader r{"study-row.json"};
    const nlohmann::json j = ParseJson(r, text, "study row");
    CheckFormat(r, j, kStudyRowFormat, "study row");
    StudyRow row;
    row.run = r.String(j, "run");
    row.experiment = r.String(j, "experiment");
    const auto v = reach::ParseVariant(r.String(j, "variant"));
    const auto m = reach::ParseSearchMethod(r.String(j, "method"));
    if (!v || !m) return std::nullopt;
    row.variant = *v;
    row.method = *m;
    row.seed = r.Unsigned(j, "seed");
    row.tournaments = r.Int(j, "tournaments");
    row.evaluations = r.Int(j, "evaluations");
    row.validation_fitness = r.Double(j, "validation_fitness");
    row.retest_targets = static_cast<int>(r.Int(j, "retest_targets"));
    row.retest_mean_per_target = r.Double(j, "retest_mean_per_target");
    row.retest_fitness = r.Double(j, "retest_fitness");
    row.experiment_sha256 = r.String(j, "experiment_sha256");
    row.engine_version = r.String(j, "engine_version");
    return row;
  });
}

std::string StudySummaryCsv(std::span<const StudyRow> rows) {
  std::string out = "run,variant,arms,method,measure,n,mean,ci95_lo,ci95_hi,median\n";
  for (const Group& g : Groups(rows)) {
    for (const auto& [measure, values] :
         {std::pair<const char*, const std::vector<double>*>{"validation_fitness", &g.validation},
          {"retest_fitness", &g.retest}}) {
      std::vector<std::string> fields = {g.run,
                                         VariantText(g.variant),
                                         std::to_string(reach::ArmCount(g.variant)),
                                         MethodText(g.method),
                                         measure,
                                         std::to_string(values->size())};
      if (values->size() >= 2) {
        const reach::MeanInterval m = reach::MeanConfidenceInterval(*values, 0.95);
        fields.insert(fields.end(), {Number(m.mean), Number(m.lo), Number(m.hi)});
      } else {
        fields.insert(fields.end(), {Number((*values)[0]), "", ""});
      }
      fields.push_back(Number(reach::Median(*values)));
      out += CsvLine(fields);
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> StudyPairs(std::span<const StudyRow> rows) {
  const std::vector<Group> groups = Groups(rows);
  std::vector<std::pair<std::string, std::string>> pairs;
  for (std::size_t a = 0; a < groups.size(); ++a) {
    for (std::size_t b = a + 1; b < groups.size(); ++b) {
      const Group& x = groups[a];
      const Group& y = groups[b];
      if (reach::ArmCount(x.variant) != reach::ArmCount(y.variant)) continue;
      if (x.method != y.method && x.experiment != y.experiment) continue;
      pairs.emplace_back(x.run, y.run);
    }
  }
  return pairs;
}

std::string StudyTestsCsv(std::span<const StudyRow> rows) {
  const std::vector<Group> groups = Groups(rows);
  auto find = [&](const std::string& run) -> const Group& {
    return *std::find_if(groups.begin(), groups.end(),
                         [&](const Group& g) { return g.run == run; });
  };
  std::string out = "a,b,measure,n_a,n_b,median_a,median_b,u,z,p_two_sided,exact\n";
  for (const auto& [a, b] : StudyPairs(rows)) {
    const Group& x = find(a);
    const Group& y = find(b);
    const reach::RankTest t = reach::MannWhitneyU(x.retest, y.retest);
    out += CsvLine({a, b, "retest_fitness", std::to_string(t.n1), std::to_string(t.n2),
                    Number(reach::Median(x.retest)), Number(reach::Median(y.retest)), Number(t.u),
                    Number(t.z), Number(t.p_two_sided), t.exact ? "true" : "false"});
  }
  return out;
}

}  // namespace regrasp::formats
