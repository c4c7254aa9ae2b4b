#include "regrasp/reach/arm_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/random.h"
#include "regrasp/reach/genotype.h"
#include "regrasp/reach/trial.h"

namespace regrasp::reach {
namespace {

using geometry::DegToRad;
using geometry::Vec2;

ExperimentDef Def(Variant v) {
  ExperimentDef def;
  def.variant = v;
  return def;
}

// Bit-for-bit equality of two states.
void ExpectSame(const ArmState& a, const ArmState& b) {
  EXPECT_EQ(a.shoulder_rad, b.shoulder_rad);
  EXPECT_EQ(a.elbow_rad, b.elbow_rad);
  EXPECT_EQ(a.shoulder_rate_rad_s, b.shoulder_rate_rad_s);
  EXPECT_EQ(a.elbow_rate_rad_s, b.elbow_rate_rad_s);
  EXPECT_EQ(a.p_TH, b.p_TH);
}

// How far the joint angles lie outside the ArmDef limits, rad (0 inside).
double Overshoot(const ArmDef& a, const ArmState& s) {
  return std::max({a.shoulder_lower_rad - s.shoulder_rad, s.shoulder_rad - a.shoulder_upper_rad,
                   a.elbow_lower_rad - s.elbow_rad, s.elbow_rad - a.elbow_upper_rad, 0.0});
}

// Whether both joints are at least margin_rad inside their ArmDef limits.
bool InsideBy(const ArmDef& a, const ArmState& s, double margin_rad) {
  return s.shoulder_rad > a.shoulder_lower_rad + margin_rad &&
         s.shoulder_rad < a.shoulder_upper_rad - margin_rad &&
         s.elbow_rad > a.elbow_lower_rad + margin_rad &&
         s.elbow_rad < a.elbow_upper_rad - margin_rad;
}

double SegmentDistance(Vec2 a0, Vec2 a1, Vec2 b0, Vec2 b1) {
  auto point = [](Vec2 p, Vec2 s0, Vec2 s1) {
    const Vec2 d = s1 - s0;
    const double t = std::clamp(geometry::Dot(p - s0, d) / geometry::SquaredNorm(d), 0.0, 1.0);
    return geometry::Distance(p, s0 + d * t);
  };
  auto orient = [](Vec2 a, Vec2 b, Vec2 c) { return geometry::Cross(b - a, c - a); };
  if (orient(a0, a1, b0) * orient(a0, a1, b1) < 0 && orient(b0, b1, a0) * orient(b0, b1, a1) < 0)
    return 0.0;  // crossing
  // Otherwise the minimum is at an endpoint of one of them.
  return std::min({point(a0, b0, b1), point(a1, b0, b1), point(b0, a0, a1), point(b1, a0, a1)});
}

// The neutral pose: both joints at 0, at rest, the hand's centre at shoulder + 0.9 + 0.7 + 0.05 m
// along the arm's side (mirrored for arm 1); a float world, so 1e-6 m.
TEST(ArmWorldTest, NeutralPose) {
  ArmWorld world(Def(Variant::kUcb));
  ASSERT_EQ(world.arms(), 2);
  for (int arm = 0; arm < 2; ++arm) {
    const ArmState s = world.State(arm);
    EXPECT_NEAR(s.shoulder_rad, 0.0, 1e-6);
    EXPECT_NEAR(s.elbow_rad, 0.0, 1e-6);
    EXPECT_EQ(s.shoulder_rate_rad_s, 0.0);
    EXPECT_EQ(s.elbow_rate_rad_s, 0.0);
    EXPECT_NEAR(s.p_TH.x, (arm == 0 ? 1 : -1) * 1.75, 1e-6);
    EXPECT_NEAR(s.p_TH.y, 0.0, 1e-6);
  }
  EXPECT_EQ(world.KineticEnergy(), 0.0);
  EXPECT_EQ(ArmWorld(Def(Variant::kFsu)).arms(), 1);
}

// Distance from the hand's square (side 0.1, centred at (1.75, 0)): beyond its far edge, beside
// it, off a corner (3-4-5) and inside.
TEST(ArmWorldTest, HandDistanceToSquare) {
  ArmWorld world(Def(Variant::kUcb));
  EXPECT_NEAR(world.HandDistance(0, {1.8 + 0.3, 0.0}), 0.3, 1e-6);
  EXPECT_NEAR(world.HandDistance(0, {1.75, -0.05 - 0.2}), 0.2, 1e-6);
  EXPECT_NEAR(world.HandDistance(0, {1.8 + 0.3, 0.05 + 0.4}), 0.5, 1e-6);
  EXPECT_EQ(world.HandDistance(0, {1.77, 0.01}), 0.0);
  EXPECT_NEAR(world.HandDistance(1, {-1.7 + 0.6, 0.0}), 0.6, 1e-6);  // arm 1, inner side
}

// Under zero torque an arm at rest stays still: angles within 1e-6 rad of 0 and zero kinetic
// energy after 500 steps.
TEST(ArmWorldTest, ZeroTorqueStaysStill) {
  ArmWorld world(Def(Variant::kUcb));
  const std::array<double, 4> zero{};
  for (int k = 0; k < 500; ++k) world.Step(zero);
  for (int arm = 0; arm < 2; ++arm) {
    EXPECT_NEAR(world.State(arm).shoulder_rad, 0.0, 1e-6);
    EXPECT_NEAR(world.State(arm).elbow_rad, 0.0, 1e-6);
  }
  EXPECT_LT(world.KineticEnergy(), 1e-12);
}

// Positive torques move each arm toward the front (+y) in its own mirrored sense: the hands end up
// mirror images of each other (x negated) to float accuracy, and the joint states equal.
TEST(ArmWorldTest, MirroredSenseAndSymmetry) {
  ArmWorld world(Def(Variant::kUcb));
  const std::array<double, 4> tau{2.0, 0.5, 2.0, 0.5};
  for (int k = 0; k < 100; ++k) world.Step(tau);
  const ArmState right = world.State(0), left = world.State(1);
  EXPECT_GT(right.shoulder_rad, 0.05);
  EXPECT_GT(right.p_TH.y, 0.1);
  EXPECT_NEAR(left.shoulder_rad, right.shoulder_rad, 1e-5);
  EXPECT_NEAR(left.elbow_rad, right.elbow_rad, 1e-5);
  EXPECT_NEAR(left.shoulder_rate_rad_s, right.shoulder_rate_rad_s, 1e-4);
  EXPECT_NEAR(left.p_TH.x, -right.p_TH.x, 1e-5);
  EXPECT_NEAR(left.p_TH.y, right.p_TH.y, 1e-5);
}

// Torques beyond max_torque_nm are clipped to it: 1000 N m gives exactly the 10 N m trajectory.
TEST(ArmWorldTest, TorquesClipped) {
  const ExperimentDef def = Def(Variant::kUcu);
  ArmWorld a(def), b(def);
  const std::array<double, 2> huge{1000.0, -1000.0}, max{10.0, -10.0};
  for (int k = 0; k < 50; ++k) {
    a.Step(huge);
    b.Step(max);
  }
  ExpectSame(a.State(0), b.State(0));
}

// 200 seeded random controllers per variant (random genotypes, one full trial each, 800-1400
// steps): no NaN and no joint ever more than 2 deg beyond its ArmDef limit.
TEST(ArmWorldTest, RandomControllersStayFiniteAndWithinLimits) {
  for (Variant v : {Variant::kUcu, Variant::kFsb}) {
    ExperimentDef def = Def(v);
    ArmWorld world(def);
    base::Rng rng(2024);
    double worst_rad = 0.0;
    long steps = 0;
    for (int c = 0; c < 200; ++c) {
      std::vector<double> genes(GenotypeLength(def));
      for (double& g : genes) g = rng.Uniform01();
      const std::vector<Target> targets = SampleTargets(def, rng, 1);
      Evaluate(def, Decode(def, genes), targets, world, [&](const StepRecord&) {
        for (int arm = 0; arm < world.arms(); ++arm) {
          const ArmState s = world.State(arm);
          ASSERT_TRUE(std::isfinite(s.shoulder_rad) && std::isfinite(s.elbow_rad) &&
                      std::isfinite(s.shoulder_rate_rad_s) && std::isfinite(s.elbow_rate_rad_s) &&
                      std::isfinite(s.p_TH.x) && std::isfinite(s.p_TH.y));
          worst_rad = std::max(worst_rad, Overshoot(def.arm, s));
        }
        ++steps;
      });
    }
    EXPECT_GT(steps, 200 * 800);
    EXPECT_LE(worst_rad, DegToRad(2.0)) << VariantName(v);
  }
}

// Pressed against its limits by the full torque, a joint comes to rest just inside the ArmDef
// limits, on Box2D's limit one 2-deg slop inside them: within [limit - 2.5 deg, limit].
TEST(ArmWorldTest, PressedJointRestsInsideLimit) {
  const ExperimentDef def = Def(Variant::kUcu);
  ArmWorld world(def);
  const std::array<double, 2> tau{10.0, -10.0};  // shoulder forward, elbow backward
  for (int k = 0; k < 600; ++k) world.Step(tau);
  const ArmState s = world.State(0);
  EXPECT_LE(s.shoulder_rad, def.arm.shoulder_upper_rad);
  EXPECT_GE(s.shoulder_rad, def.arm.shoulder_upper_rad - DegToRad(2.5));
  EXPECT_GE(s.elbow_rad, def.arm.elbow_lower_rad);
  EXPECT_LE(s.elbow_rad, def.arm.elbow_lower_rad + DegToRad(2.5));
  EXPECT_LT(std::abs(s.shoulder_rate_rad_s) + std::abs(s.elbow_rate_rad_s), 1e-3);  // at rest
}

// Zero torque after a gentle spin-up that touches no limit: without damping the kinetic energy
// stays constant to 0.1 % over 300 steps (the integrator adds or removes none); with damping
// 0.5 N m s/rad it never grows (beyond float round-off, 1e-6 relative) and its loss matches the
// damping's dissipation sum_t c (w_shoulder^2 + w_elbow^2) dt to 2 %.
TEST(ArmWorldTest, EnergyConservedWithoutAndDecaysUnderDamping) {
  ExperimentDef def = Def(Variant::kUcu);
  const std::array<double, 2> spin{1.0, 0.3}, zero{};
  def.arm.joint_damping_nms_rad = 0.0;
  {
    ArmWorld world(def);
    for (int k = 0; k < 10; ++k) world.Step(spin);
    const double e0 = world.KineticEnergy();
    for (int k = 0; k < 300; ++k) world.Step(zero);
    EXPECT_NEAR(world.KineticEnergy(), e0, 1e-3 * e0);
  }
  def.arm.joint_damping_nms_rad = 0.5;
  ArmWorld world(def);
  for (int k = 0; k < 10; ++k) world.Step(spin);
  const double e0 = world.KineticEnergy();
  ASSERT_GT(e0, 1e-3);
  double e = e0, dissipated = 0.0;
  const double dt = def.trials.dt_s, c = def.arm.joint_damping_nms_rad;
  for (int k = 0; k < 300; ++k) {
    const ArmState before = world.State(0);
    world.Step(zero);
    const ArmState after = world.State(0);
    // Trapezoidal rule over the step for the dissipated power.
    auto power = [c](const ArmState& s) {
      return c * (s.shoulder_rate_rad_s * s.shoulder_rate_rad_s +
                  s.elbow_rate_rad_s * s.elbow_rate_rad_s);
    };
    dissipated += 0.5 * (power(before) + power(after)) * dt;
    const double e_next = world.KineticEnergy();
    ASSERT_LE(e_next, e * (1.0 + 1e-6)) << "step " << k;
    e = e_next;
    ASSERT_TRUE(InsideBy(def.arm, after, DegToRad(3.0))) << "the check assumes no limit is touched";
  }
  EXPECT_LT(e, 0.9 * e0);  // the damping is visible
  EXPECT_NEAR(e0 - e, dissipated, 0.02 * dissipated);
}

// From rest, constant joint torques do work tau_s (shoulder displacement) + tau_e (elbow
// displacement) = kinetic energy gained + damping loss, to 2 % over 100 steps.
TEST(ArmWorldTest, ConstantTorqueWorkBalance) {
  const ExperimentDef def = Def(Variant::kUcu);
  ArmWorld world(def);
  const std::array<double, 2> tau{1.0, 0.3};
  const double dt = def.trials.dt_s, c = def.arm.joint_damping_nms_rad;
  double dissipated = 0.0;
  ArmState s = world.State(0);
  const ArmState s0 = s;
  for (int k = 0; k < 100; ++k) {
    world.Step(tau);
    const ArmState next = world.State(0);
    auto power = [c](const ArmState& x) {
      return c * (x.shoulder_rate_rad_s * x.shoulder_rate_rad_s +
                  x.elbow_rate_rad_s * x.elbow_rate_rad_s);
    };
    dissipated += 0.5 * (power(s) + power(next)) * dt;
    s = next;
    ASSERT_TRUE(InsideBy(def.arm, s, DegToRad(3.0))) << "the check assumes no limit is touched";
  }
  const double work =
      tau[0] * (s.shoulder_rad - s0.shoulder_rad) + tau[1] * (s.elbow_rad - s0.elbow_rad);
  ASSERT_GT(work, 0.01);
  EXPECT_NEAR(world.KineticEnergy() + dissipated, work, 0.02 * work);
}

// Reset gives back a world identical to a fresh one: the same torque sequence after Reset() and on
// a new world yields bit-identical states at every step (also when the first run hit contacts).
TEST(ArmWorldTest, ResetEqualsFresh) {
  const ExperimentDef def = Def(Variant::kUcb);
  base::Rng rng(9);
  std::vector<std::array<double, 4>> torques(300);
  for (auto& t : torques)
    for (double& x : t) x = rng.Uniform(-10, 10);
  ArmWorld used(def);
  for (const auto& t : torques) used.Step(t);  // some history: contacts, warm starts
  used.Reset();
  ArmWorld fresh(def);
  for (int arm = 0; arm < 2; ++arm) ExpectSame(used.State(arm), fresh.State(arm));
  for (const auto& t : torques) {
    used.Step(t);
    fresh.Step(t);
    for (int arm = 0; arm < 2; ++arm) ExpectSame(used.State(arm), fresh.State(arm));
  }
  EXPECT_EQ(used.KineticEnergy(), fresh.KineticEnergy());
}

// Both shoulders driven forward at full torque would fold the arms across each other in front of
// the torso; contacts stop them. The arms' capsule cores (upper arm, and lower arm to the hand's
// centre, by forward kinematics from the joint angles: radius 0.05 m, inscribed in the bodies)
// never cross, overlap by at most 5 cm (half a capsule's width) at the impact and by at most 1 cm
// once settled.
TEST(ArmWorldTest, ArmsDoNotPassThroughEachOther) {
  const ExperimentDef def = Def(Variant::kUcb);
  ArmWorld world(def);
  const std::array<double, 4> tau{10.0, 0.0, 10.0, 0.0};
  const ArmDef& a = def.arm;
  const double r = a.radius_m, sx = def.body.shoulder_x_m;
  auto closest = [&] {
    std::array<std::array<Vec2, 4>, 2> p;  // per arm: upper core ends, lower core ends
    for (int arm = 0; arm < 2; ++arm) {
      const double sign = arm == 0 ? 1.0 : -1.0;
      const ArmState s = world.State(arm);
      const double up = s.shoulder_rad, low = s.shoulder_rad + s.elbow_rad;
      const Vec2 shoulder(sign * sx, 0.0), d1(sign * std::cos(up), std::sin(up)),
          d2(sign * std::cos(low), std::sin(low));
      const Vec2 elbow = shoulder + d1 * a.upper_length_m;
      p[arm] = {shoulder + d1 * r, elbow - d1 * r, elbow + d2 * r,
                elbow + d2 * (a.lower_length_m + 0.5 * a.hand_size_m)};
    }
    double d = 1e9;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        d = std::min(d,
                     SegmentDistance(p[0][2 * i], p[0][2 * i + 1], p[1][2 * j], p[1][2 * j + 1]));
    return d;
  };
  double worst = 1e9;
  for (int k = 0; k < 400; ++k) {
    world.Step(tau);
    worst = std::min(worst, closest());
  }
  EXPECT_GE(worst, 2 * r - 0.05);
  EXPECT_GE(closest(), 2 * r - 0.01);
  // Without the contact both would reach 135 deg; they stop well before.
  EXPECT_LT(world.State(0).shoulder_rad, DegToRad(120.0));
}

// A torque vector of the wrong size or an arm index out of range is an internal error.
TEST(ArmWorldTest, RejectsBadArguments) {
  ArmWorld world(Def(Variant::kUcu));
  const std::array<double, 4> four{};
  EXPECT_THROW(world.Step(four), base::InternalError);
  EXPECT_THROW(world.State(1), base::InternalError);
  EXPECT_THROW(world.HandDistance(-1, {0, 0}), base::InternalError);
}

}  // namespace
}  // namespace regrasp::reach
