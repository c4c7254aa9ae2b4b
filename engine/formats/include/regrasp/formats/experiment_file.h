// Reading experiment files (`format: regrasp.experiment/1`, docs/experiment-format.md) into
// reach::ExperimentDef, and study files (`format: regrasp.study/1`) into StudyDef.
//
// An experiment file is the YAML form of reach::ExperimentDef (experiment.h): the same sections
// and keys in snake_case, SI units, angles in degrees with keys ending in `_deg` (radians in the
// struct), every [lo, hi] range a list of two numbers:
//
//   format: regrasp.experiment/1
//   name: reach-ucu                  # required, [A-Za-z0-9._-]+
//   variant: ucu                     # required: ucu | fsu | ucb | fsb
//   description: ...                 # the rest optional, defaults of experiment.h
//   seed: 1
//   body:       {shoulder_x_m, half_depth_m}
//   arm:        {upper_length_m, lower_length_m, radius_m, upper_mass_kg, lower_mass_kg,
//                hand_size_m, hand_mass_kg, shoulder_limits_deg: [lo, hi],
//                elbow_limits_deg: [lo, hi], max_torque_nm, joint_damping_nms_rad}
//   controller: {neurons, tau_s: [lo, hi], weight: [lo, hi], bias: [lo, hi],
//                input_gain: [lo, hi], motor_gain: [lo, hi], synergy: [lo, hi], settle_steps}
//   search:     {method: microbial | cma-es, population, recombination, mutation_probability,
//                mutation_sd, tournaments}
//   trials:     {targets, min_steps, max_steps, dt_s, target_angle_deg: [lo, hi],
//                target_distance_fraction: [lo, hi]}
//   fitness:    {std_penalty}
//
// Validation is that of scene files (scene_file.h): every problem is one InputError line
//   "<file>:<line>:<column>: <key.path>: <what is wrong>"
// naming the value; unknown keys (with a "did you mean"), duplicate keys, wrong types, non-finite
// or absurdly large numbers, reversed ranges and values outside the domains below are errors.
// The bounds keep every run finite and every model buildable; they are far beyond what the
// experiment needs (a user who makes a run huge gets it, within these).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/reach/experiment.h"

namespace regrasp::formats {

/// Domains of experiment-file values (all inclusive).
struct ExperimentLimits {
  static constexpr double kMaxLengthM = 10.0;       // every length, m, > 0
  static constexpr double kMaxMassKg = 1000.0;      // every mass, kg, > 0
  static constexpr double kMaxJointDeg = 180.0;     // |joint limit|, deg; lo <= 0 <= hi, lo < hi
  static constexpr double kMaxTorqueNm = 1e4;       // max_torque_nm, > 0
  static constexpr double kMaxDampingNmsRad = 1e3;  // joint_damping_nms_rad, >= 0
  static constexpr int kMinNeurons = 4;             // two antagonist pairs
  static constexpr int kMaxNeurons = 64;
  static constexpr double kMaxTauS = 1e3;  // tau range in (0, 1e3]
  static constexpr double kMaxGain = 1e3;  // |weight|, |bias|, |gains|, |synergy|
  static constexpr int kMaxSettleSteps = 100000;
  static constexpr int kMaxPopulation = 10000;  // even, >= 2
  static constexpr std::int64_t kMaxTournaments = 1000000000;
  static constexpr int kMaxTargets = 1000;
  static constexpr int kMaxSteps = 1000000;       // per target, >= 1
  static constexpr double kMaxDtS = 1.0;          // dt_s in (0, 1]
  static constexpr double kMaxAngleDeg = 360.0;   // |target angle|
  static constexpr double kMaxStdPenalty = 10.0;  // std_penalty in [0, 10]
};

/// Reads and validates an experiment file (at most 1 MiB). Throws InputError.
reach::ExperimentDef LoadExperimentFile(const std::filesystem::path& path);

/// Parses and validates experiment YAML text; `source_name` stands for the file in messages.
///
/// Beyond types and ranges, the checks across keys: the capsule radius below half of each
/// segment's length (a capsule needs a core), 0 (the neutral pose) inside both joint ranges,
/// population even, min_steps <= max_steps, the tau range positive, the motor gain range
/// non-negative, target_distance_fraction within [0, 1] (of ArmDef::Reach()).
reach::ExperimentDef ParseExperiment(std::string_view yaml_text, std::string_view source_name);

/// A study (`regrasp evolve-study`): every experiment run from `seeds` consecutive seeds.
///
///   format: regrasp.study/1
///   name: reach-study                  # required, plain name
///   description: ...                   # optional
///   experiments: [reach-ucu.yaml, ...] # required, 1..64 files, relative to the study file
///   seeds: {count: 20, first: 1}       # optional: count in [1, 1000] (20), first seed (1)
///   tournaments: 4000                  # optional: overrides every experiment's budget
///   methods: [microbial, cma-es]       # optional: run every experiment with each method
///   retest_targets: 100                # optional: fresh targets of the final re-test (100)
///
/// The experiments are only named here; they are read (and validated) by the caller.
struct StudyDef {
  std::string name;
  std::string description;
  /// Resolved against the study file's directory (absolute paths stay as given), in file order;
  /// the same file twice is an error.
  std::vector<std::filesystem::path> experiments;
  int seed_count = 20;
  std::uint64_t first_seed = 1;
  std::optional<std::int64_t> tournaments;
  /// Empty: each experiment's own search.method.
  std::vector<reach::SearchMethod> methods;
  int retest_targets = 100;
};

/// Reads and validates a study file. Throws InputError (same message style).
StudyDef LoadStudyFile(const std::filesystem::path& path);

/// Parses study YAML text; relative experiment paths are resolved against `base_dir`.
StudyDef ParseStudy(std::string_view yaml_text, std::string_view source_name,
                    const std::filesystem::path& base_dir);

}  // namespace regrasp::formats
