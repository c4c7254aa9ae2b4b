#include "regrasp/reach/arm_world.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::reach {
namespace {

using geometry::Vec2;

// Mass properties of one body in its own frame (origin at its proximal joint, x along the arm).
struct Mass {
  double mass_kg = 0;
  Vec2 p_com;              // centre of mass
  double inertia_com = 0;  // about the centre of mass, kg m^2
};

// Combines two masses (parallel-axis theorem about the common centre).
Mass Combine(const Mass& a, const Mass& b) {
  Mass c;
  c.mass_kg = a.mass_kg + b.mass_kg;
  c.p_com = (a.p_com * a.mass_kg + b.p_com * b.mass_kg) / c.mass_kg;
  c.inertia_com = a.inertia_com + a.mass_kg * geometry::SquaredNorm(a.p_com - c.p_com) +
                  b.inertia_com + b.mass_kg * geometry::SquaredNorm(b.p_com - c.p_com);
  return c;
}

// A capsule of radius r from x = 0 to x = length (end to end) with uniform density: a rectangle
// core of length length - 2r and two half discs. Exact, unlike Box2D's per-fixture sum, which
// would count the caps' halves inside the core twice.
Mass CapsuleMass(double length_m, double r_m, double mass_kg) {
  const double core = length_m - 2.0 * r_m;
  const double area_core = core * 2.0 * r_m;
  const double area_half = 0.5 * geometry::kPi * r_m * r_m;
  const double area = area_core + 2.0 * area_half;
  const double m_core = mass_kg * area_core / area;
  const double m_half = mass_kg * area_half / area;
  const double half_core = 0.5 * core;
  // Half disc: I about the centre of its flat edge = m r^2 / 2; its centroid lies 4r / (3 pi)
  // from that edge.
  const double d = 4.0 * r_m / (3.0 * geometry::kPi);
  const double i_half_com = 0.5 * m_half * r_m * r_m - m_half * d * d;
  const double i_half = i_half_com + m_half * (half_core + d) * (half_core + d);
  Mass m;
  m.mass_kg = mass_kg;
  m.p_com = {0.5 * length_m, 0.0};
  m.inertia_com = m_core * (core * core + 4.0 * r_m * r_m) / 12.0 + 2.0 * i_half;
  return m;
}

Mass SquareMass(Vec2 p_centre, double side_m, double mass_kg) {
  return {mass_kg, p_centre, mass_kg * side_m * side_m / 6.0};
}

b2Vec2 ToB2(Vec2 v) { return {static_cast<float>(v.x), static_cast<float>(v.y)}; }

// Frictionless, inelastic contacts: the model has no friction between arm and torso or between
// arms, and no fixture carries density (the bodies' masses are set exactly by SetMassData).
b2FixtureDef FixtureDef(const b2Shape* shape) {
  b2FixtureDef f;
  f.shape = shape;
  f.density = 0.0f;
  f.friction = 0.0f;
  f.restitution = 0.0f;
  return f;
}

void AddCapsule(b2Body* body, double length_m, double r_m) {
  b2PolygonShape core;
  const double half_core = 0.5 * length_m - r_m;
  core.SetAsBox(static_cast<float>(half_core), static_cast<float>(r_m), ToB2({0.5 * length_m, 0.0}),
                0.0f);
  b2FixtureDef f = FixtureDef(&core);
  body->CreateFixture(&f);
  for (double x : {r_m, length_m - r_m}) {
    b2CircleShape cap;
    cap.m_radius = static_cast<float>(r_m);
    cap.m_p = ToB2({x, 0.0});
    b2FixtureDef fc = FixtureDef(&cap);
    body->CreateFixture(&fc);
  }
}

void SetMass(b2Body* body, const Mass& m) {
  b2MassData data;
  data.mass = static_cast<float>(m.mass_kg);
  data.center = ToB2(m.p_com);
  // Box2D wants the inertia about the body origin.
  data.I = static_cast<float>(m.inertia_com + m.mass_kg * geometry::SquaredNorm(m.p_com));
  body->SetMassData(&data);
}

// Box2D 2.4.1 fills its table of contact functions (b2Contact::s_registers) lazily, unguarded, the
// first time any world creates a contact: worlds created on several threads could race on it.
// One throwaway world with two overlapping circles, built once under the thread-safe function-
// local static below, fills it before any ArmWorld steps.
bool FillBox2DContactTable() {
  b2World world(b2Vec2(0.0f, 0.0f));
  b2CircleShape circle;
  circle.m_radius = 1.0f;
  b2BodyDef body_def;
  body_def.type = b2_dynamicBody;
  for (float x : {0.0f, 0.5f}) {
    body_def.position.Set(x, 0.0f);
    world.CreateBody(&body_def)->CreateFixture(&circle, 1.0f);
  }
  world.Step(0.01f, 1, 1);
  return world.GetContactCount() > 0;
}

}  // namespace

