// Trials and fitness of the reaching experiment (reach.md "Model", defects 1, 5, 7; the paper §2).
//
// Targets. A target is a point of T at angle a from +x of T and distance d from the torso centre,
// a uniform in [target_angle_lo_rad, target_angle_hi_rad] and d uniform in
// target_distance_fraction x ArmDef::Reach(): p_T = d (cos a, sin a), computed directly, so it is
// where the paper says (the seed's rotation helper was wrong, defect 1). It stays for T steps,
// T uniform in {min_steps, ..., max_steps}. Draw order per target: a, d, T.
//
// One target's trial (Evaluate). The world is reset (neutral pose, at rest), each arm's CTRNN is
// reset (y = 0) and run settle_steps steps of dt_s with zero input; then for t = 1..T:
//   1. each arm's inputs are computed from the current state (ControllerInputs);
//   2. each CTRNN steps dt_s with them;
//   3. the torques are computed from the new outputs (ArmTorques) and
//   4. the world steps dt_s with them (every step: defect 7 updated them every fifth step);
//   5. D_t^h, the distance from hand h's nearest surface to the target, is measured.
// D_0^h is measured after the reset, before step 1.
//
// Fitness (FitnessDef). Per target:
//   F = (1/T) sum_{t=1..T} (1/H) sum_h max(0, 1 - D_t^h / D_0^h)       (H hands)
// in [0, 1]; overall: mean over targets - std_penalty x the population standard deviation over
// targets (sqrt of the mean squared deviation, a standard deviation, not a variance: defect 5).
#pragma once

#include <array>
#include <functional>
#include <span>
#include <vector>

#include "regrasp/base/random.h"
#include "regrasp/geometry/vec2.h"
#include "regrasp/reach/arm_world.h"
#include "regrasp/reach/ctrnn.h"
#include "regrasp/reach/experiment.h"
#include "regrasp/reach/genotype.h"

namespace regrasp::reach {

/// A target point and how long it stays.
struct Target {
  geometry::Vec2 p_T;  // in T, m
  int steps = 0;       // T, steps of trials.dt_s
};

/// count (>= 0) targets drawn from rng as TrialsDef says (header comment: angle, distance from the
/// torso centre, steps), in T.
std::vector<Target> SampleTargets(const ExperimentDef& def, base::Rng& rng, int count);

/// The three inputs of arm `arm`'s controller: target - hand (x, y, in the arm's mirrored frame,
/// i.e. x negated for arm 1), m, and the target's angle seen from that arm's shoulder (mirrored:
/// atan2(y, +-x) of target - shoulder, 0 straight out to the arm's side, positive to the front),
/// rad.
std::array<double, 3> ControllerInputs(const ExperimentDef& def, const ArmState& s, int arm,
                                       geometry::Vec2 p_T);

/// {shoulder, elbow} torque of one arm from its CTRNN's current outputs o_i, mirrored sense, N m:
/// shoulder M_s (o_0 - o_1), elbow M_e (o_2 - o_3), each clipped to +-max_torque_nm. With a forced
/// synergy: elbow M_e (o_2 - o_3), shoulder K x elbow, both then scaled by one common factor
/// <= 1 so that neither exceeds max_torque_nm (the ratio K is kept exactly).
std::array<double, 2> ArmTorques(const ExperimentDef& def, const ArmController& controller,
                                 const Ctrnn& ctrnn);

/// max(0, 1 - distance_m / initial_distance_m); 1 when initial_distance_m is 0.
double ProgressTerm(double distance_m, double initial_distance_m);

/// One target's fitness F (header comment) from distance_m[t * H + h] = D_t^h (t = 0..T-1 standing
/// for steps 1..T) and initial_distance_m[h] = D_0^h, H = initial_distance_m.size() >= 1.
/// Size a non-zero multiple of H (REGRASP_DEMAND).
double TargetFitness(std::span<const double> distance_m,
                     std::span<const double> initial_distance_m);

/// Population standard deviation sqrt((1/n) sum (x - mean)^2); 0 for n <= 1.
double PopulationStd(std::span<const double> x);

/// mean(per_target) - std_penalty x PopulationStd(per_target). per_target non-empty.
double CombineFitness(const FitnessDef& def, std::span<const double> per_target);

/// One step of a trial, for best_eval.csv and the plots.
struct StepRecord {
  int target = 0;                    // index into the targets
  int step = 0;                      // 1..T
  geometry::Vec2 p_T;                // target, in T
  std::vector<geometry::Vec2> p_TH;  // per hand, its centre in T after the step
  std::vector<double> distance_m;    // per hand, nearest surface to target, after the step
  std::vector<double> torque_nm;     // per arm shoulder, elbow (after clipping), this step
  std::vector<double> joint_rad;     // per arm shoulder, elbow, after the step
  std::vector<double> inputs;        // per arm its 3 inputs, this step
  std::vector<double> outputs;       // per arm its N neuron outputs, after the CTRNN step
};

/// The result of one evaluation.
struct Evaluation {
  double fitness = 0;              // CombineFitness over per_target
  std::vector<double> per_target;  // F of each target, in order
  /// Per target, the nearer hand's distance D_T to it at the trial's last step, m.
  std::vector<double> final_distance_m;
};

/// Runs every target's trial (header comment: reset arms, settle the CTRNNs settle_steps with zero
/// input, then target.steps steps) and returns the paper's fitness (FitnessDef). `record`, if
/// given, is called on every step. The agent must have ArmCount(def.variant) arms and targets must
/// be non-empty with steps >= 1 (REGRASP_DEMAND). Deterministic: the result depends only on the
/// arguments, not on the world's previous use.
Evaluation Evaluate(const ExperimentDef& def, const Agent& agent, std::span<const Target> targets,
                    ArmWorld& world, const std::function<void(const StepRecord&)>& record = {});

}  // namespace regrasp::reach
