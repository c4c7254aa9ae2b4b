// Tests for regrasp/formats/experiment_file.h: experiment files (`regrasp.experiment/1`) and study
// files (`regrasp.study/1`).
//
// Error tests parse a mutated copy of kFull (line numbers below are that text's) and check the
// exact "<file>:<line>:<column>: <key.path>: " prefix, then the rest by pattern.
#include "regrasp/formats/experiment_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <string_view>

#include "regrasp/base/check.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::formats {
namespace {

using geometry::DegToRad;

// Every key, each value different from its default so that a key read into the wrong field
// shows. Lines: 1 format, 2 name, 3 description, 4 variant, 5 seed, 6 body, 9 arm,
// 10 upper_length_m ... 17 shoulder_limits_deg, 18 elbow_limits_deg, 19 max_torque_nm,
// 20 joint_damping, 21 controller, 22 neurons, 23 tau_s ... 29 settle_steps, 30 search,
// 31 method ... 36 tournaments, 37 trials, 38 targets, 39 min_steps, 40 max_steps, 41 dt_s,
// 42 target_angle_deg, 43 target_distance_fraction, 44 fitness, 45 std_penalty.
constexpr std::string_view kFull = R"(format: regrasp.experiment/1
name: reach-test
description: every key given
variant: fsb
seed: 18446744073709551615
body:
  shoulder_x_m: 0.15
  half_depth_m: 0.12
arm:
  upper_length_m: 0.8
  lower_length_m: 0.6
  radius_m: 0.04
  upper_mass_kg: 0.7
  lower_mass_kg: 0.6
  hand_size_m: 0.12
  hand_mass_kg: 0.3
  shoulder_limits_deg: [-80, 120]
  elbow_limits_deg: [-85, 95]
  max_torque_nm: 7.5
  joint_damping_nms_rad: 0.02
controller:
  neurons: 6
  tau_s: [0.02, 3]
  weight: [-6, 7]
  bias: [-2, 2.5]
  input_gain: [-4, 4.5]
  motor_gain: [0.2, 9]
  synergy: [2.4, 3.1]
  settle_steps: 40
search:
  method: cma-es
  population: 20
  recombination: 0.7
  mutation_probability: 0.4
  mutation_sd: 0.02
  tournaments: 123
trials:
  targets: 3
  min_steps: 100
  max_steps: 200
  dt_s: 0.005
  target_angle_deg: [10, 170]
  target_distance_fraction: [0.3, 0.7]
fitness:
  std_penalty: 0.3
)";

constexpr std::string_view kMinimal = "format: regrasp.experiment/1\nname: m\nvariant: ucu\n";

std::string Replace(std::string text, std::string_view from, std::string_view to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test bug: '" << from << "' not in the text";
    return text;
  }
  text.replace(at, from.size(), to);
  return text;
}

// The InputError message of parsing `text` as "t.yaml" (empty when it parses).
std::string ErrorOf(std::string_view text) {
  try {
    (void)ParseExperiment(text, "t.yaml");
  } catch (const base::InputError& e) {
    return e.what();
  }
  return "";
}

