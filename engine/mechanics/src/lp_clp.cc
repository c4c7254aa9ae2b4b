// kClp (lp.h): Clp's primal simplex on the scaled problem. Every verdict is either checked here
// (x feasible with reduced costs >= 0; an improving ray) or confirmed by a second run (a phase-1
// feasibility solve; the dual simplex), because primal() alone is wrong on rare inputs.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <coin/ClpSimplex.hpp>
#include <coin/CoinFinite.hpp>
#include <coin/CoinMessageHandler.hpp>
#include <limits>
#include <string>
#include <vector>

#include "lp_internal.h"
#include "regrasp/base/check.h"

namespace regrasp::mechanics::lp_detail {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Clp writes through its message handler; this one never prints, whatever the log level.
class SilentMessageHandler final : public CoinMessageHandler {
 public:
  SilentMessageHandler() { setLogLevel(0); }
  int print() override { return 0; }
  CoinMessageHandler* clone() const override { return new SilentMessageHandler(*this); }
};

enum class ClpAlgorithm { kPrimal, kDual };

struct ClpOutcome {
  int status = -1;  // ClpModel::status(): 0 optimal, 1 infeasible, 2 dual infeasible, ...
  int secondary_status = 0;
  VectorXd x;              // status 0
  VectorXd row_duals;      // status 0
  std::vector<int> basis;  // status 0
  VectorXd ray;            // status 2, when Clp offers one
};

// The basic solution of `basis` (x_B solving B x_B = b, the rest 0) if it is feasible to
// tolerance, else `clp_x`. Clp's x comes from its bound-perturbed problem: a degenerate basic
// variable can sit at 1e-9 instead of 0, and where the basis is ill-conditioned (duals ~1e4) that
// shifts the objective by more than 1e-9 while A x = b still holds to 1e-12. Recomputing x from
// the basis gives the vertex itself, as the enumeration backend does.
VectorXd BasicSolution(const ScaledLp& s, const std::vector<int>& basis, const VectorXd& clp_x,
                       const LpOptions& options) {
  VectorXd x = VectorXd::Zero(s.A.cols());
  if (!basis.empty()) {
    MatrixXd B(s.A.rows(), static_cast<Eigen::Index>(basis.size()));
    for (size_t k = 0; k < basis.size(); ++k)
      B.col(static_cast<Eigen::Index>(k)) = s.A.col(basis[k]);
    const VectorXd x_b = B.colPivHouseholderQr().solve(s.b);
    for (size_t k = 0; k < basis.size(); ++k) x(basis[k]) = x_b(static_cast<Eigen::Index>(k));
  }
  return IsFeasible(s.A, s.b, x, options.feasibility_tol) ? x : clp_x;
}

// One fresh model per call: Clp keeps all its state in the model, so concurrent calls are safe.
ClpOutcome RunClp(const ScaledLp& s, const VectorXd& cost, const LpOptions& options,
                  ClpAlgorithm algorithm) {
  const int m = static_cast<int>(s.A.rows());
  const int n = static_cast<int>(s.A.cols());
  std::vector<int> starts(n + 1, 0);
  std::vector<int> row_index;
  std::vector<double> values;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      if (s.A(i, j) != 0.0) {
        row_index.push_back(i);
        values.push_back(s.A(i, j));
      }
    }
    starts[j + 1] = static_cast<int>(values.size());
  }
  const std::vector<double> col_lower(n, 0.0);
  const std::vector<double> col_upper(n, COIN_DBL_MAX);
  const std::vector<double> row_bound(s.b.data(), s.b.data() + m);
  const std::vector<double> objective(cost.data(), cost.data() + n);

  SilentMessageHandler handler;
  ClpSimplex model;
  model.passInMessageHandler(&handler);
  model.setLogLevel(0);
  model.loadProblem(n, m, starts.data(), row_index.data(), values.data(), col_lower.data(),
                    col_upper.data(), objective.data(), row_bound.data(), row_bound.data());
  model.setPrimalTolerance(options.feasibility_tol);
  model.setDualTolerance(options.optimality_tol);
  model.scaling(0);  // the rows are scaled already; Clp's own scaling would re-state the tolerances
  model.setMaximumIterations(1000 + 50 * (m + n));
  if (algorithm == ClpAlgorithm::kPrimal) {
    model.primal();
  } else {
    model.dual();
  }

  ClpOutcome out;
  out.status = model.status();
  out.secondary_status = model.secondaryStatus();
  if (out.status == 0) {
    out.x = Eigen::Map<const VectorXd>(model.primalColumnSolution(), n);
    out.row_duals = Eigen::Map<const VectorXd>(model.dualRowSolution(), m);
    for (int j = 0; j < n; ++j)
      if (model.getColumnStatus(j) == ClpSimplex::basic) out.basis.push_back(j);
    out.x = BasicSolution(s, out.basis, out.x, options);
  } else if (out.status == 2) {
    if (double* ray = model.unboundedRay()) {  // new[]-allocated, ours to delete
      out.ray = Eigen::Map<const VectorXd>(ray, n);
      delete[] ray;
    }
  }
  return out;
}

