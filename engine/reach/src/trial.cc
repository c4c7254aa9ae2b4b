#include "regrasp/reach/trial.h"

#include <algorithm>
#include <cmath>

#include "regrasp/base/check.h"

namespace regrasp::reach {

using geometry::Vec2;

std::vector<Target> SampleTargets(const ExperimentDef& def, base::Rng& rng, int count) {
  REGRASP_DEMAND(count >= 0);
  const TrialsDef& t = def.trials;
  REGRASP_DEMAND(t.min_steps >= 1 && t.min_steps <= t.max_steps);
  const double reach_m = def.arm.Reach();
  std::vector<Target> targets;
  targets.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double angle = rng.Uniform(t.target_angle_lo_rad, t.target_angle_hi_rad);
    const double d =
        reach_m * rng.Uniform(t.target_distance_fraction.lo, t.target_distance_fraction.hi);
    const int span = t.max_steps - t.min_steps + 1;
    const int steps =
        t.min_steps + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(span)));
    targets.push_back({Vec2(std::cos(angle), std::sin(angle)) * d, steps});
  }
  return targets;
}

std::array<double, 3> ControllerInputs(const ExperimentDef& def, const ArmState& s, int arm,
                                       Vec2 p_T) {
  REGRASP_DEMAND(arm == 0 || arm == 1);
  const double sign = arm == 0 ? 1.0 : -1.0;
  const Vec2 to_target = p_T - s.p_TH;
  const Vec2 from_shoulder = p_T - Vec2(sign * def.body.shoulder_x_m, 0.0);
  return {sign * to_target.x, to_target.y, std::atan2(from_shoulder.y, sign * from_shoulder.x)};
}

std::array<double, 2> ArmTorques(const ExperimentDef& def, const ArmController& controller,
                                 const Ctrnn& ctrnn) {
  const double max = def.arm.max_torque_nm;
  const double elbow = controller.elbow_gain * (ctrnn.Output(2) - ctrnn.Output(3));
  if (!controller.synergy) {
    const double shoulder = controller.shoulder_gain * (ctrnn.Output(0) - ctrnn.Output(1));
    return {std::clamp(shoulder, -max, max), std::clamp(elbow, -max, max)};
  }
  // One common scale keeps shoulder = K elbow exact when a torque saturates: clipping each on its
  // own would break the synergy the variant is about.
  const double k = *controller.synergy;
  const double shoulder = k * elbow;
  const double peak = std::max(std::abs(shoulder), std::abs(elbow));
  const double scale = peak > max ? max / peak : 1.0;
  return {shoulder * scale, elbow * scale};
}

double ProgressTerm(double distance_m, double initial_distance_m) {
  if (initial_distance_m <= 0.0) return 1.0;
  return std::max(0.0, 1.0 - distance_m / initial_distance_m);
}

double TargetFitness(std::span<const double> distance_m,
                     std::span<const double> initial_distance_m) {
  const std::size_t hands = initial_distance_m.size();
  REGRASP_DEMAND(hands >= 1);
  REGRASP_DEMAND(!distance_m.empty() && distance_m.size() % hands == 0);
  const std::size_t steps = distance_m.size() / hands;
  double sum = 0.0;
  for (std::size_t t = 0; t < steps; ++t) {
    double step = 0.0;
    for (std::size_t h = 0; h < hands; ++h)
      step += ProgressTerm(distance_m[t * hands + h], initial_distance_m[h]);
    sum += step / static_cast<double>(hands);
  }
  return sum / static_cast<double>(steps);
}

double PopulationStd(std::span<const double> x) {
  if (x.size() <= 1) return 0.0;
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double sq = 0.0;
  for (double v : x) sq += (v - mean) * (v - mean);
  return std::sqrt(sq / static_cast<double>(x.size()));
}

double CombineFitness(const FitnessDef& def, std::span<const double> per_target) {
  REGRASP_DEMAND(!per_target.empty());
  double mean = 0.0;
  for (double v : per_target) mean += v;
  mean /= static_cast<double>(per_target.size());
  return mean - def.std_penalty * PopulationStd(per_target);
}