struct ArmWorld::Impl {
  struct Arm {
    b2Body* upper = nullptr;
    b2Body* lower = nullptr;  // carries the hand
    b2RevoluteJoint* shoulder = nullptr;
    b2RevoluteJoint* elbow = nullptr;
    double sign = 1.0;  // +1 arm 0 (mirrored sense = world CCW), -1 arm 1
  };

  ExperimentDef def;
  int arms = 1;
  Mass upper_mass, lower_mass;  // lower includes the hand
  double hand_offset_m = 0;     // hand centre along the lower arm's x, m
  std::unique_ptr<b2World> world;
  std::vector<Arm> arm;

  // The body's x axis in T, from the cosine and sine Box2D keeps with its transform (no trig).
  static Vec2 Axis(const b2Body* body) {
    const b2Rot& q = body->GetTransform().q;
    return {q.c, q.s};
  }

  static Vec2 HandCentre(const Arm& m, double hand_offset_m) {
    const b2Vec2 p = m.lower->GetPosition();
    return Vec2(p.x, p.y) + Axis(m.lower) * hand_offset_m;
  }

  void Build() {
    const ArmDef& a = def.arm;
    world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
    // Every body moves under torques every step: sleeping would only add state to reset.
    world->SetAllowSleeping(false);
    arm.assign(static_cast<std::size_t>(arms), Arm{});

    b2BodyDef torso_def;
    torso_def.type = b2_staticBody;
    b2Body* torso = world->CreateBody(&torso_def);
    b2PolygonShape torso_box;
    torso_box.SetAsBox(static_cast<float>(def.body.shoulder_x_m),
                       static_cast<float>(def.body.half_depth_m));
    b2FixtureDef torso_fixture = FixtureDef(&torso_box);
    torso->CreateFixture(&torso_fixture);

    for (int i = 0; i < arms; ++i) {
      Arm& m = arm[static_cast<std::size_t>(i)];
      m.sign = i == 0 ? 1.0 : -1.0;
      // Arm 1 is arm 0 rotated by pi about the y axis' mirror: its bodies' x axes point to -x of
      // T. The shapes are symmetric about their own x axes, so rotating by pi mirrors them.
      const float angle = i == 0 ? 0.0f : static_cast<float>(geometry::kPi);
      const Vec2 dir{m.sign, 0.0};
      const Vec2 p_shoulder = dir * def.body.shoulder_x_m;
      const Vec2 p_elbow = p_shoulder + dir * a.upper_length_m;

      b2BodyDef body_def;
      body_def.type = b2_dynamicBody;
      body_def.angle = angle;
      body_def.position = ToB2(p_shoulder);
      m.upper = world->CreateBody(&body_def);
      AddCapsule(m.upper, a.upper_length_m, a.radius_m);
      SetMass(m.upper, upper_mass);

      body_def.position = ToB2(p_elbow);
      m.lower = world->CreateBody(&body_def);
      AddCapsule(m.lower, a.lower_length_m, a.radius_m);
      b2PolygonShape hand;
      hand.SetAsBox(static_cast<float>(0.5 * a.hand_size_m),
                    static_cast<float>(0.5 * a.hand_size_m), ToB2({hand_offset_m, 0.0}), 0.0f);
      b2FixtureDef hand_fixture = FixtureDef(&hand);
      m.lower->CreateFixture(&hand_fixture);
      SetMass(m.lower, lower_mass);

      // Box2D's joint angle is CCW; arm 1's mirrored sense is CW, so its limits swap and negate.
      // Box2D 2.4.1 stops a joint on its limit (a speculative velocity constraint) but lets
      // transients pass it: its position solver corrects a violation only down to
      // b2_angularSlop (2 deg) and stops iterating at twice that. With one step per 0.01 s that
      // measured up to ~3.5 deg beyond the limit. Box2D's limits are therefore one slop inside
      // the ArmDef's: a pressed joint stops up to 2 deg short of the ArmDef limit and transients
      // pass it by at most ~1.5 deg (docs/reach-engine.md; arm_world_test.cc).
      auto limits = [&](double lo, double hi, b2RevoluteJointDef& j) {
        const double inset = std::min<double>(b2_angularSlop, 0.25 * (hi - lo));
        j.enableLimit = true;
        j.lowerAngle = static_cast<float>(i == 0 ? lo + inset : -hi + inset);
        j.upperAngle = static_cast<float>(i == 0 ? hi - inset : -lo - inset);
      };
      b2RevoluteJointDef shoulder;
      shoulder.Initialize(torso, m.upper, ToB2(p_shoulder));
      limits(a.shoulder_lower_rad, a.shoulder_upper_rad, shoulder);
      m.shoulder = static_cast<b2RevoluteJoint*>(world->CreateJoint(&shoulder));
      b2RevoluteJointDef elbow;
      elbow.Initialize(m.upper, m.lower, ToB2(p_elbow));
      limits(a.elbow_lower_rad, a.elbow_upper_rad, elbow);
      m.elbow = static_cast<b2RevoluteJoint*>(world->CreateJoint(&elbow));
    }
  }
};

