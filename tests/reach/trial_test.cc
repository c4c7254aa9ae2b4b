#include "regrasp/reach/trial.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::reach {
namespace {

using geometry::kPi;
using geometry::Vec2;

ExperimentDef Def(Variant v) {
  ExperimentDef def;
  def.variant = v;
  return def;
}

std::vector<double> RandomGenes(const ExperimentDef& def, base::Rng& rng) {
  std::vector<double> genes(GenotypeLength(def));
  for (double& g : genes) g = rng.Uniform01();
  return genes;
}

// An arm controller whose CTRNN has no weights or input gains, so its outputs stay sigma(theta)
// with the given biases; gains as given.
ArmController FixedOutputs(std::array<double, 4> bias, double shoulder_gain, double elbow_gain,
                           std::optional<double> synergy) {
  ArmController c;
  c.ctrnn.neurons = 4;
  c.ctrnn.inputs = 3;
  c.ctrnn.tau_s.assign(4, 0.1);
  c.ctrnn.bias.assign(bias.begin(), bias.end());
  c.ctrnn.weight.assign(16, 0.0);
  c.ctrnn.input_gain.assign(12, 0.0);
  c.shoulder_gain = shoulder_gain;
  c.elbow_gain = elbow_gain;
  c.synergy = synergy;
  return c;
}

double Logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// 20,000 targets: every one in the front half-annulus 0.25..0.75 of the 1.7 m reach around the
// torso centre, steps in [800, 1400]; the draws fill the region (ends reached within 1 %).
TEST(TrialTest, TargetsInsideRegion) {
  const ExperimentDef def = Def(Variant::kUcu);
  base::Rng rng(42);
  const std::vector<Target> targets = SampleTargets(def, rng, 20000);
  ASSERT_EQ(targets.size(), 20000u);
  double d_min = 1e9, d_max = 0, a_min = 1e9, a_max = -1e9;
  int s_min = 1 << 30, s_max = 0;
  for (const Target& t : targets) {
    const double d = geometry::Norm(t.p_T), a = std::atan2(t.p_T.y, t.p_T.x);
    ASSERT_GE(d, 0.25 * 1.7 - 1e-12);
    ASSERT_LE(d, 0.75 * 1.7 + 1e-12);
    ASSERT_GE(t.p_T.y, 0.0);
    ASSERT_GE(t.steps, 800);
    ASSERT_LE(t.steps, 1400);
    d_min = std::min(d_min, d), d_max = std::max(d_max, d);
    a_min = std::min(a_min, a), a_max = std::max(a_max, a);
    s_min = std::min(s_min, t.steps), s_max = std::max(s_max, t.steps);
  }
  EXPECT_LT(d_min, 0.425 + 0.01 * 0.85);
  EXPECT_GT(d_max, 1.275 - 0.01 * 0.85);
  EXPECT_LT(a_min, 0.01 * kPi);
  EXPECT_GT(a_max, 0.99 * kPi);
  EXPECT_EQ(s_min, 800);
  EXPECT_EQ(s_max, 1400);
}

// Each target is d (cos a, sin a) with a, d, T drawn in that order (recomputed here from a copy of
// the generator): where the paper puts it, not rotated by the seed's wrong vector (defect 1).
TEST(TrialTest, TargetPlacementMatchesHandCalculation) {
  ExperimentDef def = Def(Variant::kUcb);
  def.trials.target_angle_lo_rad = 0.3;
  def.trials.target_angle_hi_rad = 1.2;
  base::Rng rng(7), copy(7);
  for (const Target& t : SampleTargets(def, rng, 50)) {
    const double a = copy.Uniform(0.3, 1.2);
    const double d = 1.7 * copy.Uniform(0.25, 0.75);
    const int steps = 800 + static_cast<int>(copy.UniformInt(601));
    EXPECT_NEAR(t.p_T.x, d * std::cos(a), 1e-15);
    EXPECT_NEAR(t.p_T.y, d * std::sin(a), 1e-15);
    EXPECT_EQ(t.steps, steps);
  }
}

// Inputs: target - hand in the arm's mirrored frame and the target's angle from its shoulder;
// arm 1 of a mirror-image situation sees exactly what arm 0 sees.
TEST(TrialTest, ControllerInputsByHand) {
  const ExperimentDef def = Def(Variant::kUcb);
  ArmState s0;
  s0.p_TH = {1.0, 0.2};
  const std::array<double, 3> in0 = ControllerInputs(def, s0, 0, {0.5, 1.0});
  EXPECT_NEAR(in0[0], -0.5, 1e-15);
  EXPECT_NEAR(in0[1], 0.8, 1e-15);
  EXPECT_NEAR(in0[2], std::atan2(1.0, 0.4), 1e-15);  // from the shoulder (0.1, 0)
  ArmState s1;
  s1.p_TH = {-1.0, 0.2};
  const std::array<double, 3> in1 = ControllerInputs(def, s1, 1, {0.5, 1.0});
  EXPECT_NEAR(in1[0], -1.5, 1e-15);  // target - hand = (1.5, 0.8), x mirrored
  EXPECT_NEAR(in1[1], 0.8, 1e-15);
  EXPECT_NEAR(in1[2], std::atan2(1.0, -0.6), 1e-15);  // from (-0.1, 0): (0.6, 1.0), mirrored
  const std::array<double, 3> mirrored = ControllerInputs(def, s1, 1, {-0.5, 1.0});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mirrored[k], in0[k], 1e-15);
}

