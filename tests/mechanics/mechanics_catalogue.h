// The shared catalogue of mechanics cases with answers worked by hand (each case's comment has
// the calculation). grasp_condition_test, object_motion_test and contact_forces_test run every
// case against every LP backend.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/object_motion.h"

namespace regrasp::mechanics::testing {

struct MotionCase {
  std::vector<double> normal_velocity;  // J_n qdot, one per contact
  MotionStatus status;
  std::optional<std::vector<double>> c;  // expected forces when stable and unique
  std::optional<std::vector<double>> nu =
      std::nullopt;  // expected laziest object motion (dx, dy, dtheta)
  std::optional<std::vector<int>> maintained = std::nullopt;
};

struct MechanicsCase {
  std::string name;
  std::vector<contact::Contact> contacts;
  geometry::Vec2 p_WOo;
  geometry::Vec2 g_ext{0.0, -1.0};
  double length_scale = 1.0;
  GraspCondition condition;
  // Minimum-norm non-negative balancing forces (nullopt: none exists).
  std::optional<std::vector<double>> forces;
  std::vector<MotionCase> motions;
};

inline contact::Contact At(double px, double py, double nx, double ny) {
  contact::Contact c;
  const double len = std::hypot(nx, ny);
  c.p_WC = {px, py};
  c.n_C_W = {nx / len, ny / len};
  return c;
}

inline std::vector<MechanicsCase> Catalogue() {
  const double h = std::sqrt(0.5);
  std::vector<MechanicsCase> cases;
  // Square [-1,1]x[0,2], centre (0,1), resting on the palm by its two bottom vertices.
  // W = [[0,0],[1,1],[-1,1]] (r = (-1,-1), (1,-1); r x n = r_x). Balance: c1 + c2 = 1,
  // -c1 + c2 = 0 -> (0.5, 0.5). Rank 2: nothing holds x, so not a grasp (unstable).
  cases.push_back({"block_on_palm",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1)},
                   {0, 1},
                   {0, -1},
                   1.0,
                   GraspCondition::kUnstable,
                   std::vector<double>{0.5, 0.5},
                   {{{0, 0}, MotionStatus::kStable, std::vector<double>{0.5, 0.5}}}});
  // The block with a finger touching its right face at (1, 1.5), normal (-1, 0): third column
  // (-1, 0, r x n) with r = (1, 0.5): r x n = 1*0 - 0.5*(-1) = 0.5. x-balance forces c3 = 0,
  // then c1 = c2 = 0.5. Rank 3, balanced: force closure. Pushing with the finger (J_n qdot =
  // (0,0,1)) keeps c3 = 0 (frictionless sliding): stable. The motion: palm rows nu_y -+ nu_t >= 0,
  // finger row -nu_x + 0.5 nu_t >= 1, least rate nu_y = 0 forces nu_t = 0, so nu_x <= -1: the
  // laziest motion slides the block by (-1, 0, 0) and all three contacts stay tight. Retreating
  // (-1): nu = 0, the finger contact breaks.
  cases.push_back({"block_with_side_finger",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1), At(1, 1.5, -1, 0)},
                   {0, 1},
                   {0, -1},
                   1.0,
                   GraspCondition::kForceClosure,
                   std::vector<double>{0.5, 0.5, 0.0},
                   {{{0, 0, 1},
                     MotionStatus::kStable,
                     std::vector<double>{0.5, 0.5, 0.0},
                     std::vector<double>{-1, 0, 0},
                     std::vector<int>{0, 1, 2}},
                    {{0, 0, -1},
                     MotionStatus::kStable,
                     std::vector<double>{0.5, 0.5, 0.0},
                     std::vector<double>{0, 0, 0},
                     std::vector<int>{0, 1}}}});
  // Two fingers press the top corners inward and down: left at (-1, 2) normal (1,-1)/sqrt2,
  // right at (1, 2) normal (-1,-1)/sqrt2; both moments r x n = 0. a(0,1,-1) + b(0,1,1) +
  // c(h,-h,0) + d(-h,-h,0) = 0 with a = b = h c, c = d > 0: positive spanning, form closure.
  // Balance: c3 = c4 = t, c1 = c2 = s, 2s - 2ht = 1; least norm s^2 + t^2 on that line has
  // t < 0, so t = 0, s = 0.5. Squeezing (fingers in): inadmissible (LP unbounded).
  // Withdrawing both fingers: stable, forces (0.5, 0.5, 0, 0).
  cases.push_back({"two_finger_form_closure",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1), At(-1, 2, 1, -1), At(1, 2, -1, -1)},
                   {0, 1},
                   {0, -1},
                   1.0,
                   GraspCondition::kFormClosure,
                   std::vector<double>{0.5, 0.5, 0.0, 0.0},
                   {{{0, 0, 1, 1}, MotionStatus::kInadmissible, std::nullopt},
                    {{0, 0, -1, -1},
                     MotionStatus::kStable,
                     std::vector<double>{0.5, 0.5, 0.0, 0.0},
                     std::vector<double>{0, 0, 0},
                     std::vector<int>{0, 1}}}});
  // A triangle balanced on its apex, contact (0,0) normal (0,1), centre (0,1): c = 1 balances,
  // but rank 1: it topples (unstable).
  cases.push_back({"balance_on_vertex",
                   {At(0, 0, 0, 1)},
                   {0, 1},
                   {0, -1},
                   1.0,
                   GraspCondition::kUnstable,
                   std::vector<double>{1.0},
                   {{{0}, MotionStatus::kStable, std::vector<double>{1.0}}}});
  // The block on the palm pulled sideways, g = (1, 0): no contact pushes along -x, so no
  // balance: infeasible, the motion loses stability.
  cases.push_back({"frictionless_pull",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1)},
                   {0, 1},
                   {1, 0},
                   1.0,
                   GraspCondition::kUnstable,
                   std::nullopt,
                   {{{0, 0}, MotionStatus::kLosesStability, std::nullopt}}});
  // Three contacts with g tilted: palm vertices and the side finger, g = (0.3, -1). x: -c3 +
  // 0.3 = 0 -> c3 = 0.3; y: c1 + c2 = 1; moment: -c1 + c2 + 0.5*0.3 = 0 -> c2 = 0.425,
  // c1 = 0.575. W invertible: the thesis' c = -W^-1 g, unique.
  cases.push_back({"three_contacts_tilted_gravity",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1), At(1, 1.5, -1, 0)},
                   {0, 1},
                   {0.3, -1},
                   1.0,
                   GraspCondition::kForceClosure,
                   std::vector<double>{0.575, 0.425, 0.3},
                   {{{0, 0, 0}, MotionStatus::kStable, std::vector<double>{0.575, 0.425, 0.3}}}});
  // Four contacts with tilted gravity g = (0.2, -1) on the two-finger grasp: x: h(c3 - c4) =
  // -0.2; y: c1 + c2 - h(c3 + c4) = 1; moment: c2 - c1 = 0. With c1 = c2 = s, c4 = c3 + 0.2/h:
  // 2s - h(2 c3 + 0.2/h) = 1 -> s = 0.6 + h c3; least norm 2s^2 + c3^2 + c4^2 is smallest at
  // c3 = 0 (its derivative 4hs + 2c3 + 2c4 > 0 for c3 >= 0): c = (0.6, 0.6, 0, 0.2/h).
  cases.push_back({"four_contacts",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1), At(-1, 2, 1, -1), At(1, 2, -1, -1)},
                   {0, 1},
                   {0.2, -1},
                   1.0,
                   GraspCondition::kFormClosure,
                   std::vector<double>{0.6, 0.6, 0.0, 0.2 / h},
                   {}});
  // Five contacts: the four above plus the right palm vertex doubled by a contact at (0, 0)
  // normal (0, 1) (r x n = 0). With g = (0, -1): x forces c3 = c4 = t, moment c2 = c1 = s,
  // y: 2s + c5 - 2ht = 1. Least norm: t = 0 and s, c5 minimise 2s^2 + c5^2 on 2s + c5 = 1:
  // (s, c5) proportional to (1, 1/2)... Lagrange: 4s = 2L, 2c5 = L -> c5 = s; 3s = 1.
  cases.push_back(
      {"five_contacts",
       {At(-1, 0, 0, 1), At(1, 0, 0, 1), At(-1, 2, 1, -1), At(1, 2, -1, -1), At(0, 0, 0, 1)},
       {0, 1},
       {0, -1},
       1.0,
       GraspCondition::kFormClosure,
       std::vector<double>{1.0 / 3, 1.0 / 3, 0.0, 0.0, 1.0 / 3},
       {}});
  // Near-degenerate: the palm contacts plus a third palm-like contact tilted by 1e-12 rad:
  // W is rank 3 only to 1e-12, far below the rank tolerance: unstable (free to slide), and it
  // must not flip with round-off.
  cases.push_back({"near_parallel_normals",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1), At(0.5, 0, std::sin(1e-12), std::cos(1e-12))},
                   {0, 1},
                   {0, -1},
                   1.0,
                   GraspCondition::kUnstable,
                   std::vector<double>{0.5, 0.5, 0.0},
                   {}});
  // The same with a clear tilt of 0.2 rad: rank 3; x-balance forces c3 = 0 and the palm holds
  // the block: force closure with (0.5, 0.5, 0).
  cases.push_back({"tilted_third_contact",
                   {At(-1, 0, 0, 1), At(1, 0, 0, 1), At(0.5, 0, std::sin(0.2), std::cos(0.2))},
                   {0, 1},
                   {0, -1},
                   1.0,
                   GraspCondition::kForceClosure,
                   std::vector<double>{0.5, 0.5, 0.0},
                   {}});
  // The two-finger grasp scaled by 1000 (a large scene unit): the same answers with
  // length_scale 1000.
  cases.push_back(
      {"two_finger_form_closure_scaled",
       {At(-1000, 0, 0, 1), At(1000, 0, 0, 1), At(-1000, 2000, 1, -1), At(1000, 2000, -1, -1)},
       {0, 1000},
       {0, -1},
       1000.0,
       GraspCondition::kFormClosure,
       std::vector<double>{0.5, 0.5, 0.0, 0.0},
       {}});
  // The same apex balance with two fingers touching but carrying nothing: left at (-0.5, 1.5)
  // normal (1, 0) (moment r x n = -0.5), right at (0.5, 0.5) normal (-1, 0) (moment -0.5).
  // W = [(0,1,0), (1,0,-0.5), (-1,0,-0.5)] has rank 3 and c = (1, 0, 0) balances gravity through
  // the apex exactly, but a torque +d needs c_L = c_R = -d < 0: the object tips that way with
  // nothing to stop it. Balanced only on the boundary, not robustly: unstable.
  cases.push_back({"apex_balance_with_idle_fingers",
                   {At(0, 0, 0, 1), At(-0.5, 1.5, 1, 0), At(0.5, 0.5, -1, 0)},
                   {0, 1},
                   {0, -1},
                   1.0,
                   GraspCondition::kUnstable,
                   std::vector<double>{1.0, 0.0, 0.0},
                   {{{0, 0, 0}, MotionStatus::kStable, std::vector<double>{1.0, 0.0, 0.0}}}});
  return cases;
}

}  // namespace regrasp::mechanics::testing