ArmWorld::ArmWorld(const ExperimentDef& def) : impl_(std::make_unique<Impl>()) {
  static const bool box2d_ready = FillBox2DContactTable();
  REGRASP_DEMAND(box2d_ready);
  Impl& w = *impl_;
  w.def = def;
  w.arms = ArmCount(def.variant);
  const ArmDef& a = def.arm;
  REGRASP_DEMAND(a.radius_m > 0.0 && a.upper_length_m > 2.0 * a.radius_m &&
                 a.lower_length_m > 2.0 * a.radius_m);
  REGRASP_DEMAND(a.upper_mass_kg > 0.0 && a.lower_mass_kg > 0.0 && a.hand_mass_kg > 0.0 &&
                 a.hand_size_m > 0.0);
  REGRASP_DEMAND(def.trials.dt_s > 0.0 && a.max_torque_nm >= 0.0 && a.joint_damping_nms_rad >= 0.0);
  REGRASP_DEMAND(def.body.shoulder_x_m > 0.0 && def.body.half_depth_m > 0.0);
  w.upper_mass = CapsuleMass(a.upper_length_m, a.radius_m, a.upper_mass_kg);
  w.hand_offset_m = a.lower_length_m + 0.5 * a.hand_size_m;
  w.lower_mass = Combine(CapsuleMass(a.lower_length_m, a.radius_m, a.lower_mass_kg),
                         SquareMass({w.hand_offset_m, 0.0}, a.hand_size_m, a.hand_mass_kg));
  w.Build();
}

ArmWorld::~ArmWorld() = default;

int ArmWorld::arms() const { return impl_->arms; }

// A new b2World rather than moved bodies: Box2D keeps contacts, the broad-phase tree, warm-start
// impulses and allocator state between steps, and only a rebuilt world is guaranteed to repeat a
// fresh one bit for bit.
void ArmWorld::Reset() { impl_->Build(); }