// Torques from fixed outputs: M (o0 - o1), M (o2 - o3); with a synergy the shoulder is K x the
// elbow, and when that exceeds 10 N m both are scaled by one factor so the ratio stays K.
TEST(TrialTest, ArmTorquesByHand) {
  const ExperimentDef def = Def(Variant::kUcu);
  const ArmController free = FixedOutputs({1.0, -1.0, 0.5, 2.0}, 4.0, 6.0, std::nullopt);
  Ctrnn net(free.ctrnn);
  const std::array<double, 2> t = ArmTorques(def, free, net);
  EXPECT_NEAR(t[0], 4.0 * (Logistic(1.0) - Logistic(-1.0)), 1e-15);
  EXPECT_NEAR(t[1], 6.0 * (Logistic(0.5) - Logistic(2.0)), 1e-15);

  const ArmController small = FixedOutputs({9.0, -9.0, 0.2, -0.2}, 10.0, 2.0, 2.6);
  Ctrnn net2(small.ctrnn);
  const double elbow = 2.0 * (Logistic(0.2) - Logistic(-0.2));  // 0.199, K x = 0.518: no clip
  const std::array<double, 2> t2 = ArmTorques(def, small, net2);
  EXPECT_NEAR(t2[1], elbow, 1e-15);
  EXPECT_NEAR(t2[0], 2.6 * elbow, 1e-15);  // shoulder gain and neurons 0, 1 unused

  const ArmController big = FixedOutputs({0, 0, 6.0, -6.0}, 1.0, 8.0, 3.0);
  Ctrnn net3(big.ctrnn);
  const double raw = 8.0 * (Logistic(6.0) - Logistic(-6.0));  // 7.96 -> shoulder 23.9 > 10
  const std::array<double, 2> t3 = ArmTorques(def, big, net3);
  EXPECT_NEAR(t3[0], 10.0, 1e-12);
  EXPECT_NEAR(t3[1], 10.0 / 3.0, 1e-12);
  EXPECT_GT(raw, 10.0 / 3.0);
}

// Per-target fitness of hand-made distance series: one hand, D0 = 2, D = 2, 1, 0.5, 0, 3 gives
// terms 0, 0.5, 0.75, 1, 0 (clipped at 0), mean 0.45; two hands average their terms per step.
TEST(TrialTest, TargetFitnessByHand) {
  const std::vector<double> one{2.0, 1.0, 0.5, 0.0, 3.0};
  const std::vector<double> d0{2.0};
  EXPECT_NEAR(TargetFitness(one, d0), 0.45, 1e-15);
  // Hand 0: D0 = 1, D = 1, 0.5 -> 0, 0.5; hand 1: D0 = 2, D = 1, 0 -> 0.5, 1.
  const std::vector<double> two{1.0, 1.0, 0.5, 0.0};  // [t * 2 + h]
  const std::vector<double> d0s{1.0, 2.0};
  EXPECT_NEAR(TargetFitness(two, d0s), (0.25 + 0.75) / 2, 1e-15);
  EXPECT_EQ(ProgressTerm(0.3, 0.0), 1.0);
  EXPECT_THROW(TargetFitness(std::vector<double>{1.0, 2.0, 3.0}, d0s), base::InternalError);
}

