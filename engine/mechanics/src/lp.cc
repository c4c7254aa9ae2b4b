#include "regrasp/mechanics/lp.h"

#include <coin/ClpSimplex.hpp>
#include <coin/CoinFinite.hpp>
#include <coin/CoinMessageHandler.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::mechanics {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Rank decisions (which rows are independent, whether b lies in their span) count a pivot of
// the column-pivoted QR as zero when it is below this fraction of the largest pivot. Every row
// of the scaled problem has max |entry| = 1, so this is also an absolute level.
constexpr double kRankTol = 1e-10;
// A basis whose |det B| is below this fraction of the product of its column norms is skipped:
// its x_B = B^-1 b would carry no correct digits.
constexpr double kMinBasisConditioning = 1e-12;

// The problem after scaling (STYLE.md: tolerances are stated for this form). Rows of A that were
// zero with b_i == 0 are dropped; x is in the original units because only rows are scaled.
struct ScaledLp {
  MatrixXd A;
  VectorXd b;
  VectorXd cost;
  // A zero row of A with b_i != 0: no x satisfies it.
  bool zero_row_infeasible = false;
};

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

// x >= -tol is accepted as feasible; report it as x >= 0 exactly.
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

// Rounding allowance of a computed dot product: a few ulps of the sum of |terms|.
constexpr double kRoundingUlps = 64.0 * std::numeric_limits<double>::epsilon();

// |A_i x - b_i| <= tol for every row, up to the rounding of computing A_i x - b_i (which
// matters only when x or the duals are huge).
bool SatisfiesRows(const MatrixXd& A, const VectorXd& b, const VectorXd& x, double tol) {
  if (A.rows() == 0) return true;
  if (!x.allFinite()) return false;
  const VectorXd residual = (A * x - b).cwiseAbs();
  const VectorXd magnitude = A.cwiseAbs() * x.cwiseAbs() + b.cwiseAbs();
  return (residual.array() <= tol + kRoundingUlps * magnitude.array()).all();
}

// x >= 0 and A x = b, both to tol.
bool IsFeasible(const MatrixXd& A, const VectorXd& b, const VectorXd& x, double tol) {
  return x.size() == A.cols() && SatisfiesRows(A, b, x, tol) &&
         (x.size() == 0 || x.minCoeff() >= -tol);
}

// ---------------------------------------------------------------------------------------------
// kEnumeration: every basic solution of the scaled problem, in lexicographic order of bases.

// Rows of A that are linearly independent, and whether b lies in their span.
struct RowReduction {
  std::vector<int> rows;  // sorted
  bool consistent = true;
};

RowReduction IndependentRows(const MatrixXd& A, const VectorXd& b) {
  RowReduction red;
  if (A.rows() == 0) return red;
  Eigen::ColPivHouseholderQR<MatrixXd> qr_a(A.transpose());
  qr_a.setThreshold(kRankTol);
  const int rank = static_cast<int>(qr_a.rank());
  const auto& perm = qr_a.colsPermutation().indices();
  red.rows.assign(perm.data(), perm.data() + rank);
  std::sort(red.rows.begin(), red.rows.end());
  MatrixXd Ab(A.rows(), A.cols() + 1);
  Ab << A, b;
  Eigen::ColPivHouseholderQR<MatrixXd> qr_ab(Ab.transpose());
  qr_ab.setThreshold(kRankTol);
  red.consistent = qr_ab.rank() == rank;
  return red;
}

