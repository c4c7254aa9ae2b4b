// A catalogue of small LPs with answers computed by hand, shared by every LP backend's tests
// (STYLE.md "Solvers behind one description"). Each case is in the standard form of lp.h,
//     minimise cost^T x  subject to  A x = b,  x >= 0.
//
// The object-motion cases are Trinkle-Paul LPs of real planar grasps: column i of A is the
// contact wrench w_i = (n_x, n_y, r_x n_y - r_y n_x) with r = p_C - p_cg (the contact point from
// the object's centre of gravity, world frame) and n the unit normal pointing into the object;
// b = -g_ext, so that g_ext + W c = 0 with contact forces c >= 0. The planner maximises
// sum_i J_in c_i, i.e. minimises cost = -J_in; here the cost is whatever the case needs.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/mechanics/lp.h"

namespace regrasp::mechanics::lp_catalogue {

struct LpCase {
  std::string name;  // a valid gtest name: letters, digits and '_'
  LinearProgram lp;
  LpStatus status = LpStatus::kOptimal;
  /// Hand value of cost^T x when kOptimal.
  double objective = 0.0;
  /// Hand value of x when the optimum is unique (else empty).
  Eigen::VectorXd x;
  /// The optimal basis when it is unique (a unique, non-degenerate optimal vertex; else empty).
  std::vector<int> basis;
};

/// A planar contact: point p_C and unit inward normal n_C, both in the world frame.
struct PlanarContact {
  Eigen::Vector2d p_C;
  Eigen::Vector2d n_C;
};

/// The wrench matrix W (3 x n) of `contacts` about the centre of gravity p_cg.
inline Eigen::MatrixXd WrenchMatrix(const Eigen::Vector2d& p_cg,
                                    const std::vector<PlanarContact>& contacts) {
  Eigen::MatrixXd W(3, static_cast<Eigen::Index>(contacts.size()));
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Eigen::Vector2d r = contacts[i].p_C - p_cg;
    const Eigen::Vector2d& n = contacts[i].n_C;
    W.col(static_cast<Eigen::Index>(i)) << n.x(), n.y(), r.x() * n.y() - r.y() * n.x();
  }
  return W;
}

/// The object-motion LP: W c = -g_ext, c >= 0, minimise cost^T c.
inline LinearProgram ObjectMotionLp(const Eigen::Vector2d& p_cg,
                                    const std::vector<PlanarContact>& contacts,
                                    const Eigen::Vector3d& g_ext, const Eigen::VectorXd& cost) {
  return LinearProgram{cost, WrenchMatrix(p_cg, contacts), -g_ext};
}

inline Eigen::VectorXd Vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double e : v) out(i++) = e;
  return out;
}

inline Eigen::MatrixXd Mat(std::initializer_list<std::initializer_list<double>> rows) {
  const auto m = static_cast<Eigen::Index>(rows.size());
  const auto n = static_cast<Eigen::Index>(rows.begin()->size());
  Eigen::MatrixXd out(m, n);
  Eigen::Index i = 0;
  for (const auto& row : rows) {
    Eigen::Index j = 0;
    for (double e : row) out(i, j++) = e;
    ++i;
  }
  return out;
}

// Gravity (0, -1) acting through the centre of gravity: g_ext = (f_x, f_y, moment).
inline const Eigen::Vector3d kUnitGravity(0.0, -1.0, 0.0);

// The square of half-side 1 resting on the palm (y = 0) by its two lower vertices; centre (0, 1).
//   r_1 = (-1, 0) - (0, 1) = (-1, -1), n = (0, 1): moment (-1)(1) - (-1)(0) = -1
//   r_2 = ( 1, 0) - (0, 1) = ( 1, -1), n = (0, 1): moment ( 1)(1) - (-1)(0) = +1
// W = [[0, 0], [1, 1], [-1, 1]], b = (0, 1, 0): c_1 + c_2 = 1 and c_2 - c_1 = 0, so
// c = (0.5, 0.5) whatever the cost. Row 0 is zero with b_0 = 0.
inline const Eigen::Vector2d kBlockCentre(0.0, 1.0);
inline std::vector<PlanarContact> BlockOnPalm() {
  return {{{-1.0, 0.0}, {0.0, 1.0}}, {{1.0, 0.0}, {0.0, 1.0}}};
}