// The overall fitness subtracts 0.2 x the population standard deviation: for 1, 2, 3, 4 that is
// sqrt(1.25) (not the variance 1.25 of the seed's helper, defect 5, nor the sample sd 1.291).
TEST(TrialTest, CombineFitnessUsesPopulationStd) {
  const std::vector<double> x{1.0, 2.0, 3.0, 4.0};
  EXPECT_NEAR(PopulationStd(x), std::sqrt(1.25), 1e-15);
  EXPECT_NEAR(CombineFitness(FitnessDef{}, x), 2.5 - 0.2 * std::sqrt(1.25), 1e-15);
  EXPECT_EQ(PopulationStd(std::vector<double>{0.7}), 0.0);
  EXPECT_NEAR(CombineFitness(FitnessDef{0.5}, std::vector<double>{0.2, 0.6}), 0.4 - 0.5 * 0.2,
              1e-15);
}

// An agent whose every neuron has the same parameters has o0 = o1 and o2 = o3: zero torque, the
// arm never moves, D_t = D_0 and every target's fitness is exactly 0.
TEST(TrialTest, MotionlessAgentScoresZero) {
  for (Variant v : {Variant::kUcu, Variant::kFsb}) {
    const ExperimentDef def = Def(v);
    const Agent agent = Decode(def, std::vector<double>(GenotypeLength(def), 0.5));
    ArmWorld world(def);
    const std::vector<Target> targets{{{0.3, 0.8}, 200}, {{-0.5, 0.6}, 150}};
    const Evaluation e = Evaluate(def, agent, targets, world);
    ASSERT_EQ(e.per_target.size(), 2u);
    EXPECT_EQ(e.per_target[0], 0.0);
    EXPECT_EQ(e.per_target[1], 0.0);
    EXPECT_EQ(e.fitness, 0.0);
  }
}

// The recorded trial follows the protocol: for each target a reset world, CTRNNs settled
// settle_steps with zero input, then per step inputs from the state, a CTRNN step, torques from
// the new outputs — every step (the seed held them for five, defect 7). Replayed here with a
// separate CTRNN from the recorded inputs, the outputs and torques match exactly, and the
// per-target fitness recomputed from the recorded distances equals Evaluate's.
TEST(TrialTest, RecordFollowsProtocol) {
  const ExperimentDef def = Def(Variant::kFsb);
  base::Rng rng(5);
  const Agent agent = Decode(def, RandomGenes(def, rng));
  const std::vector<Target> targets = SampleTargets(def, rng, 2);
  ArmWorld world(def);
  std::vector<StepRecord> records;
  const Evaluation e =
      Evaluate(def, agent, targets, world, [&](const StepRecord& r) { records.push_back(r); });
  ASSERT_EQ(records.size(), static_cast<std::size_t>(targets[0].steps + targets[1].steps));

  const ArmWorld fresh(def);
  std::size_t at = 0;
  int torque_changes = 0;
  for (int ti = 0; ti < 2; ++ti) {
    std::vector<Ctrnn> nets;
    for (const ArmController& c : agent.arms) {
      nets.emplace_back(c.ctrnn);
      for (int s = 0; s < def.controller.settle_steps; ++s)
        nets.back().Step(0.01, std::array<double, 3>{});
    }
    const std::vector<double> d0{fresh.HandDistance(0, targets[ti].p_T),
                                 fresh.HandDistance(1, targets[ti].p_T)};
    std::vector<double> distances;
    for (int t = 0; t < targets[ti].steps; ++t, ++at) {
      const StepRecord& r = records[at];
      ASSERT_EQ(r.target, ti);
      ASSERT_EQ(r.step, t + 1);
      ASSERT_EQ(r.p_T, targets[ti].p_T);
      for (int a = 0; a < 2; ++a) {
        nets[a].Step(0.01, std::span<const double>(r.inputs).subspan(3 * a, 3));
        for (int i = 0; i < 8; ++i) ASSERT_EQ(r.outputs[8 * a + i], nets[a].Output(i));
        const std::array<double, 2> tau = ArmTorques(def, agent.arms[a], nets[a]);
        ASSERT_EQ(r.torque_nm[2 * a], tau[0]);
        ASSERT_EQ(r.torque_nm[2 * a + 1], tau[1]);
        ASSERT_NEAR(r.torque_nm[2 * a], *agent.arms[a].synergy * r.torque_nm[2 * a + 1], 1e-12);
        distances.push_back(r.distance_m[a]);
      }
      if (at > 0 && records[at - 1].target == ti && r.torque_nm[1] != records[at - 1].torque_nm[1])
        ++torque_changes;
      if (t > 0) {
        // The inputs are those of the previous step's resulting state.
        ArmState prev;
        prev.p_TH = records[at - 1].p_TH[0];
        const std::array<double, 3> in = ControllerInputs(def, prev, 0, r.p_T);
        for (int k = 0; k < 3; ++k) ASSERT_EQ(r.inputs[k], in[k]);
      }
    }
    EXPECT_EQ(TargetFitness(distances, d0), e.per_target[ti]);
  }
  EXPECT_GT(torque_changes, 0.9 * static_cast<double>(records.size()));
  EXPECT_EQ(e.fitness, CombineFitness(def.fitness, e.per_target));
}

