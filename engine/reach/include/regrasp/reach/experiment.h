// The reaching experiment's definition (reach.md; the paper "On Reductions in Dynamic Degrees of
// Freedom", seed 001). These structs, with their defaults, are the schema of an experiment file
// (`format: regrasp.experiment/1`, read by formats/experiment_file.h; degrees there, radians here).
//
// Units: SI throughout (m, kg, s, N m). Frames: T is the torso frame = the world frame of the
// plane the arms move in (no gravity in it): origin at the torso centre, +x to the agent's right,
// +y to its front. Arm 0 is the right arm (shoulder at +x), arm 1 the left arm, its mirror image.
// Joint angles are measured per arm in its own mirrored sense: 0 is the neutral pose (the arm
// straight out to its side), positive turns the arm toward the front.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "regrasp/geometry/pose2.h"

namespace regrasp::reach {

/// The paper's four variants: Unconstrained or Forced Synergy, Uni-manual or Bi-manual.
enum class Variant { kUcu, kFsu, kUcb, kFsb };
/// "ucu", "fsu", "ucb", "fsb".
std::string_view VariantName(Variant variant);
/// The variant named by "ucu", "fsu", "ucb" or "fsb" (exact, lower case); nullopt otherwise.
std::optional<Variant> ParseVariant(std::string_view name);
/// 1 for ucu/fsu, 2 for ucb/fsb.
int ArmCount(Variant variant);
/// True for fsu/fsb: shoulder torque = K * elbow torque.
bool HasForcedSynergy(Variant variant);

/// A closed interval [lo, hi] of a decoded parameter.
struct Range {
  double lo = 0.0;
  double hi = 1.0;
};

/// The static torso (a box) the shoulders are attached to. Key `body`.
struct BodyDef {
  /// Shoulder joints at (+-shoulder_x_m, 0) in T; also the torso box's half width.
  double shoulder_x_m = 0.1;
  /// Half depth (along y) of the torso box.
  double half_depth_m = 0.1;
};

/// One arm: upper arm (capsule), lower arm (capsule), a square hand fixed to the lower arm's end.
/// Key `arm`. Defaults from the seed's code: capsules of radius 0.05 m around 0.8 m and 0.6 m
/// cores (joint-to-joint 0.9 m and 0.7 m with the caps), 0.5 kg each, a 0.1 m 0.2 kg hand.
struct ArmDef {
  double upper_length_m = 0.9;  // shoulder joint to elbow joint
  double lower_length_m = 0.7;  // elbow joint to wrist; the hand's centre is hand_size_m / 2 beyond
  double radius_m = 0.05;       // capsule radius of both segments
  double upper_mass_kg = 0.5;
  double lower_mass_kg = 0.5;
  double hand_size_m = 0.1;  // side of the square hand
  double hand_mass_kg = 0.2;
  /// Joint ranges from the neutral pose, radians (the paper: shoulder about 225 deg, elbow +-90).
  double shoulder_lower_rad = geometry::DegToRad(-90.0);
  double shoulder_upper_rad = geometry::DegToRad(135.0);
  double elbow_lower_rad = geometry::DegToRad(-90.0);
  double elbow_upper_rad = geometry::DegToRad(90.0);
  /// Every applied joint torque is clipped to [-max_torque_nm, max_torque_nm].
  double max_torque_nm = 10.0;
  /// Viscous damping at each joint: a torque -damping * (relative joint speed), N m s / rad.
  double joint_damping_nms_rad = 0.05;

  /// Shoulder joint to the hand's far edge along a straight arm: the arm's length in the paper.
  double Reach() const { return upper_length_m + lower_length_m + hand_size_m; }
};

/// The controller, one per arm. Key `controller`. Ranges are the paper's (reach.md), not the
/// seed code's (defect 4).
struct ControllerDef {
  /// Fully connected CTRNN size. Neurons 0,1 are the shoulder's antagonist motor pair, 2,3 the
  /// elbow's, so at least 4.
  int neurons = 8;
  /// Time constants, seconds; decoded exponentially: tau = lo * (hi / lo)^gene.
  Range tau_s{0.01, 4.0};
  /// Connection weights, decoded linearly.
  Range weight{-8.0, 8.0};
  /// Biases theta, decoded linearly.
  Range bias{-3.0, 3.0};
  /// Input gains (3 inputs x neurons), decoded linearly: an exponential map cannot cover a range
  /// that changes sign, so the paper's "exponentially scaled" input gains keep its range only.
  Range input_gain{-5.0, 5.0};
  /// Motor gain M of each joint: torque = M (m1 - m2), decoded linearly.
  Range motor_gain{0.1, 10.0};
  /// Forced-synergy gain K (fsu/fsb only): shoulder torque = K * elbow torque, decoded linearly.
  Range synergy{2.5, 3.0};
  /// Steps the network runs with zero input before each target's trial, to settle.
  int settle_steps = 50;
};

/// Which optimiser `evolve` runs. Key `search.method`.
enum class SearchMethod { kMicrobial, kCmaEs };
/// "microbial", "cma-es".
std::string_view SearchMethodName(SearchMethod method);
/// The method named by "microbial" or "cma-es" (exact, lower case); nullopt otherwise.
std::optional<SearchMethod> ParseSearchMethod(std::string_view name);

/// The search. Key `search`. Defaults from the seed's code (population 40, recombination 0.6,
/// mutation probability 0.5 with sd 0.01) with a budget large enough to conclude (defect 8).
struct SearchDef {
  SearchMethod method = SearchMethod::kMicrobial;
  int population = 40;
  /// Microbial GA: probability that the loser takes each gene from the winner.
  double recombination = 0.6;
  /// Microbial GA: probability that each of the loser's genes is creep-mutated ...
  double mutation_probability = 0.5;
  /// ... by a Gaussian of this standard deviation (genes are then clipped to [0, 1]).
  double mutation_sd = 0.01;
  /// Budget in tournaments (two evaluations each); CMA-ES gets the same number of evaluations.
  std::int64_t tournaments = 4000;
};

/// The trials of one evaluation. Key `trials`.
struct TrialsDef {
  /// Targets per evaluation.
  int targets = 5;
  /// Each target stays for T steps, T uniform in [min_steps, max_steps].
  int min_steps = 800;
  int max_steps = 1400;
  /// Physics and controller step, seconds.
  double dt_s = 0.01;
  /// A target appears at angle a (from +x of T) and distance d from the torso centre, a uniform
  /// in [angle_lo, angle_hi] (the front half) and d uniform in fraction * ArmDef::Reach().
  double target_angle_lo_rad = 0.0;
  double target_angle_hi_rad = geometry::kPi;
  Range target_distance_fraction{0.25, 0.75};
};

/// The fitness. Key `fitness`. Per target: (1/T) sum_t max(0, 1 - D_t / D_0), D_t the distance
/// from the hand's nearest surface to the target (averaged over the hands for two arms); overall:
/// mean over targets - std_penalty * (population) standard deviation over targets.
struct FitnessDef {
  double std_penalty = 0.2;
};

struct ExperimentDef {
  /// Plain name [A-Za-z0-9._-]+.
  std::string name = "reach-ucu";
  std::string description;
  Variant variant = Variant::kUcu;
  BodyDef body;
  ArmDef arm;
  ControllerDef controller;
  SearchDef search;
  TrialsDef trials;
  FitnessDef fitness;
  /// The run's seed (`evolve --seed` overrides it); every output records the seed used.
  std::uint64_t seed = 1;
};

}  // namespace regrasp::reach