MatrixXd SelectRows(const MatrixXd& A, const std::vector<int>& rows) {
  MatrixXd out(static_cast<Eigen::Index>(rows.size()), A.cols());
  for (size_t k = 0; k < rows.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = A.row(rows[k]);
  return out;
}

VectorXd SelectEntries(const VectorXd& v, const std::vector<int>& rows) {
  VectorXd out(static_cast<Eigen::Index>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) out(static_cast<Eigen::Index>(k)) = v(rows[k]);
  return out;
}

// Advances `cols` (a strictly increasing r-subset of 0..n-1) to the next subset in
// lexicographic order; false after the last one.
bool NextCombination(std::vector<int>& cols, int n) {
  const int r = static_cast<int>(cols.size());
  for (int k = r - 1; k >= 0; --k) {
    if (cols[k] < n - r + k) {
      ++cols[k];
      for (int l = k + 1; l < r; ++l) cols[l] = cols[l - 1] + 1;
      return true;
    }
  }
  return false;
}

struct Vertex {
  bool found = false;
  std::vector<int> basis;
  VectorXd x;
  double cost = 0.0;
};

// The cheapest basic feasible solution of {A x = b, x >= 0}, where A has independent rows
// `red.rows`. A candidate must have x_B >= -tol and satisfy every row of A (not only the
// independent ones) to tol. Costs within tie_tol * (1 + |best|) count as equal and the
// lexicographically smaller basis (the earlier one) is kept, so rounding noise cannot flip the
// choice between the bases of a degenerate vertex.
Vertex CheapestVertex(const MatrixXd& A, const VectorXd& b, const VectorXd& cost,
                      const RowReduction& red, double feasibility_tol, double tie_tol) {
  // The basis loop runs C(n, r) times: keep it free of heap allocation (fixed-capacity
  // matrices for up to kMaxSmallRows rows) and check the rows on the basis columns only.
  constexpr int kMaxSmallRows = 8;
  using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSmallRows, kMaxSmallRows>;
  using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSmallRows, 1>;
  const int n = static_cast<int>(A.cols());
  const int m = static_cast<int>(A.rows());
  const int r = static_cast<int>(red.rows.size());
  REGRASP_DEMAND_MSG(r <= kMaxSmallRows, "enumeration supports at most 8 independent rows");
  const MatrixXd A_r = SelectRows(A, red.rows);
  const VectorXd b_r = SelectEntries(b, red.rows);
  const SmallVec b_small = b_r;
  VectorXd col_norm(n);
  for (int j = 0; j < n; ++j) col_norm(j) = A_r.col(j).norm();
  Vertex best;
  std::vector<int> cols(r);
  for (int k = 0; k < r; ++k) cols[k] = k;
  SmallMat B(r, r);
  do {
    SmallVec x_b(r);
    if (r > 0) {
      double norms = 1.0;
      for (int k = 0; k < r; ++k) {
        B.col(k) = A_r.col(cols[k]);
        norms *= col_norm(cols[k]);
      }
      if (!(norms > 0.0)) continue;
      // The basis is judged by |det B| against the product of its column norms (a scale-free
      // measure of how far from singular it is). Three rows — the object-motion LP — get a
      // closed form (adjugate, rows of B^-1 = cross products / det); others one LU.
      if (r == 3) {
        const Eigen::Vector3d c0 = B.col(0), c1 = B.col(1), c2 = B.col(2);
        const Eigen::Vector3d r0 = c1.cross(c2), r1 = c2.cross(c0), r2 = c0.cross(c1);
        const double det = c0.dot(r0);
        if (!(std::abs(det) >= kMinBasisConditioning * norms)) continue;
        const Eigen::Vector3d rhs = b_small;
        x_b.resize(3);
        x_b << r0.dot(rhs) / det, r1.dot(rhs) / det, r2.dot(rhs) / det;
      } else {
        const Eigen::FullPivLU<SmallMat> lu(B);
        if (!(std::abs(lu.determinant()) >= kMinBasisConditioning * norms)) continue;
        x_b = lu.solve(b_small);
      }
      if (!(x_b.minCoeff() >= -feasibility_tol)) continue;
    }
    // Every original row (also the dependent ones) must hold, on the basis columns alone.
    bool rows_hold = x_b.allFinite();
    for (int i = 0; i < m && rows_hold; ++i) {
      double value = -b(i), magnitude = std::abs(b(i));
      for (int k = 0; k < r; ++k) {
        value += A(i, cols[k]) * x_b(k);
        magnitude += std::abs(A(i, cols[k]) * x_b(k));
      }
      rows_hold = std::abs(value) <= feasibility_tol + kRoundingUlps * magnitude;
    }
    if (!rows_hold) continue;
    double c = 0.0;
    for (int k = 0; k < r; ++k) c += cost(cols[k]) * std::max(0.0, x_b(k));
    if (!best.found || c < best.cost - tie_tol * (1.0 + std::abs(best.cost))) {
      best.found = true;
      best.basis = cols;
      best.x = VectorXd::Zero(n);
      for (int k = 0; k < r; ++k) best.x(cols[k]) = x_b(k);
      ClampTinyNegatives(best.x);
      best.cost = cost.dot(best.x);
    }
  } while (NextCombination(cols, n));
  return best;
}

// True when no ray can be improving, decided from the data alone (the enumeration of the ray
// polytope below would find nothing): a non-negative cost (feasibility problems, residual
// LPs), or a row whose entries all have one sign and are at least kBoundingRow of its largest
// in magnitude — then |a^T d| >= kBoundingRow max|a| 1^T d for d >= 0, far above any
// tolerance on the normalised rays, and the only ray is d = 0 (a row such as sum c = 1 bounds
// the feasible set).
constexpr double kBoundingRow = 1e-6;
bool NoImprovingRay(const ScaledLp& s) {
  // A non-negative cost (zero included) has no ray with cost^T d < 0 for d >= 0.
  if (s.cost.size() == 0 || s.cost.minCoeff() >= 0.0) return true;
  for (Eigen::Index i = 0; i < s.A.rows(); ++i) {
    const double a_max = s.A.row(i).cwiseAbs().maxCoeff();
    if (a_max == 0.0) continue;
    if (s.A.row(i).minCoeff() >= kBoundingRow * a_max || s.A.row(i).maxCoeff() <= -kBoundingRow * a_max) return true;
  }
  return false;
}

LpResult SolveByEnumeration(const LinearProgram& lp, const ScaledLp& s, const LpOptions& options) {
  constexpr LpBackend kBackend = LpBackend::kEnumeration;
  const int n = static_cast<int>(s.A.cols());
  const RowReduction red = IndependentRows(s.A, s.b);
  if (!red.consistent) return WithStatus(kBackend, LpStatus::kInfeasible);
  const Vertex vertex =
      CheapestVertex(s.A, s.b, s.cost, red, options.feasibility_tol, options.optimality_tol);
  if (!vertex.found) return WithStatus(kBackend, LpStatus::kInfeasible);

  // Unbounded iff some ray d >= 0, A d = 0 has cost^T d < 0; normalised by 1^T d = 1 the rays
  // form a polytope whose cheapest vertex decides it.
  if (NoImprovingRay(s)) return Optimal(kBackend, lp, vertex.x, vertex.basis);
  const int m = static_cast<int>(s.A.rows());
  MatrixXd A_ray(m + 1, n);
  for (int i = 0; i < m; ++i) A_ray.row(i) = s.A.row(i) / s.A.row(i).cwiseAbs().maxCoeff();
  A_ray.row(m).setOnes();
  VectorXd b_ray = VectorXd::Zero(m + 1);
  b_ray(m) = 1.0;
  const RowReduction red_ray = IndependentRows(A_ray, b_ray);
  if (red_ray.consistent) {
    const Vertex ray = CheapestVertex(A_ray, b_ray, s.cost, red_ray, options.feasibility_tol,
                                      options.optimality_tol);
    if (ray.found && ray.cost < -options.optimality_tol)
      return WithStatus(kBackend, LpStatus::kUnbounded);
  }
  return Optimal(kBackend, lp, vertex.x, vertex.basis);
}

// ---------------------------------------------------------------------------------------------
// kClp: Clp's primal simplex on the scaled problem. Every verdict is either checked here (x
// feasible with reduced costs >= 0; an improving ray) or confirmed by a second run (a phase-1
// feasibility solve; the dual simplex), because primal() alone is wrong on rare inputs.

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
  VectorXd x;                // status 0
  VectorXd row_duals;        // status 0
  std::vector<int> basis;    // status 0
  VectorXd ray;              // status 2, when Clp offers one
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
      const bool dual_ok = o.row_duals.allFinite() &&
                           (reduced_costs.array() >=
                            -options.optimality_tol - kRoundingUlps * magnitude.array())
                               .all();
      return primal_ok && dual_ok ? ClpVerdict::kOptimal : ClpVerdict::kInconclusive;
    }
    case 1: return ClpVerdict::kInfeasible;
    case 2: return ClpVerdict::kDualInfeasible;
    default: return ClpVerdict::kInconclusive;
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
    case LpStatus::kOptimal: return "optimal";
    case LpStatus::kInfeasible: return "infeasible";
    case LpStatus::kUnbounded: return "unbounded";
    case LpStatus::kFailed: return "failed";
  }
  return "unknown";
}

std::string_view ToString(LpBackend backend) {
  switch (backend) {
    case LpBackend::kClp: return "clp";
    case LpBackend::kEnumeration: return "enumeration";
    case LpBackend::kAuto: return "auto";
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
    case LpBackend::kClp: return SolveByClp(lp, s, options);
    case LpBackend::kEnumeration: return SolveByEnumeration(lp, s, options);
    case LpBackend::kAuto: break;
  }
  REGRASP_DEMAND_MSG(false, "unknown LpBackend " + std::to_string(static_cast<int>(backend)));
  return {};
}

}  // namespace regrasp::mechanics
