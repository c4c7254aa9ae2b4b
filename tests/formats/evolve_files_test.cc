// Tests for regrasp/formats/evolve_files.h: the files of `regrasp evolve`, `eval-agent` and
// `evolve-study`, checked against hand-written expectations.
#include "regrasp/formats/evolve_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/reach/genotype.h"

namespace regrasp::formats {
namespace {

// A small experiment: 4 neurons -> 3*4 + 4 + 4 + 16 + 2 = 38 genes per arm (+1 with synergy).
reach::ExperimentDef Small(reach::Variant variant) {
  reach::ExperimentDef def;
  def.name = "small";
  def.variant = variant;
  def.controller.neurons = 4;
  return def;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// fitness.csv: the header and one row per epoch, numbers in their shortest exact form.
TEST(EvolveFilesTest, FitnessCsv) {
  const std::vector<reach::EpochStats> epochs = {{0, 40, 80, 0.5, 0.25, 0.125},
                                                 {1, 80, 160, 0.75, 0.1, 1e-05}};
  EXPECT_EQ(FitnessCsv(epochs),
            "epoch,tournaments,evaluations,best,mean,worst\n"
            "0,40,80,0.5,0.25,0.125\n"
            "1,80,160,0.75,0.1,1e-05\n");
  EXPECT_EQ(FitnessCsv({}), "epoch,tournaments,evaluations,best,mean,worst\n");
}

// Decoded values follow genotype.h's layout and ranges: genes 0 and 1 map to the range ends
// (tau exponential: 0.01 s and 4 s), the synergy gene 0.5 to K = 2.75.
TEST(EvolveFilesTest, DecodedGeneValuesByHand) {
  const reach::ExperimentDef def = Small(reach::Variant::kFsu);
  ASSERT_EQ(reach::GenotypeLength(def), 39);
  std::vector<double> genes(39, 0.0);
  genes[38] = 0.5;  // synergy
  std::vector<double> v = DecodedGeneValues(def, genes);
  ASSERT_EQ(v.size(), 39u);
  for (int i = 0; i < 12; ++i) EXPECT_DOUBLE_EQ(v[i], -5.0) << "input gain " << i;
  for (int i = 12; i < 16; ++i) EXPECT_NEAR(v[i], 0.01, 1e-15) << "tau " << i;
  for (int i = 16; i < 20; ++i) EXPECT_DOUBLE_EQ(v[i], -3.0) << "bias " << i;
  for (int i = 20; i < 36; ++i) EXPECT_DOUBLE_EQ(v[i], -8.0) << "weight " << i;
  EXPECT_DOUBLE_EQ(v[36], 0.1);
  EXPECT_DOUBLE_EQ(v[37], 0.1);
  EXPECT_DOUBLE_EQ(v[38], 2.75);
  std::fill(genes.begin(), genes.end(), 1.0);
  v = DecodedGeneValues(def, genes);
  EXPECT_DOUBLE_EQ(v[0], 5.0);
  EXPECT_NEAR(v[12], 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(v[16], 3.0);
  EXPECT_DOUBLE_EQ(v[20], 8.0);
  EXPECT_DOUBLE_EQ(v[36], 10.0);
  EXPECT_DOUBLE_EQ(v[38], 3.0);
  // Gene 0.5 of a weight: the middle of [-8, 8]; of tau: sqrt(0.01 * 4) = 0.2 s.
  genes[21] = 0.5;
  genes[13] = 0.5;
  v = DecodedGeneValues(def, genes);
  EXPECT_DOUBLE_EQ(v[21], 0.0);
  EXPECT_NEAR(v[13], 0.2, 1e-12);
}

GenotypeRecord Record(const reach::ExperimentDef& def, double gene = 0.25) {
  std::vector<double> genes(static_cast<std::size_t>(reach::GenotypeLength(def)), gene);
  genes[0] = 0.125;
  return MakeGenotypeRecord(def, std::string(64, 'a'), 18446744073709551615ull, "0.2.0+test", 8000,
                            0.625, genes);
}

// best_genotype.json has the documented keys in order, the names of GeneNames and decoded values.
TEST(EvolveFilesTest, GenotypeJsonContents) {
  const reach::ExperimentDef def = Small(reach::Variant::kUcb);
  const std::string text = GenotypeJson(Record(def));
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "experiment", "experiment_sha256", "variant",
                                            "method", "seed", "engine_version", "evaluations",
                                            "validation_fitness", "genes"}));
  EXPECT_EQ(j["format"], "regrasp.genotype/1");
  EXPECT_EQ(j["variant"], "ucb");
  EXPECT_EQ(j["method"], "microbial");
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  EXPECT_EQ(j["evaluations"], 8000);
  EXPECT_EQ(j["validation_fitness"], 0.625);
  ASSERT_EQ(j["genes"].size(), 76u);
  EXPECT_EQ(j["genes"][0]["name"], reach::GeneNames(def)[0]);
  EXPECT_EQ(j["genes"][0]["gene"], 0.125);
  EXPECT_DOUBLE_EQ(j["genes"][0]["value"].get<double>(), -5.0 + 0.125 * 10.0);  // input gain
  EXPECT_EQ(j["genes"][75]["name"], "arm1.motor.elbow");
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(GenotypeJson(Record(def)), text);  // deterministic
}

// A written genotype reads back gene for gene, without warnings for its own experiment.
TEST(EvolveFilesTest, GenotypeRoundTrip) {
  const reach::ExperimentDef def = Small(reach::Variant::kFsb);
  const GenotypeRecord written = Record(def, 0.1 + 1e-16);
  const LoadedGenotype read =
      ParseGenotype(GenotypeJson(written), "g.json", def, std::string(64, 'a'));
  EXPECT_TRUE(read.warnings.empty());
  EXPECT_EQ(read.record.genes, written.genes);
  EXPECT_EQ(read.record.gene_names, written.gene_names);
  EXPECT_EQ(read.record.seed, written.seed);
  EXPECT_EQ(read.record.variant, reach::Variant::kFsb);
  EXPECT_EQ(read.record.validation_fitness, 0.625);
}

std::string GenotypeError(const std::string& text, const reach::ExperimentDef& def) {
  try {
    (void)ParseGenotype(text, "g.json", def, "");
  } catch (const base::InputError& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test bug: '" << from << "' not found";
    return text;
  }
  return text.replace(at, from.size(), to);
}

// Bad genotype files: one line naming the file and the entry.
TEST(EvolveFilesTest, GenotypeErrors) {
  const reach::ExperimentDef ucu = Small(reach::Variant::kUcu);
  const reach::ExperimentDef ucb = Small(reach::Variant::kUcb);
  const std::string good = GenotypeJson(Record(ucu));
  EXPECT_EQ(GenotypeError(good, ucb),
            "g.json: has 38 genes, the experiment small (variant ucb, 4 neurons) needs 76");
  EXPECT_EQ(GenotypeError(Replace(good, "\"gene\": 0.25", "\"gene\": 1.5"), ucu),
            "g.json: genes[1].gene (arm0.g[0][1]): 1.5 is outside [0, 1]");
  EXPECT_EQ(GenotypeError(Replace(good, "\"gene\": 0.25", "\"gene\": \"x\""), ucu),
            "g.json: genes[1].gene: expected a number, got \"x\"");
  EXPECT_EQ(GenotypeError(Replace(good, "\"name\": \"arm0.g[0][1]\"", "\"name\": \"zz\""), ucu),
            "g.json: genes[1].name is 'zz', expected 'arm0.g[0][1]' (the gene layout of this "
            "experiment)");
  EXPECT_EQ(GenotypeError(Replace(good, "regrasp.genotype/1", "regrasp.plan/1"), ucu),
            "g.json: not a genotype file: format is 'regrasp.plan/1', expected "
            "'regrasp.genotype/1'");
  EXPECT_EQ(GenotypeError(Replace(good, "\"seed\"", "\"sead\""), ucu),
            "g.json: missing key 'seed'");
  EXPECT_EQ(GenotypeError("[1, 2]", ucu),
            "g.json: not a genotype file (no \"format\": \"regrasp.genotype/1\")");
  const std::string bad_json = GenotypeError("{\"format\": ", ucu);
  EXPECT_EQ(bad_json.rfind("g.json: not a genotype file (not JSON: parse error at line 1", 0), 0u)
      << bad_json;
  EXPECT_EQ(bad_json.find('\n'), std::string::npos);
}

// Another experiment name or another file hash is a warning, not an error.
TEST(EvolveFilesTest, GenotypeFromAnotherExperimentWarns) {
  reach::ExperimentDef def = Small(reach::Variant::kUcu);
  const std::string text = GenotypeJson(Record(def));
  const LoadedGenotype other_hash = ParseGenotype(text, "g.json", def, std::string(64, 'b'));
  ASSERT_EQ(other_hash.warnings.size(), 1u);
  EXPECT_NE(other_hash.warnings[0].find("different version of the experiment file"),
            std::string::npos);
  def.name = "renamed";
  const LoadedGenotype other_name = ParseGenotype(text, "g.json", def, std::string(64, 'a'));
  ASSERT_EQ(other_name.warnings.size(), 1u);
  EXPECT_EQ(other_name.warnings[0],
            "g.json: made for experiment 'small', evaluating it on 'renamed'");
}

// best_eval.csv's header for two arms of 4 neurons, column by column.
TEST(EvolveFilesTest, BestEvalHeaderTwoArms) {
  const reach::ExperimentDef def = Small(reach::Variant::kUcb);
  EXPECT_EQ(BestEvalCsvHeader(def),
            "target,step,t_s,target_x_m,target_y_m,"
            "hand0_x_m,hand0_y_m,distance0_m,hand1_x_m,hand1_y_m,distance1_m,"
            "shoulder0_rad,elbow0_rad,shoulder_torque0_nm,elbow_torque0_nm,"
            "input0_0,input0_1,input0_2,output0_0,output0_1,output0_2,output0_3,"
            "shoulder1_rad,elbow1_rad,shoulder_torque1_nm,elbow_torque1_nm,"
            "input1_0,input1_1,input1_2,output1_0,output1_1,output1_2,output1_3\n");
}

// One best_eval.csv row: every value in its column, t_s = step x dt_s.
TEST(EvolveFilesTest, BestEvalRowOneArm) {
  const reach::ExperimentDef def = Small(reach::Variant::kUcu);
  reach::StepRecord r;
  r.target = 2;
  r.step = 150;
  r.p_T = {0.5, 1.25};
  r.p_TH = {{1.5, -0.25}};
  r.distance_m = {0.75};
  r.joint_rad = {0.1, -0.2};
  r.torque_nm = {3.0, -4.5};
  r.inputs = {-1.0, 1.5, 0.3};
  r.outputs = {0.125, 0.25, 0.5, 0.875};
  const std::string row = BestEvalCsvRow(def, r);
  EXPECT_EQ(row,
            "2,150,1.5,0.5,1.25,1.5,-0.25,0.75,0.1,-0.2,3,-4.5,-1,1.5,0.3,0.125,0.25,0.5,0.875\n");
  EXPECT_EQ(Cells(Lines(row)[0]).size(), Cells(Lines(BestEvalCsvHeader(def))[0]).size());
  r.outputs.pop_back();  // a record that does not fit the experiment is a bug
  EXPECT_THROW((void)BestEvalCsvRow(def, r), base::InternalError);
}

// run.json reads back field for field; a missing or broken file is nullopt.
TEST(EvolveFilesTest, RunJsonRoundTrip) {
  RunRecord r;
  r.experiment = "reach-ucu";
  r.experiment_file = "scenes/reach-ucu.yaml";
  r.experiment_sha256 = std::string(64, 'c');
  r.variant = reach::Variant::kFsu;
  r.method = reach::SearchMethod::kCmaEs;
  r.seed = 12345678901234567890ull;
  r.engine_version = "0.2.0+x";
  r.tournaments = 4;
  r.tournaments_overridden = true;
  r.jobs = 2;
  r.status = RunStatus::kCancelled;
  r.epochs = 3;
  r.evaluations = 8;
  r.validation_fitness = 0.375;
  r.wall_time_s = 1.5;
  const auto dir = std::filesystem::temp_directory_path() / "evolve_files_test_run";
  std::filesystem::create_directories(dir);
  base::WriteFileAtomically(dir / "run.json", RunJson(r));
  const std::optional<RunRecord> back = ReadRunJson(dir / "run.json");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(RunJson(*back), RunJson(r));
  EXPECT_EQ(back->seed, r.seed);
  EXPECT_EQ(back->method, reach::SearchMethod::kCmaEs);
  EXPECT_EQ(back->status, RunStatus::kCancelled);
  EXPECT_NE(RunJson(r).find("\"status\": \"cancelled\""), std::string::npos);
  // A status other than the two names makes the record unusable (the study reruns the run).
  std::string other = RunJson(r);
  other.replace(other.find("\"cancelled\""), 11, "\"stopped\"");
  base::WriteFileAtomically(dir / "other.json", other);
  EXPECT_FALSE(ReadRunJson(dir / "other.json").has_value());
  EXPECT_FALSE(ReadRunJson(dir / "missing.json").has_value());
  std::ofstream(dir / "broken.json") << "{\"format\": \"regrasp.evolve-run/1\"}";
  EXPECT_FALSE(ReadRunJson(dir / "broken.json").has_value());
  std::filesystem::remove_all(dir);
}

StudyRow Row(const std::string& run, reach::Variant variant, std::uint64_t seed, double retest,
             reach::SearchMethod method = reach::SearchMethod::kMicrobial) {
  StudyRow r;
  r.run = run;
  r.experiment = run.substr(0, run.find('.'));
  r.variant = variant;
  r.method = method;
  r.seed = seed;
  r.tournaments = 10;
  r.evaluations = 20;
  r.validation_fitness = retest + 0.5;
  r.retest_targets = 7;
  r.retest_mean_per_target = retest + 0.25;
  r.retest_fitness = retest;
  r.experiment_sha256 = "h";
  r.engine_version = "v";
  return r;
}

// study.csv: one row per run with the documented columns.
TEST(EvolveFilesTest, StudyCsv) {
  const std::vector<StudyRow> rows = {Row("a", reach::Variant::kUcb, 3, 0.25)};
  EXPECT_EQ(StudyCsv(rows),
            "run,experiment,variant,arms,method,seed,tournaments,evaluations,validation_fitness,"
            "retest_targets,retest_mean_per_target,retest_fitness,experiment_sha256,"
            "engine_version\n"
            "a,a,ucb,2,microbial,3,10,20,0.75,7,0.5,0.25,h,v\n");
  const std::optional<StudyRow> back = ParseStudyRowJson(StudyRowJson(rows[0]));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(StudyCsv(std::vector<StudyRow>{*back}), StudyCsv(rows));
  EXPECT_FALSE(ParseStudyRowJson("{}").has_value());
  EXPECT_FALSE(ParseStudyRowJson("not json").has_value());
}

// The summary by hand: retest {0.2, 0.4, 0.6}: mean 0.4, s 0.2, t(0.975, 2) = 4.3027 -> half
// width 4.3027 * 0.2 / sqrt 3 = 0.49683, median 0.4; a group of one has empty interval cells.
TEST(EvolveFilesTest, StudySummaryByHand) {
  const std::vector<StudyRow> rows = {
      Row("a", reach::Variant::kUcu, 1, 0.2), Row("b", reach::Variant::kFsu, 1, 0.9),
      Row("a", reach::Variant::kUcu, 2, 0.6), Row("a", reach::Variant::kUcu, 3, 0.4)};
  const std::vector<std::string> lines = Lines(StudySummaryCsv(rows));
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0], "run,variant,arms,method,measure,n,mean,ci95_lo,ci95_hi,median");
  const std::vector<std::string> a_val = Cells(lines[1]);
  EXPECT_EQ(a_val[0], "a");
  EXPECT_EQ(a_val[4], "validation_fitness");
  EXPECT_NEAR(std::stod(a_val[6]), 0.9, 1e-12);
  const std::vector<std::string> a = Cells(lines[2]);
  EXPECT_EQ(a[4], "retest_fitness");
  EXPECT_EQ(a[5], "3");
  EXPECT_NEAR(std::stod(a[6]), 0.4, 1e-12);
  EXPECT_NEAR(std::stod(a[7]), 0.4 - 0.49683, 1e-4);
  EXPECT_NEAR(std::stod(a[8]), 0.4 + 0.49683, 1e-4);
  EXPECT_NEAR(std::stod(a[9]), 0.4, 1e-12);
  const std::vector<std::string> b = Cells(lines[4]);
  EXPECT_EQ(b[0], "b");
  EXPECT_EQ(b[5], "1");
  EXPECT_EQ(b[7], "");
  EXPECT_EQ(b[8], "");
  EXPECT_EQ(b[9], "0.9");
}