// Parses kFull with `from` replaced by `to` and expects the error to start with `prefix` and
// match `pattern`.
void ExpectError(std::string_view from, std::string_view to, std::string_view prefix,
                 std::string_view pattern) {
  const std::string message = ErrorOf(Replace(std::string(kFull), from, to));
  EXPECT_EQ(message.substr(0, prefix.size()), prefix) << message;
  EXPECT_TRUE(std::regex_search(message, std::regex(std::string(pattern)))) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// Every key of kFull lands in its own field, degrees converted to radians.
TEST(ExperimentFileTest, ReadsEveryKey) {
  const reach::ExperimentDef d = ParseExperiment(kFull, "t.yaml");
  EXPECT_EQ(d.name, "reach-test");
  EXPECT_EQ(d.description, "every key given");
  EXPECT_EQ(d.variant, reach::Variant::kFsb);
  EXPECT_EQ(d.seed, 18446744073709551615ull);
  EXPECT_EQ(d.body.shoulder_x_m, 0.15);
  EXPECT_EQ(d.body.half_depth_m, 0.12);
  EXPECT_EQ(d.arm.upper_length_m, 0.8);
  EXPECT_EQ(d.arm.lower_length_m, 0.6);
  EXPECT_EQ(d.arm.radius_m, 0.04);
  EXPECT_EQ(d.arm.upper_mass_kg, 0.7);
  EXPECT_EQ(d.arm.lower_mass_kg, 0.6);
  EXPECT_EQ(d.arm.hand_size_m, 0.12);
  EXPECT_EQ(d.arm.hand_mass_kg, 0.3);
  EXPECT_DOUBLE_EQ(d.arm.shoulder_lower_rad, DegToRad(-80));
  EXPECT_DOUBLE_EQ(d.arm.shoulder_upper_rad, DegToRad(120));
  EXPECT_DOUBLE_EQ(d.arm.elbow_lower_rad, DegToRad(-85));
  EXPECT_DOUBLE_EQ(d.arm.elbow_upper_rad, DegToRad(95));
  EXPECT_EQ(d.arm.max_torque_nm, 7.5);
  EXPECT_EQ(d.arm.joint_damping_nms_rad, 0.02);
  EXPECT_EQ(d.controller.neurons, 6);
  EXPECT_EQ(d.controller.tau_s.lo, 0.02);
  EXPECT_EQ(d.controller.tau_s.hi, 3);
  EXPECT_EQ(d.controller.weight.lo, -6);
  EXPECT_EQ(d.controller.weight.hi, 7);
  EXPECT_EQ(d.controller.bias.lo, -2);
  EXPECT_EQ(d.controller.bias.hi, 2.5);
  EXPECT_EQ(d.controller.input_gain.lo, -4);
  EXPECT_EQ(d.controller.input_gain.hi, 4.5);
  EXPECT_EQ(d.controller.motor_gain.lo, 0.2);
  EXPECT_EQ(d.controller.motor_gain.hi, 9);
  EXPECT_EQ(d.controller.synergy.lo, 2.4);
  EXPECT_EQ(d.controller.synergy.hi, 3.1);
  EXPECT_EQ(d.controller.settle_steps, 40);
  EXPECT_EQ(d.search.method, reach::SearchMethod::kCmaEs);
  EXPECT_EQ(d.search.population, 20);
  EXPECT_EQ(d.search.recombination, 0.7);
  EXPECT_EQ(d.search.mutation_probability, 0.4);
  EXPECT_EQ(d.search.mutation_sd, 0.02);
  EXPECT_EQ(d.search.tournaments, 123);
  EXPECT_EQ(d.trials.targets, 3);
  EXPECT_EQ(d.trials.min_steps, 100);
  EXPECT_EQ(d.trials.max_steps, 200);
  EXPECT_EQ(d.trials.dt_s, 0.005);
  EXPECT_DOUBLE_EQ(d.trials.target_angle_lo_rad, DegToRad(10));
  EXPECT_DOUBLE_EQ(d.trials.target_angle_hi_rad, DegToRad(170));
  EXPECT_EQ(d.trials.target_distance_fraction.lo, 0.3);
  EXPECT_EQ(d.trials.target_distance_fraction.hi, 0.7);
  EXPECT_EQ(d.fitness.std_penalty, 0.3);
}

// A file of the three required keys gets experiment.h's defaults for the rest.
TEST(ExperimentFileTest, MinimalFileGetsDefaults) {
  const reach::ExperimentDef d = ParseExperiment(kMinimal, "m.yaml");
  const reach::ExperimentDef defaults;
  EXPECT_EQ(d.name, "m");
  EXPECT_EQ(d.variant, reach::Variant::kUcu);
  EXPECT_EQ(d.seed, defaults.seed);
  EXPECT_EQ(d.arm.upper_length_m, defaults.arm.upper_length_m);
  EXPECT_EQ(d.arm.shoulder_upper_rad, defaults.arm.shoulder_upper_rad);
  EXPECT_EQ(d.controller.neurons, defaults.controller.neurons);
  EXPECT_EQ(d.controller.tau_s.lo, defaults.controller.tau_s.lo);
  EXPECT_EQ(d.search.tournaments, defaults.search.tournaments);
  EXPECT_EQ(d.trials.max_steps, defaults.trials.max_steps);
  EXPECT_EQ(d.trials.target_angle_hi_rad, defaults.trials.target_angle_hi_rad);
  EXPECT_EQ(d.fitness.std_penalty, defaults.fitness.std_penalty);
}

// The shipped experiments and the study parse (they are the documented examples).
TEST(ExperimentFileTest, ShippedFilesParse) {
  const std::filesystem::path scenes = std::filesystem::path(REGRASP_SOURCE_DIR) / "scenes";
  struct Shipped {
    const char* file;
    reach::Variant variant;
  };
  for (const Shipped& s : {Shipped{"reach-ucu.yaml", reach::Variant::kUcu},
                           Shipped{"reach-fsu.yaml", reach::Variant::kFsu},
                           Shipped{"reach-ucb.yaml", reach::Variant::kUcb},
                           Shipped{"reach-fsb.yaml", reach::Variant::kFsb}}) {
    const reach::ExperimentDef d = LoadExperimentFile(scenes / s.file);
    EXPECT_EQ(d.variant, s.variant) << s.file;
    EXPECT_EQ(d.name + ".yaml", s.file);
  }
  const StudyDef study = LoadStudyFile(scenes / "reach-study.yaml");
  ASSERT_EQ(study.experiments.size(), 4u);
  EXPECT_EQ(study.experiments[0], (scenes / "reach-ucu.yaml").lexically_normal());
}

// Unknown keys suggest the closest known key, or list the keys.
TEST(ExperimentFileTest, UnknownKeys) {
  ExpectError("  max_torque_nm: 7.5", "  max_torque_n: 7.5", "t.yaml:19:3: arm.max_torque_n: ",
              "unknown key 'max_torque_n' \\(did you mean 'max_torque_nm'\\?\\)");
  ExpectError("fitness:\n", "fitnes:\n", "t.yaml:44:1: fitnes: ", "did you mean 'fitness'");
  ExpectError("  std_penalty: 0.3", "  zzz: 0.3",
              "t.yaml:45:3: fitness.zzz: ", "unknown key 'zzz' \\(expected one of: std_penalty\\)");
}

// A key given twice names both places.
TEST(ExperimentFileTest, DuplicateKeys) {
  ExpectError("  dt_s: 0.005\n", "  dt_s: 0.005\n  dt_s: 0.01\n", "t.yaml:42:3: trials.dt_s: ",
              "duplicate key 'dt_s' \\(first given at line 41, column 3\\)");
}

// Missing required keys and wrong types.
TEST(ExperimentFileTest, MissingAndWrongTypes) {
  ExpectError("variant: fsb\n", "", "t.yaml:1:1: variant: ", "missing required key 'variant'");
  ExpectError("variant: fsb", "variant: fsbb",
              "t.yaml:4:10: variant: ", "unknown value 'fsbb' \\(did you mean 'fsb'\\?\\)");
  ExpectError("variant: fsb", "variant: both",
              "t.yaml:4:10: variant: ", "expected one of: ucu, fsu, ucb, fsb");
  ExpectError("  neurons: 6", "  neurons: \"6\"",
              "t.yaml:22:12: controller.neurons: ", "write numbers without quotes");
  ExpectError("  neurons: 6", "  neurons: six",
              "t.yaml:22:12: controller.neurons: ", "expected a number, got 'six'");
  ExpectError("  neurons: 6", "  neurons: 6.5",
              "t.yaml:22:12: controller.neurons: ", "must be an integer, got 6.5");
  ExpectError("body:\n  shoulder_x_m: 0.15\n  half_depth_m: 0.12\n", "body: 3\n",
              "t.yaml:6:7: body: ", "expected a mapping");
  ExpectError("  tau_s: [0.02, 3]", "  tau_s: 0.02", "t.yaml:23:10: controller.tau_s: ",
              "expected \\[lo, hi\\] \\(a list of 2 numbers\\), got '0.02'");
  ExpectError("  tau_s: [0.02, 3]", "  tau_s: [0.02, 3, 4]",
              "t.yaml:23:10: controller.tau_s: ", "got a list of 3 items");
  ExpectError("seed: 18446744073709551615", "seed: 18446744073709551616",
              "t.yaml:5:7: seed: ", "must be an integer in \\[0, 18446744073709551615\\]");
  ExpectError("seed: 18446744073709551615", "seed: -1",
              "t.yaml:5:7: seed: ", "expected a non-negative integer");
  ExpectError("name: reach-test", "name: a/b", "t.yaml:2:7: name: ", "not a plain name: 'a/b'");
}

// Non-finite and absurd numbers are refused with the value.
TEST(ExperimentFileTest, NonFiniteAndHuge) {
  ExpectError("  dt_s: 0.005", "  dt_s: .nan",
              "t.yaml:41:9: trials.dt_s: ", "must be a finite number, got .nan");
  ExpectError("  weight: [-6, 7]", "  weight: [-6, .inf]",
              "t.yaml:24:16: controller.weight[1]: ", "must be a finite number, got .inf");
  ExpectError("  weight: [-6, 7]", "  weight: [-6, 1e999]",
              "t.yaml:24:16: controller.weight[1]: ", "does not even fit a double");
  ExpectError("  weight: [-6, 7]", "  weight: [-6, 1e6]",
              "t.yaml:24:16: controller.weight[1]: ", "must be in \\[-1000, 1000\\], got 1e6");
  ExpectError("  tournaments: 123", "  tournaments: 1e12", "t.yaml:36:16: search.tournaments: ",
              "must be an integer in \\[1, 1000000000\\], got 1e12");
  ExpectError("  max_steps: 200", "  max_steps: 10000000",
              "t.yaml:40:14: trials.max_steps: ", "\\[1, 1000000\\]");
  ExpectError("  upper_length_m: 0.8", "  upper_length_m: 100",
              "t.yaml:10:19: arm.upper_length_m: ", "must be <= 10, got 100");
}

// Reversed ranges, for [lo, hi] lists and for min_steps/max_steps.
TEST(ExperimentFileTest, ReversedRanges) {
  ExpectError("  bias: [-2, 2.5]", "  bias: [2.5, -2]",
              "t.yaml:25:9: controller.bias: ", "reversed range: lo 2.5 must be <= hi -2");
  ExpectError("  elbow_limits_deg: [-85, 95]", "  elbow_limits_deg: [10, 10]",
              "t.yaml:18:21: arm.elbow_limits_deg: ", "reversed range: lo 10 must be < hi 10");
  ExpectError("  min_steps: 100", "  min_steps: 300", "t.yaml:39:14: trials.min_steps: ",
              "reversed range: min_steps 300 must be <= max_steps 200");
  // Against a default: min_steps 1500 > the default max_steps 1400.
  const std::string text = std::string(kMinimal) + "trials: {min_steps: 1500}\n";
  EXPECT_NE(ErrorOf(text).find("t.yaml:4:21: trials.min_steps: reversed range: min_steps 1500 "
                               "must be <= max_steps 1400 (the default)"),
            std::string::npos)
      << ErrorOf(text);
}

// Values outside their domains: neurons, population, probabilities, steps, dt, limits, fraction.
TEST(ExperimentFileTest, OutOfDomain) {
  ExpectError("  neurons: 6", "  neurons: 3",
              "t.yaml:22:12: controller.neurons: ", "\\[4, 64\\], got 3");
  ExpectError("  neurons: 6", "  neurons: 65",
              "t.yaml:22:12: controller.neurons: ", "\\[4, 64\\], got 65");
  ExpectError("  population: 20", "  population: 21",
              "t.yaml:32:15: search.population: ", "must be even .*got 21");
  ExpectError("  population: 20", "  population: 0",
              "t.yaml:32:15: search.population: ", "\\[2, 10000\\], got 0");
  ExpectError("  recombination: 0.7", "  recombination: 1.5",
              "t.yaml:33:18: search.recombination: ", "must be in \\[0, 1\\], got 1.5");
  ExpectError("  mutation_probability: 0.4", "  mutation_probability: -0.1",
              "t.yaml:34:25: search.mutation_probability: ", "must be in \\[0, 1\\], got -0.1");
  ExpectError("  min_steps: 100", "  min_steps: 0",
              "t.yaml:39:14: trials.min_steps: ", "\\[1, 1000000\\], got 0");
  ExpectError("  dt_s: 0.005", "  dt_s: 0", "t.yaml:41:9: trials.dt_s: ", "must be > 0, got 0");
  ExpectError("  tau_s: [0.02, 3]", "  tau_s: [0, 3]",
              "t.yaml:23:11: controller.tau_s[0]: ", "must be > 0 .*got 0");
  ExpectError("  motor_gain: [0.2, 9]", "  motor_gain: [-1, 9]",
              "t.yaml:27:16: controller.motor_gain[0]: ", "must be >= 0 .*got -1");
  ExpectError("  shoulder_limits_deg: [-80, 120]", "  shoulder_limits_deg: [10, 120]",
              "t.yaml:17:24: arm.shoulder_limits_deg: ", "must contain 0 .*got \\[10, 120\\]");
  ExpectError("  shoulder_limits_deg: [-80, 120]", "  shoulder_limits_deg: [-80, 200]",
              "t.yaml:17:30: arm.shoulder_limits_deg[1]: ", "\\[-180, 180\\] degrees, got 200");
  ExpectError("  target_distance_fraction: [0.3, 0.7]", "  target_distance_fraction: [0.3, 1.2]",
              "t.yaml:43:35: trials.target_distance_fraction[1]: ", "must be in \\[0, 1\\]");
  ExpectError("  radius_m: 0.04", "  radius_m: 0.4",
              "t.yaml:12:13: arm.radius_m: ", "upper_length_m 0.8 must exceed twice radius_m 0.4");
  ExpectError("  max_torque_nm: 7.5", "  max_torque_nm: 0",
              "t.yaml:19:18: arm.max_torque_nm: ", "must be > 0");
  ExpectError("  std_penalty: 0.3", "  std_penalty: -1",
              "t.yaml:45:16: fitness.std_penalty: ", "must be in \\[0, 10\\]");
  ExpectError("  method: cma-es", "  method: cmaes",
              "t.yaml:31:11: search.method: ", "did you mean 'cma-es'");
}

// Not an experiment: other YAML, another format version, empty, several documents, binary.
TEST(ExperimentFileTest, NotAnExperiment) {
  EXPECT_EQ(ErrorOf("format: regrasp.scene/1\nname: x\n"),
            "t.yaml:1:9: format: not a regrasp experiment: expected 'regrasp.experiment/1', got "
            "'regrasp.scene/1'");
  EXPECT_NE(ErrorOf("format: regrasp.experiment/2\n").find("unsupported experiment format version"),
            std::string::npos);
  EXPECT_NE(ErrorOf("name: x\n").find("missing required key 'format'"), std::string::npos);
  EXPECT_NE(ErrorOf("# nothing\n").find("t.yaml: empty experiment file"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "---\nname: y\n").find("found 2"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string("format: \x01\n")).find("not a text file: control byte 0x01"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[1, 2").find("t.yaml:"), std::string::npos);
  EXPECT_NE(ErrorOf("- 1\n- 2\n").find("not a regrasp experiment"), std::string::npos);
}

// Files: missing, a directory, and a good file read from disk.
TEST(ExperimentFileTest, Files) {
  const auto dir = std::filesystem::temp_directory_path() / "experiment_file_test";
  std::filesystem::create_directories(dir);
  try {
    (void)LoadExperimentFile(dir / "missing.yaml");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "missing.yaml").string() + ": cannot read experiment file: no such file");
  }
  EXPECT_THROW((void)LoadExperimentFile(dir), base::InputError);
  std::ofstream(dir / "ok.yaml") << kMinimal;
  EXPECT_EQ(LoadExperimentFile(dir / "ok.yaml").name, "m");
  std::filesystem::remove_all(dir);
}

constexpr std::string_view kStudy = R"(format: regrasp.study/1
name: s
experiments: [a.yaml, sub/b.yaml, /abs/c.yaml]
seeds: {count: 3, first: 7}
tournaments: 50
methods: [microbial, cma-es]
retest_targets: 10
)";

std::string StudyErrorOf(std::string_view text) {
  try {
    (void)ParseStudy(text, "s.yaml", "/base");
  } catch (const base::InputError& e) {
    return e.what();
  }
  return "";
}

// Every study key is read; relative experiment paths resolve against the study's directory.
TEST(StudyFileTest, ReadsEveryKey) {
  const StudyDef s = ParseStudy(kStudy, "s.yaml", "/base");
  EXPECT_EQ(s.name, "s");
  ASSERT_EQ(s.experiments.size(), 3u);
  EXPECT_EQ(s.experiments[0], std::filesystem::path("/base/a.yaml"));
  EXPECT_EQ(s.experiments[1], std::filesystem::path("/base/sub/b.yaml"));
  EXPECT_EQ(s.experiments[2], std::filesystem::path("/abs/c.yaml"));
  EXPECT_EQ(s.seed_count, 3);
  EXPECT_EQ(s.first_seed, 7u);
  EXPECT_EQ(s.tournaments, 50);
  ASSERT_EQ(s.methods.size(), 2u);
  EXPECT_EQ(s.methods[1], reach::SearchMethod::kCmaEs);
  EXPECT_EQ(s.retest_targets, 10);
  const StudyDef d =
      ParseStudy("format: regrasp.study/1\nname: d\nexperiments: [x.yaml]\n", "s", "/b");
  EXPECT_EQ(d.seed_count, 20);
  EXPECT_EQ(d.first_seed, 1u);
  EXPECT_FALSE(d.tournaments.has_value());
  EXPECT_TRUE(d.methods.empty());
}

// Study errors: duplicates, empty lists, bad counts, unknown methods, wrong format.
TEST(StudyFileTest, Errors) {
  auto with = [](std::string_view from, std::string_view to) {
    return StudyErrorOf(Replace(std::string(kStudy), from, to));
  };
  EXPECT_EQ(with("sub/b.yaml", "./a.yaml"),
            "s.yaml:3:23: experiments[1]: the experiment file './a.yaml' is listed twice");
  EXPECT_EQ(with("[a.yaml, sub/b.yaml, /abs/c.yaml]", "[]"),
            "s.yaml:3:14: experiments: a study needs at least one experiment, got an empty list");
  EXPECT_EQ(with("count: 3", "count: 0"),
            "s.yaml:4:16: seeds.count: must be an integer in [1, 1000], got 0");
  EXPECT_EQ(with("[microbial, cma-es]", "[microbial, microbial]"),
            "s.yaml:6:22: methods[1]: the method 'microbial' is listed twice");
  EXPECT_EQ(with("[microbial, cma-es]", "[ga]"),
            "s.yaml:6:11: methods[0]: unknown value 'ga' (expected one of: microbial, cma-es)");
  EXPECT_EQ(with("first: 7", "first: 18446744073709551614"),
            "s.yaml:4:26: seeds.first: first + count - 1 must fit 64 bits, got first "
            "18446744073709551614");
  EXPECT_EQ(StudyErrorOf("format: regrasp.experiment/1\n"),
            "s.yaml:1:9: format: not a regrasp study: expected 'regrasp.study/1', got "
            "'regrasp.experiment/1'");
  EXPECT_NE(with("name: s\n", "").find("missing required key 'name'"), std::string::npos);
}

}  // namespace
}  // namespace regrasp::formats
