#include "regrasp/mechanics/lp.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "lp_internal.h"
#include "regrasp/base/check.h"

namespace regrasp::mechanics {
namespace lp_detail {

using Eigen::MatrixXd;
using Eigen::VectorXd;

ScaledLp Scale(const LinearProgram& lp) {
  const int m = static_cast<int>(lp.A_eq.rows());
  const int n = static_cast<int>(lp.A_eq.cols());
  ScaledLp s;
  std::vector<int> kept;
  std::vector<double> row_scale;
  for (int i = 0; i < m; ++i) {
    const double a_max = lp.A_eq.row(i).cwiseAbs().maxCoeff();
    if (a_max == 0.0) {
      if (lp.b_eq(i) != 0.0) s.zero_row_infeasible = true;
      continue;
    }
    // Dividing by max(|A_i|, |b_i|) makes the feasibility tolerance relative to the row's
    // largest coefficient or right-hand side, whichever is larger (lp.h, LpOptions).
    kept.push_back(i);
    row_scale.push_back(std::max(a_max, std::abs(lp.b_eq(i))));
  }
  const int rows = static_cast<int>(kept.size());
  s.A.resize(rows, n);
  s.b.resize(rows);
  for (int k = 0; k < rows; ++k) {
    s.A.row(k) = lp.A_eq.row(kept[k]) / row_scale[k];
    s.b(k) = lp.b_eq(kept[k]) / row_scale[k];
  }
  const double c_max = lp.cost.cwiseAbs().maxCoeff();
  s.cost = c_max > 0.0 ? VectorXd(lp.cost / c_max) : lp.cost;
  return s;
}

LpResult Failed(LpBackend backend, std::string message) {
  LpResult r;
  r.status = LpStatus::kFailed;
  r.backend = backend;
  r.message = std::move(message);
  return r;
}

LpResult WithStatus(LpBackend backend, LpStatus status) {
  LpResult r;
  r.status = status;
  r.backend = backend;
  return r;
}

void ClampTinyNegatives(VectorXd& x) {
  for (Eigen::Index j = 0; j < x.size(); ++j) x(j) = std::max(x(j), 0.0);
}

LpResult Optimal(LpBackend backend, const LinearProgram& lp, VectorXd x, std::vector<int> basis) {
  ClampTinyNegatives(x);
  LpResult r;
  r.status = LpStatus::kOptimal;
  r.backend = backend;
  r.objective = lp.cost.dot(x);
  r.x = std::move(x);
  std::sort(basis.begin(), basis.end());
  r.basis = std::move(basis);
  return r;
}

bool SatisfiesRows(const MatrixXd& A, const VectorXd& b, const VectorXd& x, double tol) {
  if (A.rows() == 0) return true;
  if (!x.allFinite()) return false;
  const VectorXd residual = (A * x - b).cwiseAbs();
  const VectorXd magnitude = A.cwiseAbs() * x.cwiseAbs() + b.cwiseAbs();
  return (residual.array() <= tol + kRoundingUlps * magnitude.array()).all();
}

bool IsFeasible(const MatrixXd& A, const VectorXd& b, const VectorXd& x, double tol) {
  return x.size() == A.cols() && SatisfiesRows(A, b, x, tol) &&
         (x.size() == 0 || x.minCoeff() >= -tol);
}

}  // namespace lp_detail

namespace {

using lp_detail::Failed;
using lp_detail::Scale;
using lp_detail::ScaledLp;
using lp_detail::SolveByClp;
using lp_detail::SolveByEnumeration;
using lp_detail::WithStatus;

void Validate(const LinearProgram& lp, const LpOptions& options) {
  const auto n = lp.cost.size();
  REGRASP_DEMAND_MSG(n >= 1, "an LP needs at least one column");
  REGRASP_DEMAND_MSG(lp.A_eq.rows() >= 1, "an LP needs at least one row");
  REGRASP_DEMAND_MSG(lp.A_eq.cols() == n, "A_eq has " + std::to_string(lp.A_eq.cols()) +
                                              " columns but cost has " + std::to_string(n) +
                                              " entries");
  REGRASP_DEMAND_MSG(lp.b_eq.size() == lp.A_eq.rows(),
                     "A_eq has " + std::to_string(lp.A_eq.rows()) + " rows but b_eq has " +
                         std::to_string(lp.b_eq.size()) + " entries");
  REGRASP_DEMAND_MSG(lp.cost.allFinite(), "cost has a non-finite entry");
  REGRASP_DEMAND_MSG(lp.A_eq.allFinite(), "A_eq has a non-finite entry");
  REGRASP_DEMAND_MSG(lp.b_eq.allFinite(), "b_eq has a non-finite entry");
  REGRASP_DEMAND(std::isfinite(options.feasibility_tol) && options.feasibility_tol > 0.0);
  REGRASP_DEMAND(std::isfinite(options.optimality_tol) && options.optimality_tol > 0.0);
  REGRASP_DEMAND(options.max_enumeration_columns >= 0);
}

}  // namespace

std::string_view ToString(LpStatus status) {
  switch (status) {
    case LpStatus::kOptimal:
      return "optimal";
    case LpStatus::kInfeasible:
      return "infeasible";
    case LpStatus::kUnbounded:
      return "unbounded";
    case LpStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string_view ToString(LpBackend backend) {
  switch (backend) {
    case LpBackend::kClp:
      return "clp";
    case LpBackend::kEnumeration:
      return "enumeration";
    case LpBackend::kAuto:
      return "auto";
  }
  return "unknown";
}

LpResult SolveLp(const LinearProgram& lp, LpBackend backend, const LpOptions& options) {
  Validate(lp, options);
  const int n = static_cast<int>(lp.cost.size());
  if (backend == LpBackend::kAuto)
    backend = (n <= kAutoEnumerationColumns && lp.b_eq.size() <= 4) ||
                      (n <= kAutoEnumerationColumnsThreeRows && lp.b_eq.size() <= 3)
                  ? LpBackend::kEnumeration
                  : LpBackend::kClp;
  if (backend == LpBackend::kEnumeration && n > options.max_enumeration_columns)
    return Failed(backend, "enumeration is limited to " +
                               std::to_string(options.max_enumeration_columns) +
                               " columns (LpOptions::max_enumeration_columns); this LP has " +
                               std::to_string(n));
  const ScaledLp s = Scale(lp);
  if (s.zero_row_infeasible) return WithStatus(backend, LpStatus::kInfeasible);
  switch (backend) {
    case LpBackend::kClp:
      return SolveByClp(lp, s, options);
    case LpBackend::kEnumeration:
      return SolveByEnumeration(lp, s, options);
    case LpBackend::kAuto:
      break;
  }
  REGRASP_DEMAND_MSG(false, "unknown LpBackend " + std::to_string(static_cast<int>(backend)));
  return {};
}

}  // namespace regrasp::mechanics