// A square of half-side 1 centred at the origin, pinched on all four sides at offset points
// (a pinwheel):
//   left   p = (-1,  0.5), n = ( 1,  0): moment (-1)(0) - (0.5)(1)     = -0.5
//   right  p = ( 1, -0.5), n = (-1,  0): moment ( 1)(0) - (-0.5)(-1)   = -0.5
//   bottom p = ( 0.5, -1), n = ( 0,  1): moment (0.5)(1) - (-1)(0)     = +0.5
//   top    p = (-0.5,  1), n = ( 0, -1): moment (-0.5)(-1) - (1)(0)    = +0.5
// W = [[1, -1, 0, 0], [0, 0, 1, -1], [-0.5, -0.5, 0.5, 0.5]] has rank 3 (det of the first three
// columns is 1) and the strictly positive null vector (1, 1, 1, 1): the wrenches positively span
// R^3 (form closure). Under gravity, W c = (0, 1, 0): c_1 = c_2, c_3 - c_4 = 1, c_1 + c_2 = c_3 +
// c_4, so c = (0.5, 0.5, 1, 0) + t (1, 1, 1, 1), t >= 0: a single vertex at t = 0 and the
// squeeze ray (1, 1, 1, 1).
inline std::vector<PlanarContact> PinwheelPinch() {
  return {{{-1.0, 0.5}, {1.0, 0.0}},
          {{1.0, -0.5}, {-1.0, 0.0}},
          {{0.5, -1.0}, {0.0, 1.0}},
          {{-0.5, 1.0}, {0.0, -1.0}}};
}

// Three contacts whose normals all pass through q = (0.3, 0.7) (object centre at the origin):
// n_1 = (0, 1), n_2 = (0.6, 0.8), n_3 = (-0.6, 0.8), p_i = q - 0.5 n_i. Every moment equals
// q x n_i = -0.7 n_x + 0.3 n_y, so row 2 = -0.7 row 0 + 0.3 row 1 only up to rounding: A has
// rank 2 although no row is zero.
inline std::vector<PlanarContact> ConcurrentNormals() {
  const Eigen::Vector2d q(0.3, 0.7);
  const std::vector<Eigen::Vector2d> normals = {{0.0, 1.0}, {0.6, 0.8}, {-0.6, 0.8}};
  std::vector<PlanarContact> contacts;
  for (const Eigen::Vector2d& n : normals) contacts.push_back({q - 0.5 * n, n});
  return contacts;
}

