#include "regrasp/mechanics/grasp_condition.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "regrasp/base/check.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {
namespace {

// The residual LP: W c + u - v = -g, all >= 0, minimise sum(u + v); its optimum relative to
// |g|_1 (1 when the LP gives no answer).
double BalanceResidual(const Eigen::Matrix3Xd& Ws, const geometry::Vec2& g_ext_W, double g_norm,
                       LpBackend backend) {
  const Eigen::Index n = Ws.cols();
  LinearProgram lp;
  lp.A_eq = Eigen::MatrixXd::Zero(3, n + 6);
  lp.A_eq.block(0, 0, 3, n) = Ws;
  lp.A_eq.block(0, n, 3, 3) = Eigen::Matrix3d::Identity();
  lp.A_eq.block(0, n + 3, 3, 3) = -Eigen::Matrix3d::Identity();
  lp.b_eq = -ExternalWrench(g_ext_W);
  lp.cost = Eigen::VectorXd::Zero(n + 6);
  lp.cost.tail(6).setOnes();
  const LpResult r = SolveLp(lp, backend);
  return r.status == LpStatus::kOptimal ? r.objective / g_norm : 1.0;
}

// rank_ratio: the smallest over the largest singular value of the scaled W (3 or more columns;
// 0 otherwise). A fixed-size SVD for three contacts (no heap allocation), the dynamic one
// otherwise.
double RankRatio(const Eigen::Matrix3Xd& Ws) {
  if (Ws.cols() < 3) return 0.0;
  if (Ws.cols() == 3) {
    const Eigen::Vector3d s =
        Eigen::JacobiSVD<Eigen::Matrix3d>(Eigen::Matrix3d(Ws)).singularValues();
    return s(0) > 0.0 ? s(2) / s(0) : 0.0;
  }
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(Ws).singularValues();
  return s(0) > 0.0 ? s(2) / s(0) : 0.0;
}

// Three contacts of full rank: the balance is unique, c = Ws^-1 (-g), and the tipped ones are
// c +- m Ws^-1 e_theta (m = kTorqueMargin |g|_1): all three non-negative iff c_i >= m
// |(Ws^-1 e_theta)_i| for every i — which also makes c itself feasible, so no LP is needed.
// Otherwise the residual LP says how far from balanced the grasp is.
void ClassifyThree(const Eigen::Matrix3Xd& Ws, const geometry::Vec2& g_ext_W, double g_norm,
                   LpBackend backend, GraspClassification* out) {
  const Eigen::FullPivLU<Eigen::Matrix3d> lu{Eigen::Matrix3d(Ws)};
  const Eigen::Vector3d c = lu.solve(-ExternalWrench(g_ext_W));
  const Eigen::Vector3d t = lu.solve(Eigen::Vector3d(0.0, 0.0, kTorqueMargin * g_norm));
  bool robust = true;
  for (int i = 0; i < 3; ++i) robust = robust && c(i) >= std::abs(t(i));
  if (robust) {
    out->balance_residual = (Ws * c + ExternalWrench(g_ext_W)).cwiseAbs().sum() / g_norm;
    out->condition = out->balance_residual < kBalanceTolerance ? GraspCondition::kForceClosure
                                                               : GraspCondition::kUnstable;
    return;
  }
  if (c.minCoeff() >= 0.0) return;  // balanced, but only on the boundary: residual 0
  out->balance_residual = BalanceResidual(Ws, g_ext_W, g_norm, backend);
}

// Form closure margin: variables (t, s) >= 0, c = t 1 + s; W c = 0, sum c = 1; maximise t.
// Positively spanning R^3 takes at least four wrenches (0 for fewer).
double FormClosureMargin(const Eigen::Matrix3Xd& Ws, LpBackend backend) {
  const Eigen::Index n = Ws.cols();
  if (n < 4) return 0.0;
  LinearProgram lp;
  lp.A_eq = Eigen::MatrixXd::Zero(4, n + 1);
  lp.A_eq.block(0, 0, 3, 1) = Ws.rowwise().sum();
  lp.A_eq.block(0, 1, 3, n) = Ws;
  lp.A_eq(3, 0) = static_cast<double>(n);
  lp.A_eq.block(3, 1, 1, n).setOnes();
  lp.b_eq = Eigen::Vector4d(0, 0, 0, 1);
  lp.cost = Eigen::VectorXd::Zero(n + 1);
  lp.cost(0) = -1.0;
  const LpResult r = SolveLp(lp, backend);
  return r.status == LpStatus::kOptimal ? r.x(0) : 0.0;
}

// Balance of a grasp that is not in form closure: first the plain feasibility LP W c = -g,
// c >= 0 (small: 3 x n); only when that fails, the residual LP W c + u - v = -g, all >= 0,
// minimise sum(u + v), to say by how much. Robustness in the moment: a balance that only
// exists on the boundary (gravity exactly through a pivot, the fingers idle) tips over under
// the smallest torque, so both signs of a torque of kTorqueMargin |g| R must be balanced too.
void ClassifyBalance(const Eigen::Matrix3Xd& Ws, const geometry::Vec2& g_ext_W, double g_norm,
                     LpBackend backend, GraspClassification* out) {
  const Eigen::Index n = Ws.cols();
  const LinearProgram feasibility{Eigen::VectorXd::Zero(n), Ws, -ExternalWrench(g_ext_W)};
  const LpResult r = SolveLp(feasibility, backend);
  if (r.status == LpStatus::kOptimal) {
    out->balance_residual = (Ws * r.x + ExternalWrench(g_ext_W)).cwiseAbs().sum() / g_norm;
    out->condition = out->balance_residual < kBalanceTolerance ? GraspCondition::kForceClosure
                                                               : GraspCondition::kUnstable;
    for (double sign : {1.0, -1.0}) {
      if (out->condition != GraspCondition::kForceClosure) break;
      Eigen::Vector3d b = -ExternalWrench(g_ext_W);
      b(2) += sign * kTorqueMargin * g_norm;
      const LpResult tipped = SolveLp(LinearProgram{Eigen::VectorXd::Zero(n), Ws, b}, backend);
      if (tipped.status != LpStatus::kOptimal) out->condition = GraspCondition::kUnstable;
    }
    return;
  }
  out->balance_residual = BalanceResidual(Ws, g_ext_W, g_norm, backend);
  out->condition = out->balance_residual < kBalanceTolerance ? GraspCondition::kForceClosure
                                                             : GraspCondition::kUnstable;
}

}  // namespace

