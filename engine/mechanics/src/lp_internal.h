// The LP layer's shared internals (private to the mechanics library): the scaled problem both
// backends solve, result constructors and the feasibility checks.
//   lp.cc              scaling, validation, the public SolveLp and ToString;
//   lp_enumeration.cc  kEnumeration: every basic solution, exactly;
//   lp_clp.cc          kClp: Clp's simplex, every verdict checked or confirmed.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "regrasp/mechanics/lp.h"

namespace regrasp::mechanics::lp_detail {

// The problem after scaling (STYLE.md: tolerances are stated for this form). Rows of A that were
// zero with b_i == 0 are dropped; x is in the original units because only rows are scaled.
struct ScaledLp {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::VectorXd cost;
  // A zero row of A with b_i != 0: no x satisfies it.
  bool zero_row_infeasible = false;
};

// Rows divided by max(|A_i|, |b_i|), the cost by its largest |entry|.
ScaledLp Scale(const LinearProgram& lp);

LpResult Failed(LpBackend backend, std::string message);
LpResult WithStatus(LpBackend backend, LpStatus status);
// x >= -tol is accepted as feasible; report it as x >= 0 exactly.
void ClampTinyNegatives(Eigen::VectorXd& x);
// kOptimal at x (clamped to x >= 0) with its basis (sorted) and lp's objective.
LpResult Optimal(LpBackend backend, const LinearProgram& lp, Eigen::VectorXd x,
                 std::vector<int> basis);

// Rounding allowance of a computed dot product: a few ulps of the sum of |terms|.
inline constexpr double kRoundingUlps = 64.0 * std::numeric_limits<double>::epsilon();

// |A_i x - b_i| <= tol for every row, up to the rounding of computing A_i x - b_i (which
// matters only when x or the duals are huge).
bool SatisfiesRows(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                   double tol);
// x >= 0 and A x = b, both to tol.
bool IsFeasible(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                double tol);

// The backends, on the scaled problem s of lp (lp itself for the objective in its own units).
LpResult SolveByEnumeration(const LinearProgram& lp, const ScaledLp& s, const LpOptions& options);
LpResult SolveByClp(const LinearProgram& lp, const ScaledLp& s, const LpOptions& options);

}  // namespace regrasp::mechanics::lp_detail
