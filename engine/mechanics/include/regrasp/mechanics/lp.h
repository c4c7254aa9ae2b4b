// Linear programs, backend-neutral (STYLE.md "Solvers behind one description").
//
// Every LP the mechanics needs is written in one standard form,
//     minimise  cost^T x   subject to   A_eq x = b_eq,   x >= 0,
// and solved by SolveLp(), which validates sizes and finiteness first (a malformed problem is a
// bug: REGRASP_DEMAND) and then calls the chosen backend:
//   kClp          COIN-OR Clp's primal simplex — the production path;
//   kEnumeration  exhaustive basis enumeration in double precision with an explicit tolerance —
//                 only for tiny problems (the object-motion LP has 3 rows and a handful of
//                 columns); it is the independent second answer the tests hold Clp to, and
//                 several times faster than Clp there;
//   kAuto         kEnumeration for problems of at most 4 rows and kAutoEnumerationColumns
//                 columns or 3 rows and kAutoEnumerationColumnsThreeRows columns (3 x 3 bases
//                 have a closed form), kClp otherwise — what the planner uses.
//                 LpResult::backend says which one answered.
// The Clp backend checks every verdict (it recomputes x from Clp's basis, checks reduced costs,
// and confirms infeasible/unbounded answers with a phase-1 or dual-simplex solve).
// Expected outcomes (infeasible, unbounded) are statuses, never exceptions.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace regrasp::mechanics {

struct LinearProgram {
  /// n: minimised.
  Eigen::VectorXd cost;
  /// m x n.
  Eigen::MatrixXd A_eq;
  /// m.
  Eigen::VectorXd b_eq;
};

enum class LpStatus {
  kOptimal,
  /// No x >= 0 satisfies A_eq x = b_eq.
  kInfeasible,
  /// Feasible, and the cost decreases without bound along a ray.
  kUnbounded,
  /// The backend gave no proven answer (numerical trouble); `message` says why.
  kFailed,
};

enum class LpBackend { kClp, kEnumeration, kAuto };

/// kAuto enumerates problems up to this many columns.
inline constexpr int kAutoEnumerationColumns = 10;
/// ... and problems of at most three rows up to this many (C(16, 3) = 560 bases).
inline constexpr int kAutoEnumerationColumnsThreeRows = 16;

std::string_view ToString(LpStatus status);
std::string_view ToString(LpBackend backend);

struct LpOptions {
  /// Feasibility tolerance on |A x - b| (absolute, in the units of b, after the problem is
  /// scaled so that max |A_ij| and max |b_i| are at most 1).
  double feasibility_tol = 1e-9;
  /// Optimality tolerance on reduced costs / ray cost.
  double optimality_tol = 1e-9;
  /// kEnumeration refuses problems with more columns than this (C(n, m) bases).
  int max_enumeration_columns = 16;
};

struct LpResult {
  LpStatus status = LpStatus::kFailed;
  LpBackend backend = LpBackend::kClp;
  /// Optimal x (size n) when kOptimal, else empty.
  Eigen::VectorXd x;
  /// cost^T x when kOptimal.
  double objective = 0.0;
  /// Indices of the basic columns of the optimal basis when kOptimal (sorted). Contacts whose
  /// column is non-basic carry no force: in the object-motion LP they break.
  std::vector<int> basis;
  /// Why kFailed (empty otherwise).
  std::string message;
};

[[nodiscard]] LpResult SolveLp(const LinearProgram& lp, LpBackend backend = LpBackend::kClp,
                               const LpOptions& options = {});

}  // namespace regrasp::mechanics