std::string_view ToString(GraspCondition condition) {
  switch (condition) {
    case GraspCondition::kFormClosure:
      return "form_closure";
    case GraspCondition::kForceClosure:
      return "force_closure";
    case GraspCondition::kUnstable:
      return "unstable";
  }
  return "?";
}

std::optional<GraspCondition> ParseGraspCondition(std::string_view name) {
  for (GraspCondition c :
       {GraspCondition::kFormClosure, GraspCondition::kForceClosure, GraspCondition::kUnstable}) {
    if (ToString(c) == name) return c;
  }
  return std::nullopt;
}

GraspClassification ClassifyGrasp(const Eigen::Matrix3Xd& W, const geometry::Vec2& g_ext_W,
                                  double length_scale, LpBackend backend) {
  REGRASP_DEMAND(length_scale > 0.0 && std::isfinite(length_scale));
  const double g_norm = std::abs(g_ext_W.x) + std::abs(g_ext_W.y);
  REGRASP_DEMAND(g_norm > 0.0);
  GraspClassification out;
  const Eigen::Index n = W.cols();
  if (n == 0) {
    out.balance_residual = 1.0;
    return out;
  }
  Eigen::Matrix3Xd Ws = W;
  Ws.row(2) /= length_scale;
  out.rank_ratio = RankRatio(Ws);
  if (!(out.rank_ratio >
        kRankTolerance)) {  // a direction no contact resists: unstable whatever the LPs would say
    out.balance_residual = 1.0;
    return out;
  }
  if (n == 3) {
    ClassifyThree(Ws, g_ext_W, g_norm, backend, &out);
    return out;
  }
  out.form_closure_margin = FormClosureMargin(Ws, backend);
  if (out.form_closure_margin > kFormClosureMargin) {
    out.condition = GraspCondition::kFormClosure;
    return out;
  }
  ClassifyBalance(Ws, g_ext_W, g_norm, backend, &out);
  return out;
}

}  // namespace regrasp::mechanics