void ArmWorld::Step(std::span<const double> torques_nm) {
  Impl& w = *impl_;
  REGRASP_DEMAND(torques_nm.size() == static_cast<std::size_t>(2 * w.arms));
  const double max = w.def.arm.max_torque_nm;
  const double c = w.def.arm.joint_damping_nms_rad;
  // World-sense (CCW) joint torques; held over the sub-steps.
  std::array<double, 4> tau{};
  for (int i = 0; i < w.arms; ++i) {
    const double sign = w.arm[static_cast<std::size_t>(i)].sign;
    REGRASP_DEMAND(std::isfinite(torques_nm[2 * i]) && std::isfinite(torques_nm[2 * i + 1]));
    tau[2 * i] = sign * std::clamp(torques_nm[2 * i], -max, max);
    tau[2 * i + 1] = sign * std::clamp(torques_nm[2 * i + 1], -max, max);
  }
  const float h = static_cast<float>(w.def.trials.dt_s / kSubSteps);
  for (int s = 0; s < kSubSteps; ++s) {
    for (int i = 0; i < w.arms; ++i) {
      const Impl::Arm& m = w.arm[static_cast<std::size_t>(i)];
      const double w_upper = m.upper->GetAngularVelocity();
      const double w_lower = m.lower->GetAngularVelocity();
      // The damping is explicit: c h / I is about 3e-3 for the default arm, far inside stability.
      const double shoulder = tau[2 * i] - c * w_upper;  // the torso does not move
      const double elbow = tau[2 * i + 1] - c * (w_lower - w_upper);
      // A joint torque acts on the distal body and, reversed, on the proximal one.
      m.upper->ApplyTorque(static_cast<float>(shoulder - elbow), true);
      m.lower->ApplyTorque(static_cast<float>(elbow), true);
    }
    w.world->Step(h, kVelocityIterations, kPositionIterations);
  }
}

ArmState ArmWorld::State(int arm) const {
  const Impl& w = *impl_;
  REGRASP_DEMAND(arm >= 0 && arm < w.arms);
  const Impl::Arm& m = w.arm[static_cast<std::size_t>(arm)];
  ArmState s;
  s.shoulder_rad = m.sign * m.shoulder->GetJointAngle();
  s.elbow_rad = m.sign * m.elbow->GetJointAngle();
  s.shoulder_rate_rad_s = m.sign * m.upper->GetAngularVelocity();
  s.elbow_rate_rad_s = m.sign * (m.lower->GetAngularVelocity() - m.upper->GetAngularVelocity());
  s.p_TH = Impl::HandCentre(m, w.hand_offset_m);
  return s;
}

double ArmWorld::KineticEnergy() const {
  const Impl& w = *impl_;
  double energy = 0.0;
  for (const Impl::Arm& m : w.arm) {
    for (const auto& [body, mass] :
         {std::pair{m.upper, &w.upper_mass}, std::pair{m.lower, &w.lower_mass}}) {
      const b2Vec2 v = body->GetLinearVelocity();  // of the centre of mass
      const double omega = body->GetAngularVelocity();
      energy += 0.5 * mass->mass_kg * (double{v.x} * v.x + double{v.y} * v.y) +
                0.5 * mass->inertia_com * omega * omega;
    }
  }
  return energy;
}

double ArmWorld::HandDistance(int arm, Vec2 p_T) const {
  const Impl& w = *impl_;
  REGRASP_DEMAND(arm >= 0 && arm < w.arms);
  const Impl::Arm& m = w.arm[static_cast<std::size_t>(arm)];
  const Vec2 axis = Impl::Axis(m.lower);
  const Vec2 rel = p_T - Impl::HandCentre(m, w.hand_offset_m);
  // The target in the hand's frame; outside the square by (dx, dy) per axis.
  const double half = 0.5 * w.def.arm.hand_size_m;
  const double dx = std::max(std::abs(geometry::Dot(rel, axis)) - half, 0.0);
  const double dy = std::max(std::abs(geometry::Cross(axis, rel)) - half, 0.0);
  return std::sqrt(dx * dx + dy * dy);
}

}  // namespace regrasp::reach