// The pairs compared: equal arm counts, and the same method or the same experiment.
TEST(EvolveFilesTest, StudyPairs) {
  using P = std::vector<std::pair<std::string, std::string>>;
  const std::vector<StudyRow> shipped = {
      Row("reach-ucu", reach::Variant::kUcu, 1, 0), Row("reach-fsu", reach::Variant::kFsu, 1, 0),
      Row("reach-ucb", reach::Variant::kUcb, 1, 0), Row("reach-fsb", reach::Variant::kFsb, 1, 0)};
  EXPECT_EQ(StudyPairs(shipped), (P{{"reach-ucu", "reach-fsu"}, {"reach-ucb", "reach-fsb"}}));
  const auto cma = reach::SearchMethod::kCmaEs;
  const std::vector<StudyRow> methods = {Row("u.microbial", reach::Variant::kUcu, 1, 0),
                                         Row("u.cma-es", reach::Variant::kUcu, 1, 0, cma),
                                         Row("f.microbial", reach::Variant::kFsu, 1, 0),
                                         Row("f.cma-es", reach::Variant::kFsu, 1, 0, cma)};
  EXPECT_EQ(StudyPairs(methods), (P{{"u.microbial", "u.cma-es"},
                                    {"u.microbial", "f.microbial"},
                                    {"u.cma-es", "f.cma-es"},
                                    {"f.microbial", "f.cma-es"}}));
}