// Evaluate depends on its arguments only: the same agent on a used world and on a fresh one gives
// the same numbers, bit for bit; every per-target fitness lies in [0, 1].
TEST(TrialTest, EvaluateDeterministic) {
  const ExperimentDef def = Def(Variant::kUcb);
  base::Rng rng(8);
  const Agent a = Decode(def, RandomGenes(def, rng));
  const Agent b = Decode(def, RandomGenes(def, rng));
  const std::vector<Target> targets = SampleTargets(def, rng, 3);
  ArmWorld used(def);
  Evaluate(def, b, targets, used);
  const Evaluation first = Evaluate(def, a, targets, used);
  ArmWorld fresh(def);
  const Evaluation second = Evaluate(def, a, targets, fresh);
  EXPECT_EQ(first.fitness, second.fitness);
  EXPECT_EQ(first.per_target, second.per_target);
  for (double f : first.per_target) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
}

// One world per thread: four threads evaluating different agents at once, each on its own world
// created inside the thread, get the serial results bit for bit.
TEST(TrialTest, WorldsOnSeveralThreadsMatchSerial) {
  const ExperimentDef def = Def(Variant::kFsb);
  base::Rng rng(21);
  std::vector<Agent> agents;
  for (int i = 0; i < 4; ++i) agents.push_back(Decode(def, RandomGenes(def, rng)));
  std::vector<Target> targets = SampleTargets(def, rng, 2);
  for (Target& t : targets) t.steps = 300;
  std::vector<double> serial, parallel(4);
  {
    ArmWorld world(def);
    for (const Agent& a : agents) serial.push_back(Evaluate(def, a, targets, world).fitness);
  }
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i)
    threads.emplace_back([&, i] {
      ArmWorld world(def);
      parallel[i] = Evaluate(def, agents[i], targets, world).fitness;
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(parallel, serial);
}

// Mismatched agents or empty target lists are internal errors.
TEST(TrialTest, EvaluateRejectsBadArguments) {
  const ExperimentDef def = Def(Variant::kUcb);
  const ExperimentDef one = Def(Variant::kUcu);
  const Agent agent = Decode(one, std::vector<double>(GenotypeLength(one), 0.5));
  ArmWorld world(def);
  const std::vector<Target> targets{{{0.3, 0.8}, 10}};
  EXPECT_THROW(Evaluate(def, agent, targets, world), base::InternalError);
  const Agent two = Decode(def, std::vector<double>(GenotypeLength(def), 0.5));
  EXPECT_THROW(Evaluate(def, two, std::vector<Target>{}, world), base::InternalError);
}

}  // namespace
}  // namespace regrasp::reach