const char* AlgorithmName(ClpAlgorithm algorithm) {
  return algorithm == ClpAlgorithm::kPrimal ? "primal" : "dual";
}

std::string ClpStatusText(ClpAlgorithm algorithm, const ClpOutcome& o) {
  return std::string(AlgorithmName(algorithm)) + " simplex: status " + std::to_string(o.status) +
         " (secondary " + std::to_string(o.secondary_status) + ")";
}

// What a Clp run establishes, after checking what can be checked cheaply.
enum class ClpVerdict {
  kOptimal,         // x feasible and reduced costs c - A^T y >= 0, both to tolerance (checked)
  kInfeasible,      // claimed; confirmed separately
  kDualInfeasible,  // claimed, or proven by a checked ray
  kInconclusive,
};

ClpVerdict Classify(const ScaledLp& s, const VectorXd& cost, const ClpOutcome& o,
                    const LpOptions& options) {
  switch (o.status) {
    case 0: {
      // Clp's checks are on its internal, perturbed problem; hold its answer to ours.
      const bool primal_ok = IsFeasible(s.A, s.b, o.x, options.feasibility_tol);
      // Reduced costs c - A^T y >= 0 (y: Clp's row duals; for a minimisation Clp's d = c - A^T y).
      const VectorXd reduced_costs = cost - s.A.transpose() * o.row_duals;
      const VectorXd magnitude =
          cost.cwiseAbs() + s.A.cwiseAbs().transpose() * o.row_duals.cwiseAbs();
      const bool dual_ok =
          o.row_duals.allFinite() &&
          (reduced_costs.array() >= -options.optimality_tol - kRoundingUlps * magnitude.array())
              .all();
      return primal_ok && dual_ok ? ClpVerdict::kOptimal : ClpVerdict::kInconclusive;
    }
    case 1:
      return ClpVerdict::kInfeasible;
    case 2:
      return ClpVerdict::kDualInfeasible;
    default:
      return ClpVerdict::kInconclusive;
  }
}

// A ray d >= 0 with A d = 0 and cost^T d < 0 (each to tolerance, for d scaled to sum |d_j| = 1,
// the normalisation the enumeration backend uses) proves unboundedness once the LP is known to
// be feasible.
bool IsImprovingRay(const ScaledLp& s, const VectorXd& cost, const VectorXd& ray,
                    const LpOptions& options) {
  if (ray.size() != s.A.cols() || !ray.allFinite()) return false;
  const double size = ray.cwiseAbs().sum();
  if (size == 0.0) return false;
  const VectorXd d = ray / size;
  return IsFeasible(s.A, VectorXd::Zero(s.A.rows()), d, options.feasibility_tol) &&
         cost.dot(d) < -options.optimality_tol;
}

enum class Feasibility { kFeasible, kInfeasible, kUnknown };