// The rank test of a pair: a = {0.1, 0.2, 0.3} all below b = {0.4, 0.5}: U = 0, exact p = 2/10.
TEST(EvolveFilesTest, StudyTestsByHand) {
  const std::vector<StudyRow> rows = {
      Row("a", reach::Variant::kUcu, 1, 0.1), Row("a", reach::Variant::kUcu, 2, 0.2),
      Row("a", reach::Variant::kUcu, 3, 0.3), Row("b", reach::Variant::kFsu, 1, 0.4),
      Row("b", reach::Variant::kFsu, 2, 0.5)};
  const std::vector<std::string> lines = Lines(StudyTestsCsv(rows));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "a,b,measure,n_a,n_b,median_a,median_b,u,z,p_two_sided,exact");
  const std::vector<std::string> c = Cells(lines[1]);
  EXPECT_EQ(c[0], "a");
  EXPECT_EQ(c[1], "b");
  EXPECT_EQ(c[2], "retest_fitness");
  EXPECT_EQ(c[3], "3");
  EXPECT_EQ(c[4], "2");
  EXPECT_EQ(c[5], "0.2");
  EXPECT_EQ(c[6], "0.45");
  EXPECT_EQ(c[7], "0");
  EXPECT_NEAR(std::stod(c[9]), 0.2, 1e-15);
  EXPECT_EQ(c[10], "true");
}

}  // namespace
}  // namespace regrasp::formats
