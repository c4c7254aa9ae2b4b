// kEnumeration (lp.h): every basic solution of the scaled problem, in lexicographic order of
// bases — exact for the small LPs of the mechanics (the object-motion LP has three rows).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "lp_internal.h"
#include "regrasp/base/check.h"

namespace regrasp::mechanics::lp_detail {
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
  using SmallMat =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSmallRows, kMaxSmallRows>;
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
    if (s.A.row(i).minCoeff() >= kBoundingRow * a_max ||
        s.A.row(i).maxCoeff() <= -kBoundingRow * a_max)
      return true;
  }
  return false;
}

}  // namespace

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

}  // namespace regrasp::mechanics::lp_detail