// Phase 1: the same constraints with zero cost, whose only proper outcomes are optimal (a
// checked feasible x) and infeasible. The dual simplex first: from the all-slack basis a zero
// cost is dual feasible, so it is a pure feasibility search.
Feasibility Phase1(const ScaledLp& s, const LpOptions& options, std::string& history) {
  const VectorXd zero = VectorXd::Zero(s.A.cols());
  for (const ClpAlgorithm algorithm : {ClpAlgorithm::kDual, ClpAlgorithm::kPrimal}) {
    const ClpOutcome o = RunClp(s, zero, options, algorithm);
    const ClpVerdict v = Classify(s, zero, o, options);
    if (v == ClpVerdict::kOptimal) return Feasibility::kFeasible;
    if (v == ClpVerdict::kInfeasible) return Feasibility::kInfeasible;
    history += "; phase 1, " + ClpStatusText(algorithm, o);
  }
  return Feasibility::kUnknown;
}

}  // namespace

// Clp's primal simplex, its answer checked and, where it cannot be checked, confirmed by a
// second run. Cases met in testing (lp_catalogue.h): on nearly dependent, slightly inconsistent
// rows primal() abandons (status 4); on some infeasible LPs with an improving ray it reports
// "dual infeasible"; on some feasible LPs it reports "primal infeasible".
LpResult SolveByClp(const LinearProgram& lp, const ScaledLp& s, const LpOptions& options) {
  constexpr LpBackend kBackend = LpBackend::kClp;
  const int n = static_cast<int>(s.A.cols());
  if (s.A.rows() == 0) {
    // No constraint is left: x = 0 is optimal unless some column has negative cost.
    if (s.cost.minCoeff() < -options.optimality_tol)
      return WithStatus(kBackend, LpStatus::kUnbounded);
    return Optimal(kBackend, lp, VectorXd::Zero(n), {});
  }
  auto failed = [&](const std::string& why, const std::string& history) {
    return Failed(kBackend, "Clp gave no proven answer: " + why + " (" + history + ")");
  };
  ClpOutcome o = RunClp(s, s.cost, options, ClpAlgorithm::kPrimal);
  ClpVerdict v = Classify(s, s.cost, o, options);
  std::string history = ClpStatusText(ClpAlgorithm::kPrimal, o);
  bool tried_dual = false;
  if (v == ClpVerdict::kInconclusive) {
    o = RunClp(s, s.cost, options, ClpAlgorithm::kDual);
    v = Classify(s, s.cost, o, options);
    history += "; " + ClpStatusText(ClpAlgorithm::kDual, o);
    tried_dual = true;
  }
  switch (v) {
    case ClpVerdict::kOptimal:
      return Optimal(kBackend, lp, o.x, o.basis);
    case ClpVerdict::kInconclusive:
      return failed("neither simplex proved an answer that passes the checks", history);
    case ClpVerdict::kInfeasible:
    case ClpVerdict::kDualInfeasible:
      break;
  }
  // Both claims turn on whether a feasible x exists: infeasible wins over dual infeasible.
  const Feasibility feasibility = Phase1(s, options, history);
  if (feasibility == Feasibility::kUnknown)
    return failed("phase 1 did not decide feasibility", history);
  if (feasibility == Feasibility::kInfeasible) return WithStatus(kBackend, LpStatus::kInfeasible);
  if (v == ClpVerdict::kDualInfeasible && IsImprovingRay(s, s.cost, o.ray, options))
    return WithStatus(kBackend, LpStatus::kUnbounded);
  // Feasible, but the claim is wrong (infeasible) or uncertified (no usable ray): the other
  // simplex decides between optimal and unbounded.
  if (!tried_dual) {
    o = RunClp(s, s.cost, options, ClpAlgorithm::kDual);
    const ClpVerdict second = Classify(s, s.cost, o, options);
    history += "; " + ClpStatusText(ClpAlgorithm::kDual, o);
    if (second == ClpVerdict::kOptimal) return Optimal(kBackend, lp, o.x, o.basis);
    if (second == ClpVerdict::kDualInfeasible &&
        (v == ClpVerdict::kDualInfeasible || IsImprovingRay(s, s.cost, o.ray, options)))
      return WithStatus(kBackend, LpStatus::kUnbounded);
  } else if (v == ClpVerdict::kDualInfeasible) {
    // Primal was inconclusive, dual says dual infeasible without a usable ray, and the LP is
    // feasible: two independent pieces of evidence.
    return WithStatus(kBackend, LpStatus::kUnbounded);
  }
  return failed("the simplex runs contradict each other", history);
}

}  // namespace regrasp::mechanics::lp_detail