inline std::vector<LpCase> LpCatalogue() {
  std::vector<LpCase> cases;
  auto add = [&cases](std::string name, LinearProgram lp, LpStatus status, double objective = 0.0,
                      Eigen::VectorXd x = {}, std::vector<int> basis = {}) {
    cases.push_back(
        {std::move(name), std::move(lp), status, objective, std::move(x), std::move(basis)});
  };
  using enum LpStatus;
  const Eigen::Vector2d origin(0.0, 0.0);

  // --- Textbook ----------------------------------------------------------------------------
  // 3 x = 6: x = 2, cost 2 * 2 = 4.
  add("Trivial1x1", {Vec({2.0}), Mat({{3.0}}), Vec({6.0})}, kOptimal, 4.0, Vec({2.0}), {0});
  // 3 x = -6 has only x = -2 < 0.
  add("Trivial1x1Infeasible", {Vec({2.0}), Mat({{3.0}}), Vec({-6.0})}, kInfeasible);
  // x_1 - x_2 = 1: x = (1 + t, t), cost -(1 + t) -> -infinity.
  add("Trivial1x2Unbounded", {Vec({-1.0, 0.0}), Mat({{1.0, -1.0}}), Vec({1.0})}, kUnbounded);

  // Three rows, five columns: e_1, e_2, e_3, a_4 = (1, 1, 0), a_5 = (0, 1, 1), b = (2, 4, 1),
  // cost (1, 2, 3, 1, 1). Eliminating x_1 = 2 - x_4, x_2 = 4 - x_4 - x_5, x_3 = 1 - x_5:
  //   cost = (2 - x_4) + 2 (4 - x_4 - x_5) + 3 (1 - x_5) + x_4 + x_5 = 13 - 2 x_4 - 4 x_5
  // subject to x_4 <= 2, x_5 <= 1, x_4 + x_5 <= 4 (and x_4, x_5 >= 0). Both coefficients are
  // negative and the third bound is slack, so x_4 = 2, x_5 = 1: x = (0, 1, 0, 2, 1), cost 5,
  // basis {1, 3, 4} (x_2, x_4, x_5 > 0: non-degenerate).
  const LinearProgram three_row{
      Vec({1.0, 2.0, 3.0, 1.0, 1.0}),
      Mat({{1.0, 0.0, 0.0, 1.0, 0.0}, {0.0, 1.0, 0.0, 1.0, 1.0}, {0.0, 0.0, 1.0, 0.0, 1.0}}),
      Vec({2.0, 4.0, 1.0})};
  const Eigen::VectorXd three_row_x = Vec({0.0, 1.0, 0.0, 2.0, 1.0});
  add("ThreeRowUnique", three_row, kOptimal, 5.0, three_row_x, {1, 3, 4});
  // The same with rows scaled by 1e6, 1, 1e-6 and the cost by 1e6 (huge and tiny scales): the
  // same x, cost 5e6.
  {
    LinearProgram lp = three_row;
    const Eigen::Vector3d row_scale(1e6, 1.0, 1e-6);
    lp.A_eq = row_scale.asDiagonal() * lp.A_eq;
    lp.b_eq = row_scale.asDiagonal() * lp.b_eq;
    lp.cost *= 1e6;
    add("ThreeRowUniqueBadlyScaled", lp, kOptimal, 5e6, three_row_x, {1, 3, 4});
  }

  // --- Object-motion LPs of real grasps ----------------------------------------------------
  const LinearProgram block =
      ObjectMotionLp(kBlockCentre, BlockOnPalm(), kUnitGravity, Vec({-1.0, -1.0}));
  // c = (0.5, 0.5); cost -(1, 1): -1.
  add("BlockOnPalmMaxForce", block, kOptimal, -1.0, Vec({0.5, 0.5}), {0, 1});
  // cost (3, -1): 1.5 - 0.5 = 1.
  {
    LinearProgram lp = block;
    lp.cost = Vec({3.0, -1.0});
    add("BlockOnPalmMixedCost", lp, kOptimal, 1.0, Vec({0.5, 0.5}), {0, 1});
    lp.cost = Vec({0.0, 0.0});
    add("BlockOnPalmZeroCost", lp, kOptimal, 0.0, Vec({0.5, 0.5}), {0, 1});
    // No load (b = 0): c_1 + c_2 = 0 forces c = 0; the only feasible point, cost 0.
    lp.cost = Vec({-1.0, -1.0});
    lp.b_eq.setZero();
    add("BlockOnPalmUnloaded", lp, kOptimal, 0.0, Vec({0.0, 0.0}));
  }
  // Heavy block (gravity 1e4) : c = (5e3, 5e3), cost -(1, 1): -1e4.
  add("BlockOnPalmHeavy",
      ObjectMotionLp(kBlockCentre, BlockOnPalm(), 1e4 * kUnitGravity, Vec({-1.0, -1.0})), kOptimal,
      -1e4, Vec({5e3, 5e3}), {0, 1});
  // A sideways load (0.1, -1, 0) on the frictionless palm: row 0 of W is zero but b_0 = -0.1.
  add("BlockOnPalmSidewaysLoad",
      ObjectMotionLp(kBlockCentre, BlockOnPalm(), Eigen::Vector3d(0.1, -1.0, 0.0),
                     Vec({-1.0, -1.0})),
      kInfeasible);
  // A pull: one contact on top, p = (0, 2), n = (0, -1), r = (0, 1), moment 0*(-1) - 1*0 = 0.
  // W = (0, -1, 0)^T, b = (0, 1, 0): -c = 1 has no c >= 0.
  add("FrictionlessPull",
      ObjectMotionLp(kBlockCentre, {{{0.0, 2.0}, {0.0, -1.0}}}, kUnitGravity, Vec({-1.0})),
      kInfeasible);
  // The pull plus a horizontal squeeze at mid-height, p = (-1, 1), n = (1, 0) and p = (1, 1),
  // n = (-1, 0) (moments 0): still -c_3 = 1, infeasible, although the squeeze ray (1, 1, 0) has
  // cost -2 < 0 (the problem is also dual infeasible: infeasible must win).
  add("PullWithSqueezeInfeasibleAndDualInfeasible",
      ObjectMotionLp(
          kBlockCentre,
          {{{-1.0, 1.0}, {1.0, 0.0}}, {{1.0, 1.0}, {-1.0, 0.0}}, {{0.0, 2.0}, {0.0, -1.0}}},
          kUnitGravity, Vec({-1.0, -1.0, -1.0})),
      kInfeasible);
  // The same squeeze pair on the palm block: W = [[0, 0, 1, -1], [1, 1, 0, 0], [-1, 1, 0, 0]]
  // (side moments: r = (-1, 0), n = (1, 0): (-1)(0) - (0)(1) = 0; likewise 0 on the right).
  // c = (0.5, 0.5, s, s), s >= 0. Maximising the palm forces only, cost -(1, 1, 0, 0): -1 with
  // any s (not unique; the vertex is s = 0). Maximising all, cost -(1, 1, 1, 1): unbounded.
  {
    std::vector<PlanarContact> contacts = BlockOnPalm();
    contacts.push_back({{-1.0, 1.0}, {1.0, 0.0}});
    contacts.push_back({{1.0, 1.0}, {-1.0, 0.0}});
    add("BlockOnPalmSqueezedPalmForces",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({-1.0, -1.0, 0.0, 0.0})), kOptimal,
        -1.0);
    add("BlockOnPalmSqueezedAllForces",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({-1.0, -1.0, -1.0, -1.0})),
        kUnbounded);
    // Minimising the total force, cost (1, 1, 1, 1): s = 0, c = (0.5, 0.5, 0, 0), cost 1; the
    // vertex is degenerate in the squeeze row (bases {0, 1, 2} and {0, 1, 3}).
    add("BlockOnPalmSqueezedMinForce",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({1.0, 1.0, 1.0, 1.0})), kOptimal,
        1.0, Vec({0.5, 0.5, 0.0, 0.0}));
  }
  // Form closure (the pinwheel): cost -(1, 1, 1, 1) gives -(2 + 4 t) along the ray: unbounded.
  add("FormClosureMaxForceUnbounded",
      ObjectMotionLp(origin, PinwheelPinch(), kUnitGravity, Vec({-1.0, -1.0, -1.0, -1.0})),
      kUnbounded);
  // Cost zero: every feasible c is optimal, cost 0 (the LP's only vertex is t = 0).
  add("FormClosureZeroCost",
      ObjectMotionLp(origin, PinwheelPinch(), kUnitGravity, Vec({0.0, 0.0, 0.0, 0.0})), kOptimal,
      0.0);
  // Cost (1, 1, 1, 1): 2 + 4 t, minimal at t = 0: c = (0.5, 0.5, 1, 0), cost 2, basis {0, 1, 2}.
  add("FormClosureMinForce",
      ObjectMotionLp(origin, PinwheelPinch(), kUnitGravity, Vec({1.0, 1.0, 1.0, 1.0})), kOptimal,
      2.0, Vec({0.5, 0.5, 1.0, 0.0}), {0, 1, 2});
  // Cost (1, 1, 1, -3): t (1 + 1 + 1 - 3) = 0 along the ray, so bounded: 0.5 + 0.5 + 1 = 2 for
  // every t (not unique).
  add("FormClosureRayOfZeroCost",
      ObjectMotionLp(origin, PinwheelPinch(), kUnitGravity, Vec({1.0, 1.0, 1.0, -3.0})), kOptimal,
      2.0);

  // --- Degenerate cases ---------------------------------------------------------------------
  // Duplicate columns: the right palm contact twice. c_1 = 0.5, c_2 + c_3 = 0.5.
  {
    std::vector<PlanarContact> contacts = BlockOnPalm();
    contacts.push_back(contacts[1]);
    // cost (1, 1, 2): all of the right force on the cheaper copy: (0.5, 0.5, 0), cost 1.
    add("DuplicateColumnsCheaperCopy",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({1.0, 1.0, 2.0})), kOptimal, 1.0,
        Vec({0.5, 0.5, 0.0}), {0, 1});
    // cost (1, 1, 1): a tie between the copies, cost 1 for any split.
    add("DuplicateColumnsTie",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({1.0, 1.0, 1.0})), kOptimal, 1.0);
  }
  // A zero column next to the palm block. No basis holds it, so x_3 = 0 at every vertex:
  // cost (-1, -1, 0): -1 at (0.5, 0.5, 0).
  {
    LinearProgram lp = block;
    lp.A_eq.conservativeResize(3, 3);
    lp.A_eq.col(2).setZero();
    lp.cost = Vec({-1.0, -1.0, 0.0});
    add("ZeroColumn", lp, kOptimal, -1.0, Vec({0.5, 0.5, 0.0}), {0, 1});
    // cost -1 on the zero column: x_3 -> infinity costs nothing in A, -x_3 -> -infinity.
    lp.cost = Vec({-1.0, -1.0, -1.0});
    add("ZeroColumnNegativeCost", lp, kUnbounded);
  }
  // Rank-deficient, collinear normals: p = (0.5, 0) with n = (0, 1) and p = (0.5, 2) with
  // n = (0, -1) about the centre (0, 1): moments 0.5 (1) - (-1)(0) = 0.5 and 0.5 (-1) - (1)(0) =
  // -0.5. W = [[0, 0], [1, -1], [0.5, -0.5]]: row 2 = 0.5 row 1.
  {
    const std::vector<PlanarContact> contacts = {{{0.5, 0.0}, {0.0, 1.0}},
                                                 {{0.5, 2.0}, {0.0, -1.0}}};
    // Gravity through the centre needs moment 0 but 0.5 (c_1 - c_2) = 0.5 (c_1 - c_2 = 1): no.
    add("CollinearNormalsGravityInfeasible",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({1.0, 1.0})), kInfeasible);
    // A load along the contacts' line, g_ext = (0, -1, -0.5): c_1 - c_2 = 1. Cost (1, 1):
    // c = (1, 0), cost 1, basis {0} (rank 1).
    const Eigen::Vector3d g_line(0.0, -1.0, -0.5);
    add("CollinearNormalsLoadOnLine",
        ObjectMotionLp(kBlockCentre, contacts, g_line, Vec({1.0, 1.0})), kOptimal, 1.0,
        Vec({1.0, 0.0}), {0});
    // Cost -(1, 1): the squeeze (1, 1) is a ray of cost -2: unbounded.
    add("CollinearNormalsSqueezeUnbounded",
        ObjectMotionLp(kBlockCentre, contacts, g_line, Vec({-1.0, -1.0})), kUnbounded);
    // Cost (1, -1): c_1 - c_2 = 1 for every feasible c: cost 1 (not unique).
    add("CollinearNormalsConstantCost",
        ObjectMotionLp(kBlockCentre, contacts, g_line, Vec({1.0, -1.0})), kOptimal, 1.0);
  }
  // Rank-deficient, concurrent normals through q = (0.3, 0.7) (see ConcurrentNormals()).
  // Forces: (0.6 (c_2 - c_3), c_1 + 0.8 (c_2 + c_3)).
  {
    // Every contact wrench has zero moment about q, but gravity through the centre has moment
    // (0 - q) x (0, -1) = (-0.3)(-1) - (-0.7)(0) = 0.3 about q: infeasible.
    add("ConcurrentNormalsGravityInfeasible",
        ObjectMotionLp(origin, ConcurrentNormals(), kUnitGravity, Vec({1.0, 1.0, 1.0})),
        kInfeasible);
    // A load (0, -1) through q, g_ext = (0, -1, -0.3) (moment about the origin q x (0, -1) =
    // 0.3 (-1) - 0.7 (0)); the moment row then holds for any forces balancing (0, 1), since
    // sum c_i q x n_i = q x (0, 1) = 0.3: c_2 = c_3 = s, c_1 = 1 - 1.6 s, 0 <= s <= 0.625.
    const Eigen::Vector3d g_q(0.0, -1.0, -0.3);
    // Cost (1, 0, 0): 1 - 1.6 s, minimal at s = 0.625: c = (0, 0.625, 0.625), cost 0,
    // basis {1, 2}.
    add("ConcurrentNormalsLoadThroughPoint",
        ObjectMotionLp(origin, ConcurrentNormals(), g_q, Vec({1.0, 0.0, 0.0})), kOptimal, 0.0,
        Vec({0.0, 0.625, 0.625}), {1, 2});
    // Cost (1, 1, 1): 1 + 0.4 s, minimal at s = 0: c = (1, 0, 0), cost 1. A degenerate vertex
    // (one positive force, rank 2): bases {0, 1} and {0, 2} give the same x.
    add("ConcurrentNormalsDegenerateVertex",
        ObjectMotionLp(origin, ConcurrentNormals(), g_q, Vec({1.0, 1.0, 1.0})), kOptimal, 1.0,
        Vec({1.0, 0.0, 0.0}));
  }
  // Rows of zeros: all rows zero with b = 0 leaves min cost^T x over x >= 0.
  add("AllRowsZeroNonNegativeCost",
      {Vec({1.0, 2.0}), Mat({{0.0, 0.0}, {0.0, 0.0}}), Vec({0.0, 0.0})}, kOptimal, 0.0,
      Vec({0.0, 0.0}));
  add("AllRowsZeroNegativeCost", {Vec({1.0, -1.0}), Mat({{0.0, 0.0}, {0.0, 0.0}}), Vec({0.0, 0.0})},
      kUnbounded);
  // A zero row with b = 1e-300 (tiny but not zero): infeasible.
  add("ZeroRowTinyRightHandSide", {Vec({1.0}), Mat({{1.0}, {0.0}}), Vec({1.0, 1e-300})},
      kInfeasible);
  // Nearly parallel columns, 1e-10 apart: the right palm contact and a copy moved in to
  // p = (1 - 1e-10, 0), moment 1 - 1e-10. Row 1: c_1 + c_2 + c_3 = 1; row 2: -c_1 + c_2 +
  // (1 - e) c_3 = 0 with e = 1e-10. Bases: {0, 1}: (0.5, 0.5, 0); {0, 2}: c_3 = 1 / (2 - e),
  // c_1 = (1 - e) / (2 - e); {1, 2}: e c_3 = 1, c_2 = 1 - 1e10 < 0 (infeasible, and
  // ill-conditioned: sigma_min / sigma_max ~ e / 4).
  {
    const double e = 1e-10;
    std::vector<PlanarContact> contacts = BlockOnPalm();
    contacts.push_back({{1.0 - e, 0.0}, {0.0, 1.0}});
    // cost -(1, 1, 1): row 1 makes it -1 at every feasible point.
    add("NearlyParallelColumnsTie",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({-1.0, -1.0, -1.0})), kOptimal,
        -1.0);
    // cost (0, 0, 1): c_3 = 0 at {0, 1}: (0.5, 0.5, 0), cost 0.
    add("NearlyParallelColumnsAvoidCopy",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({0.0, 0.0, 1.0})), kOptimal, 0.0,
        Vec({0.5, 0.5, 0.0}), {0, 1});
    // cost (0, 1, 0): c_2 = 0 at {0, 2}: ((1 - e) / (2 - e), 0, 1 / (2 - e)), cost 0.
    add("NearlyParallelColumnsAvoidOriginal",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({0.0, 1.0, 0.0})), kOptimal, 0.0,
        Vec({(1.0 - e) / (2.0 - e), 0.0, 1.0 / (2.0 - e)}), {0, 2});
    // cost (0, 1, -1): c_2 - c_3 is smallest at {0, 2}: -1 / (2 - e).
    add("NearlyParallelColumnsPreferCopy",
        ObjectMotionLp(kBlockCentre, contacts, kUnitGravity, Vec({0.0, 1.0, -1.0})), kOptimal,
        -1.0 / (2.0 - e), Vec({(1.0 - e) / (2.0 - e), 0.0, 1.0 / (2.0 - e)}), {0, 2});
  }
  // Infeasible and dual infeasible, in the textbook form: x_1 - x_2 = 0 (ray (1, 1, 0) of cost
  // -1), x_3 = -1 (infeasible). The rows in both orders, and with the ray's columns last.
  add("InfeasibleAndDualInfeasible",
      {Vec({-1.0, 0.0, 0.0}), Mat({{1.0, -1.0, 0.0}, {0.0, 0.0, 1.0}}), Vec({0.0, -1.0})},
      kInfeasible);
  add("InfeasibleAndDualInfeasibleRowsSwapped",
      {Vec({-1.0, 0.0, 0.0}), Mat({{0.0, 0.0, 1.0}, {1.0, -1.0, 0.0}}), Vec({-1.0, 0.0})},
      kInfeasible);
  add("InfeasibleAndDualInfeasibleColumnsPermuted",
      {Vec({0.0, -1.0, 0.0}), Mat({{0.0, 1.0, -1.0}, {1.0, 0.0, 0.0}}), Vec({0.0, -1.0})},
      kInfeasible);
  // x_1 + x_2 = -1 (infeasible: a sum of non-negatives) with the free ray x_3 - x_4 = 0 of cost
  // -2 in a second row.
  add("InfeasibleSumWithFreeRay",
      {Vec({0.0, 0.0, -1.0, -1.0}), Mat({{1.0, 1.0, 0.0, 0.0}, {0.0, 0.0, 1.0, -1.0}}),
       Vec({-1.0, 0.0})},
      kInfeasible);
  // Nearly dependent rows, slightly inconsistent: x = 1 and (1 + 1e-6) x = 1 need x = 1 and
  // x = 1 - 1e-6 + ..., 1e-6 apart (far beyond the 1e-9 tolerance): infeasible, whatever the
  // cost. (Clp's primal simplex abandons this one with status 4.)
  add("NearlyDependentRowsInfeasibleMinimise",
      {Vec({1.0}), Mat({{1.0}, {1.0 + 1e-6}}), Vec({1.0, 1.0})}, kInfeasible);
  add("NearlyDependentRowsInfeasibleMaximise",
      {Vec({-1.0}), Mat({{1.0}, {1.0 + 1e-6}}), Vec({1.0, 1.0})}, kInfeasible);
  // ... and 1e-12 apart: consistent within tolerance, x = 1 (to 1e-12), cost -1.
  add("NearlyDependentRowsWithinTolerance",
      {Vec({-1.0}), Mat({{1.0}, {1.0 + 1e-12}}), Vec({1.0, 1.0})}, kOptimal, -1.0, Vec({1.0}), {0});
  // A seeded random LP on which Clp's primal simplex reports "dual infeasible" although no
  // x >= 0 exists (bit-exact constants). Columns 3 and 4 are a and -a, a = (A_02, A_12): the
  // ray x_3 = x_4 has cost 0.702 - 0.956 < 0. Farkas certificate: y = (A_12, -A_02) =
  // (0.9578, -0.2735) is orthogonal to a, and y^T A_0 = 0.7331, y^T A_1 = 0.4969 >= 0 while
  // y^T b = 0.9578 (0.1976) - 0.2735 (0.7026) = -0.00287 < 0: infeasible.
  add("RandomPrimalSaysDualInfeasibleButInfeasible",
      {Vec({-0x1.d0d6ca1899db6p-1, 0x1.8fb28096d043p-3, -0x1.e9403c094fc2cp-1,
            0x1.67880b79882eap-1}),
       Mat({{0x1.0c738fb8c4334p-1, 0x1.659e3d444c69p-1, 0x1.181515e55bf1cp-2,
             -0x1.181515e55bf1cp-2},
            {-0x1.b053fb18a7604p-1, 0x1.42274cab25f2cp-1, 0x1.ea64c41d67766p-1,
             -0x1.ea64c41d67766p-1}}),
       Vec({0x1.94c1ec89fb828p-3, 0x1.67b692637808ep-1})},
      kInfeasible);
  // A seeded random LP, built feasible (b = A x0, x0 >= 0), on which Clp's primal simplex
  // reports "primal infeasible" (bit-exact constants). In exact rational arithmetic the basis
  // {0, 4, 5} gives x_B = (0.07117041144045096, 0.5331279068296437, 0.3782901208901114) > 0 and,
  // with y = B^-T c_B = (-31620.76, 44604.76, 43394.74), reduced costs c - A^T y =
  // (0, 9258.65, 1677.32, 697.12, 0, 0) >= 0: the unique optimum, cost 0.663304296510321. (The
  // duals are ~4e4: the dual problem is ill-conditioned.)
  add("RandomPrimalSaysInfeasibleButFeasible",
      {Vec({0x1.fc05f9e0d5aa3p-1, 0x1.1cfdf4899a345p-1, 0x1.05c3a4002c9ecp-3, 0x1.82b751084b524p-2,
            0x1.b34658e88815ep-2, 0x1.ef75567b91825p-1}),
       Mat({{-0x1.75a544fcaf75p-3, -0x1.f23bdf115165p-2, 0x1.a0f4c02a0fe7cp-1, -0x1.712e3f0ef133p-4,
             -0x1.7295259365a1p-1, 0x1.edbb3f960dad8p-1},
            {-0x1.3cca17cd983cap-1, -0x1.f6d2c95b98254p-1, 0x1.3e1698f5b2b2p-5,
             -0x1.f9063b3cfe2d8p-2, -0x1.04ef30cd9261ap-1, 0x1.eb29728de659cp-2},
            {0x1.01915390c3c76p-1, 0x1.c42b8587a59dp-2, 0x1.079a5736d627ep-1, 0x1.b3696d3a03674p-2,
             -0x1.d1e59451fd6p-9, 0x1.ad6a14d9c1978p-3}}),
       Vec({-0x1.1713c8aac347p-5, -0x1.1306b88c6e791p-3, 0x1.cfc628ff68621p-4})},
      kOptimal, 0.663304296510321,
      Vec({0.07117041144045096, 0.0, 0.0, 0.0, 0.5331279068296437, 0.3782901208901114}), {0, 4, 5});
  return cases;
}

}  // namespace regrasp::mechanics::lp_catalogue