namespace {

// One network per arm, from the agent's controllers (checked against the variant).
std::vector<Ctrnn> MakeNets(const ExperimentDef& def, const Agent& agent) {
  std::vector<Ctrnn> nets;
  nets.reserve(agent.arms.size());
  for (const ArmController& a : agent.arms) {
    REGRASP_DEMAND(a.ctrnn.inputs == kControllerInputs && a.ctrnn.neurons >= 4);
    REGRASP_DEMAND(a.synergy.has_value() == HasForcedSynergy(def.variant));
    nets.emplace_back(a.ctrnn);
  }
  return nets;
}

// The record of one step (`step` counted from 1) of target `target`: per arm the hand position,
// the distance (`distances`, one per arm), both torques (clipped as the world clips), both joint
// angles, the controller inputs and every neuron's output.
void FillStepRecord(const ExperimentDef& def, int target, int step, const Vec2& p_T,
                    const std::vector<ArmState>& states, const double* distances,
                    const std::vector<double>& torques,
                    const std::vector<std::array<double, 3>>& inputs,
                    const std::vector<Ctrnn>& nets, StepRecord& rec) {
  rec.target = target;
  rec.step = step;
  rec.p_T = p_T;
  rec.p_TH.clear();
  rec.distance_m.clear();
  rec.torque_nm.clear();
  rec.joint_rad.clear();
  rec.inputs.clear();
  rec.outputs.clear();
  const double max = def.arm.max_torque_nm;
  for (std::size_t a = 0; a < states.size(); ++a) {
    rec.p_TH.push_back(states[a].p_TH);
    rec.distance_m.push_back(distances[a]);
    // The world clips too; ArmTorques' results are already within the limit.
    rec.torque_nm.push_back(std::clamp(torques[2 * a], -max, max));
    rec.torque_nm.push_back(std::clamp(torques[2 * a + 1], -max, max));
    rec.joint_rad.push_back(states[a].shoulder_rad);
    rec.joint_rad.push_back(states[a].elbow_rad);
    rec.inputs.insert(rec.inputs.end(), inputs[a].begin(), inputs[a].end());
    for (int i = 0; i < nets[a].params().neurons; ++i) rec.outputs.push_back(nets[a].Output(i));
  }
}

}  // namespace

Evaluation Evaluate(const ExperimentDef& def, const Agent& agent, std::span<const Target> targets,
                    ArmWorld& world, const std::function<void(const StepRecord&)>& record) {
  const int arms = ArmCount(def.variant);
  REGRASP_DEMAND(static_cast<int>(agent.arms.size()) == arms && world.arms() == arms);
  REGRASP_DEMAND(!targets.empty());
  const double dt = def.trials.dt_s;
  std::vector<Ctrnn> nets = MakeNets(def, agent);
  const std::array<double, kControllerInputs> zero{};
  std::vector<double> torques(static_cast<std::size_t>(2 * arms));
  std::vector<double> initial(static_cast<std::size_t>(arms));
  std::vector<double> distances;
  std::vector<ArmState> states(static_cast<std::size_t>(arms));
  std::vector<std::array<double, 3>> inputs(static_cast<std::size_t>(arms));
  StepRecord rec;

  Evaluation result;
  for (std::size_t ti = 0; ti < targets.size(); ++ti) {
    const Target& target = targets[ti];
    REGRASP_DEMAND(target.steps >= 1);
    world.Reset();
    for (Ctrnn& net : nets) {
      net.Reset();
      for (int s = 0; s < def.controller.settle_steps; ++s) net.Step(dt, zero);
    }
    for (int a = 0; a < arms; ++a) {
      initial[a] = world.HandDistance(a, target.p_T);
      states[a] = world.State(a);
    }
    distances.assign(static_cast<std::size_t>(target.steps) * arms, 0.0);
    for (int t = 0; t < target.steps; ++t) {
      for (int a = 0; a < arms; ++a) {
        inputs[a] = ControllerInputs(def, states[a], a, target.p_T);
        nets[a].Step(dt, inputs[a]);
        const std::array<double, 2> tau = ArmTorques(def, agent.arms[a], nets[a]);
        torques[2 * a] = tau[0];
        torques[2 * a + 1] = tau[1];
      }
      world.Step(torques);
      for (int a = 0; a < arms; ++a) {
        states[a] = world.State(a);
        distances[static_cast<std::size_t>(t) * arms + a] = world.HandDistance(a, target.p_T);
      }
      if (record) {
        FillStepRecord(def, static_cast<int>(ti), t + 1, target.p_T, states,
                       &distances[static_cast<std::size_t>(t) * arms], torques, inputs, nets, rec);
        record(rec);
      }
    }
    result.per_target.push_back(TargetFitness(distances, initial));
    const auto last = distances.end() - arms;  // the last step's row: one distance per hand
    result.final_distance_m.push_back(*std::min_element(last, distances.end()));
  }
  result.fitness = CombineFitness(def.fitness, result.per_target);
  return result;
}

}  // namespace regrasp::reach
