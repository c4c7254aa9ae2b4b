// Ipopt backend of the quasi-static pose solve (pose_solve.h, thesis §3.5): the object pose as
// the minimum of the external force's potential under non-penetration of nearby feature pairs.
//
//   minimise   U(q) = -g_ext . (x, y)           q = (x, y, theta) = X_WO
//   subject to gap_j(q) >= 0                     every candidate feature pair j
//              q within a box around the guess   (reaching it means nothing holds the object)
//
// Candidate pairs (taken at the guess): vertex/edge pairs closer than search_radius whose
// projection parameter is in [-0.05, 1.05], and not those whose vertex lies behind the edge's
// line while another edge of that polygon separates it (with search_radius above a finger's
// thickness, an object vertex on a finger's top face would otherwise be held to the line of its
// underside). Plus the maintained pairs, always.
//
// Derivatives (derived here, checked by tests/mechanics/pose_solve_test.cc against finite
// differences and by Ipopt's derivative checker during development). With t = (x, y), R = R(theta),
// n the unit normal into the object and r = p_WC - t:
//   vertex_edge (object vertex v_O on a fixed hand edge, n = that edge's outward normal):
//     gap = n . (t + R v_O - a_W)         grad = (n, r x n)   hess = [0 0 0; 0 0 0; 0 0 -n.r]
//   edge_vertex (fixed hand vertex h on object edge (a_O, outward normal m_O), n = -R m_O):
//     gap = (R m_O) . (h - t) - m_O . a_O grad = (n, r x n)
//     hess = [0 0 -n_y; 0 0 n_x; -n_y n_x n.r]
// The objective is linear, so the Hessian of the Lagrangian is sum_j lambda_j hess_j: three
// lower-triangle entries, exact and cheap. Exact rather than limited-memory because it is
// trivial here and converges in fewer iterations (6.7 against 9.0 on average over random
// increments of the shipped grasps; both reach the same answers).
//
// theta enters Ipopt as z = s * theta, s = max(1, object radius) (as Newton scales it), so all
// three variables are lengths and the KKT system is unit-free.
//
// Multiplier sign: Ipopt's Lagrangian is f + lambda^T g with g_l = 0, g_u = +inf, so at a
// minimum grad U + sum_j lambda_j grad gap_j = 0 with lambda_j <= 0. grad U = -(g_ext, 0) and
// grad gap_j = W_j, hence W (-lambda) + (g_ext, 0) = 0: the contact forces are c_j = -lambda_j.
//
// After Ipopt: an answer that moved farther than search_radius (where the pair set stops being
// complete) is kLostContact; the active gaps are refined by Gauss-Newton (Refine); an answer that
// still penetrates the true polygons is kFailed.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>
#include <limits>
#include <span>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/pose_solve.h"

namespace regrasp::mechanics {
namespace {

using contact::Contact;
using contact::ContactKind;
using geometry::ConvexPolygon;
using geometry::Pose2;
using geometry::Vec2;

// A candidate's projection onto its edge must fall in this range of the edge parameter, so a
// vertex beyond an edge's end is not held to the edge's infinite line.
constexpr double kProjectionMin = -0.05;
constexpr double kProjectionMax = 1.05;
// Multipliers above this (times |g_ext|) mark a pair as carrying force.
constexpr double kActiveForce = 1e-7;
// A variable this close to its box bound (times the box half-width) is on the box.
constexpr double kOnBox = 1e-6;
// Largest penetration (times the object's scale) an accepted optimum may show.
constexpr double kMaxPenetration = 1e-10;

// A feature pair; point, normal and gap are filled in where it is evaluated.
Contact Pair(int hand_polygon, ContactKind kind, int object_feature, int hand_feature) {
  Contact c;
  c.hand_polygon = hand_polygon;
  c.kind = kind;
  c.object_feature = object_feature;
  c.hand_feature = hand_feature;
  return c;
}

// Whether vertex `v` (W) may be held to the line of `edge` of `polygon_W` (vertices in W): the
// projection falls on the edge, and v is not behind the line while some other edge separates
// it (outside the polygon: v must be on or in front of the line; inside it: the line must be
// the shallowest way out). A pair failing this would pull the vertex across a line it never
// needs to cross.
bool UsablePair(const Vec2& v, std::span<const Vec2> polygon_W, int edge, double radius,
                double tie) {
  const int n = static_cast<int>(polygon_W.size());
  const Vec2& a = polygon_W[edge];
  const Vec2& b = polygon_W[(edge + 1) % n];
  if (!(geometry::PointSegmentDistance(v, a, b) < radius)) return false;
  const double t = geometry::ProjectionParameter(v, a, b);
  if (t < kProjectionMin || t > kProjectionMax) return false;
  double outside = -std::numeric_limits<double>::infinity();
  for (int e = 0; e < n; ++e)
    outside =
        std::max(outside, geometry::SignedDistanceToLine(v, polygon_W[e], polygon_W[(e + 1) % n]));
  return geometry::SignedDistanceToLine(v, a, b) >= std::min(outside, 0.0) - tie;
}

// Every candidate pair at the guess plus the maintained pairs, sorted and unique by features.
std::vector<Contact> CandidatePairs(const PoseProblem& p, const std::vector<Pose2>& X_WH,
                                    double scale) {
  const double tie = 1e-12 * scale;
  std::vector<Contact> pairs;
  const std::vector<Vec2> object_W = p.object->Transformed(p.X_WO_guess);
  for (int h = 0; h < p.hand->num_polygons(); ++h) {
    const std::vector<Vec2> hand_W = p.hand->polygon(h).Transformed(X_WH[h]);
    for (int v = 0; v < static_cast<int>(object_W.size()); ++v)
      for (int e = 0; e < static_cast<int>(hand_W.size()); ++e)
        if (UsablePair(object_W[v], hand_W, e, p.search_radius, tie))
          pairs.push_back(Pair(h, ContactKind::kVertexEdge, v, e));
    for (int v = 0; v < static_cast<int>(hand_W.size()); ++v)
      for (int e = 0; e < static_cast<int>(object_W.size()); ++e)
        if (UsablePair(hand_W[v], object_W, e, p.search_radius, tie))
          pairs.push_back(Pair(h, ContactKind::kEdgeVertex, e, v));
  }
  for (const Contact& m : p.maintained) {
    REGRASP_DEMAND(0 <= m.hand_polygon && m.hand_polygon < p.hand->num_polygons());
    const int hand_size = p.hand->polygon(m.hand_polygon).size();
    REGRASP_DEMAND(0 <= m.object_feature && m.object_feature < p.object->size());
    REGRASP_DEMAND(0 <= m.hand_feature && m.hand_feature < hand_size);
    pairs.push_back(Pair(m.hand_polygon, m.kind, m.object_feature, m.hand_feature));
  }
  std::sort(pairs.begin(), pairs.end(), [](const Contact& a, const Contact& b) {
    return contact::Features(a) < contact::Features(b);
  });
  pairs.erase(std::unique(pairs.begin(), pairs.end(),
                          [](const Contact& a, const Contact& b) {
                            return contact::Features(a) == contact::Features(b);
                          }),
              pairs.end());
  return pairs;
}

// The NLP in Ipopt's callback form. Variables z = (x, y, s * theta).
class PoseNlp final : public Ipopt::TNLP {
 public:
  PoseNlp(const PoseProblem& p, const std::vector<Pose2>& X_WH, const std::vector<Contact>& pairs,
          double scale, double half_box_xy)
      : p_(p), X_WH_(X_WH), pairs_(pairs), scale_(scale), half_box_xy_(half_box_xy) {}

  Pose2 PoseOf(const Ipopt::Number* z) const { return Pose2(Vec2{z[0], z[1]}, z[2] / scale_); }
  double half_box(int i) const { return i < 2 ? half_box_xy_ : scale_ * geometry::kPi / 2.0; }
  double start(int i) const {
    return i == 0   ? p_.X_WO_guess.translation().x
           : i == 1 ? p_.X_WO_guess.translation().y
                    : scale_ * p_.X_WO_guess.angle_rad();
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = 3;
    m = static_cast<Ipopt::Index>(pairs_.size());
    nnz_jac_g = 3 * m;
    nnz_h_lag = 3;  // (2,0), (2,1), (2,2)
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* z_l, Ipopt::Number* z_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    for (int i = 0; i < n; ++i) {
      z_l[i] = start(i) - half_box(i);
      z_u[i] = start(i) + half_box(i);
    }
    for (int j = 0; j < m; ++j) {
      g_l[j] = 0.0;
      g_u[j] = 2e19;  // above nlp_upper_bound_inf (1e19): no upper bound
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_z, Ipopt::Number* z, bool init_bound_mult,
                          Ipopt::Number*, Ipopt::Number*, Ipopt::Index, bool init_lambda,
                          Ipopt::Number*) override {
    if (!init_z || init_bound_mult || init_lambda) return false;
    for (int i = 0; i < n; ++i) z[i] = start(i);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number& f) override {
    f = -(p_.g_ext_W.x * z[0] + p_.g_ext_W.y * z[1]);
    return true;
  }

  bool eval_grad_f(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number* grad) override {
    grad[0] = -p_.g_ext_W.x;
    grad[1] = -p_.g_ext_W.y;
    grad[2] = 0.0;
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    const Pose2 X_WO = PoseOf(z);
    for (int j = 0; j < m; ++j) g[j] = Gap(j, X_WO).gap;
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < 3; ++i) {
          rows[3 * j + i] = j;
          cols[3 * j + i] = i;
        }
      return true;
    }
    const Pose2 X_WO = PoseOf(z);
    for (int j = 0; j < m; ++j) {
      const ContactGap g = Gap(j, X_WO);
      const Vec2 r = g.p_WC - X_WO.translation();
      values[3 * j + 0] = g.n_C_W.x;
      values[3 * j + 1] = g.n_C_W.y;
      values[3 * j + 2] = geometry::Cross(r, g.n_C_W) / scale_;
    }
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number, Ipopt::Index m,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      rows[0] = 2, cols[0] = 0;
      rows[1] = 2, cols[1] = 1;
      rows[2] = 2, cols[2] = 2;
      return true;
    }
    // The objective is linear: only the constraints contribute.
    double h20 = 0.0, h21 = 0.0, h22 = 0.0;
    const Pose2 X_WO = PoseOf(z);
    for (int j = 0; j < m; ++j) {
      const ContactGap g = Gap(j, X_WO);
      const Vec2 r = g.p_WC - X_WO.translation();
      const Vec2& n = g.n_C_W;
      if (pairs_[j].kind == ContactKind::kVertexEdge) {
        h22 -= lambda[j] * geometry::Dot(n, r);
      } else {
        h20 -= lambda[j] * n.y;
        h21 += lambda[j] * n.x;
        h22 += lambda[j] * geometry::Dot(n, r);
      }
    }
    values[0] = h20 / scale_;
    values[1] = h21 / scale_;
    values[2] = h22 / (scale_ * scale_);
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* z,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index m,
                         const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution.assign(z, z + n);
    multipliers.assign(lambda, lambda + m);
  }

  ContactGap Gap(int j, const Pose2& X_WO) const {
    const Contact& c = pairs_[j];
    return EvaluateGap(c, *p_.object, X_WO, p_.hand->polygon(c.hand_polygon),
                       X_WH_[c.hand_polygon]);
  }

  // Filled by the callbacks.
  std::vector<double> solution;
  std::vector<double> multipliers;
  int iterations = 0;

 private:
  const PoseProblem& p_;
  const std::vector<Pose2>& X_WH_;
  const std::vector<Contact>& pairs_;
  const double scale_;
  const double half_box_xy_;
};

std::string_view StatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown Ipopt status";
}

std::string PoseText(const Pose2& X) {
  std::ostringstream out;
  out.precision(10);
  out << "(x " << X.translation().x << ", y " << X.translation().y << ", theta " << X.angle_rad()
      << " rad)";
  return out.str();
}

// An interior-point optimum leaves each active gap at about mu / force, so a lightly loaded
// contact (force 1e-5) sits some 1e-7 off its edge. Gauss-Newton steps on the active gaps close
// them to round-off; the steps are minimum-norm, so directions nothing constrains (x of a block
// on a flat palm) stay where Ipopt left them. The forces then get the minimum-norm correction
// that balances g_ext again at the refined pose. The refinement is kept only if it closes the
// gaps, stays tiny, violates no other pair beyond Ipopt's own residual and keeps every force
// positive.
void Refine(const PoseNlp& nlp, const std::vector<Contact>& pairs, const std::vector<int>& active,
            const Vec2& g_ext, double scale, Pose2* X_WO, std::vector<double>* forces,
            double* residual) {
  if (active.empty()) return;
  const Eigen::Index k = static_cast<Eigen::Index>(active.size());
  auto evaluate = [&](const Eigen::Vector3d& z, Eigen::VectorXd* gaps, Eigen::MatrixXd* jacobian) {
    const Pose2 X = nlp.PoseOf(z.data());
    gaps->resize(k);
    jacobian->resize(k, 3);
    for (Eigen::Index i = 0; i < k; ++i) {
      const ContactGap g = nlp.Gap(active[i], X);
      const Vec2 r = g.p_WC - X.translation();
      (*gaps)[i] = g.gap;
      jacobian->row(i) << g.n_C_W.x, g.n_C_W.y, geometry::Cross(r, g.n_C_W) / scale;
    }
  };
  const Eigen::Vector3d z0(X_WO->translation().x, X_WO->translation().y, scale * X_WO->angle_rad());
  Eigen::Vector3d z = z0;
  Eigen::VectorXd gaps;
  Eigen::MatrixXd J;
  evaluate(z, &gaps, &J);
  const double error0 = gaps.cwiseAbs().maxCoeff();
  double error = error0;
  for (int it = 0; it < 5 && error > 1e-15 * scale; ++it) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-9);
    const Eigen::Vector3d z_try = z - svd.solve(gaps);
    Eigen::VectorXd gaps_try;
    Eigen::MatrixXd J_try;
    evaluate(z_try, &gaps_try, &J_try);
    const double error_try = gaps_try.cwiseAbs().maxCoeff();
    if (!(error_try < error)) break;
    z = z_try;
    gaps = gaps_try;
    J = J_try;
    error = error_try;
  }
  if (!(error < error0) || (z - z0).cwiseAbs().maxCoeff() > 1e-6 * scale) return;
  const Pose2 X_refined = nlp.PoseOf(z.data());
  double residual_refined = 0.0;
  for (std::size_t j = 0; j < pairs.size(); ++j)
    residual_refined = std::max(residual_refined, -nlp.Gap(static_cast<int>(j), X_refined).gap);
  if (residual_refined > std::max(*residual, 1e-13 * scale)) return;
  // Forces: c = c0 + W^+ (-g - W c0) at the refined pose.
  Eigen::Matrix3Xd W(3, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const ContactGap g = nlp.Gap(active[i], X_refined);
    W.col(i) << g.n_C_W.x, g.n_C_W.y, geometry::Cross(g.p_WC - X_refined.translation(), g.n_C_W);
  }
  const Eigen::VectorXd c0 = Eigen::Map<const Eigen::VectorXd>(forces->data(), k);
  const Eigen::Vector3d imbalance = -Eigen::Vector3d(g_ext.x, g_ext.y, 0.0) - W * c0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(W),
                                        Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-9);
  const Eigen::VectorXd c = c0 + svd.solve(imbalance);
  if (!(c.minCoeff() > 0.0)) return;
  *X_WO = X_refined;
  *residual = residual_refined;
  for (Eigen::Index i = 0; i < k; ++i) (*forces)[i] = c[i];
}

// A fresh application per solve, with the pose problem's options: no state shared between
// solves. Initialize("") skips the ipopt.opt file, so the working directory cannot change the
// options. Null when it fails to initialise.
Ipopt::SmartPtr<Ipopt::IpoptApplication> PoseApplication() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");  // no banner
  o.SetStringValue("hessian_approximation", "exact");
  o.SetStringValue("mu_strategy", "adaptive");
  o.SetNumericValue("tol", 1e-12);
  o.SetNumericValue("constr_viol_tol", 1e-11);
  o.SetNumericValue("compl_inf_tol", 1e-11);
  o.SetNumericValue("acceptable_tol", 1e-10);
  o.SetNumericValue("acceptable_constr_viol_tol", 1e-10);
  o.SetNumericValue("acceptable_compl_inf_tol", 1e-10);
  o.SetNumericValue("acceptable_dual_inf_tol", 1e-10);
  // Ipopt relaxes the bounds by 1e-8 by default, which would let contacts penetrate that much.
  o.SetNumericValue("bound_relax_factor", 0.0);
  o.SetIntegerValue("max_iter", 200);
  // The restoration phase could never meet tol 1e-12 at a point of local infeasibility (its dual
  // error stalls near 1e-10), so it would spin to max_iter instead of reporting infeasibility.
  o.SetNumericValue("resto.tol", 1e-8);
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return nullptr;
  return app;
}

// Why the object is not held at the optimum z (pose X_WO), or empty: it ended on the search
// box's edge (or Ipopt's iterates diverged), or it moved farther than the search radius. The
// pair set is complete only near the guess: a pair left out was at least search_radius apart
// there, and no object point moves farther than its farthest vertex (the displacement of a
// rigid motion is affine). An object that moves farther is not held where it was (it tips,
// falls or escapes a squeeze), and the answer could not be trusted anyway.
std::string NotHeld(const PoseProblem& p, const PoseNlp& nlp, const std::vector<double>& z,
                    const Pose2& X_WO, Ipopt::ApplicationReturnStatus status) {
  bool on_box = false;
  for (int i = 0; i < 3; ++i)
    on_box = on_box ||
             std::abs(std::abs(z[i] - nlp.start(i)) - nlp.half_box(i)) <= kOnBox * nlp.half_box(i);
  if (on_box || status == Ipopt::Diverging_Iterates)
    return "object not held: under g_ext it moves to the edge of the search box around the "
           "guess, " +
           PoseText(X_WO) + " (ipopt: " + std::string(StatusName(status)) + ")";
  double moved = 0.0;
  for (const Vec2& v : p.object->vertices())
    moved = std::max(moved, geometry::Distance(X_WO * v, p.X_WO_guess * v));
  if (moved < p.search_radius) return {};
  std::ostringstream out;
  out << "object not held: under g_ext it moves " << moved << ", beyond the search radius "
      << p.search_radius << ", to " << PoseText(X_WO);
  return out.str();
}

// The pairs carrying more than kActiveForce |g| (indices into the pair set) and their forces.
void ActivePairs(const PoseNlp& nlp, std::size_t num_pairs, const Vec2& g_ext_W,
                 std::vector<int>* active, std::vector<double>* forces) {
  const double g_norm = geometry::Norm(g_ext_W);
  const double threshold = kActiveForce * (g_norm > 0.0 ? g_norm : 1.0);
  for (std::size_t j = 0; j < num_pairs; ++j) {
    const double force = -nlp.multipliers[j];  // see the sign convention at the top
    if (force > threshold) {
      active->push_back(static_cast<int>(j));
      forces->push_back(force);
    }
  }
}

}  // namespace

PoseResult SolvePoseIpopt(const PoseProblem& p) {
  REGRASP_DEMAND(p.hand != nullptr && p.object != nullptr);
  REGRASP_DEMAND(p.search_radius >= 0.0);
  PoseResult r;
  r.solver = PoseSolver::kIpopt;
  r.status = PoseStatus::kFailed;
  r.X_WO = p.X_WO_guess;

  const std::vector<Pose2> X_WH = p.hand->PolygonPoses(p.joints_rad);
  const double radius = p.object->BoundingRadius();
  const double scale = std::max(1.0, radius);
  const std::vector<Contact> pairs = CandidatePairs(p, X_WH, scale);
  Ipopt::SmartPtr<PoseNlp> nlp = new PoseNlp(p, X_WH, pairs, scale, p.search_radius + 2.0 * radius);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = PoseApplication();
  if (!Ipopt::IsValid(app)) {
    r.message = "ipopt failed to initialise";
    return r;
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  r.iterations = nlp->iterations;
  if (nlp->solution.size() != 3) {
    r.message = "ipopt: " + std::string(StatusName(status));
    return r;
  }
  const std::vector<double>& z = nlp->solution;
  r.X_WO = nlp->PoseOf(z.data());
  for (const Contact& c : pairs) {
    const ContactGap g =
        EvaluateGap(c, *p.object, r.X_WO, p.hand->polygon(c.hand_polygon), X_WH[c.hand_polygon]);
    r.residual = std::max(r.residual, -g.gap);
  }

  if (status == Ipopt::Infeasible_Problem_Detected) {
    std::ostringstream out;
    out << "infeasible: the hand overlaps the object at every pose near the guess (" << pairs.size()
        << " feature pairs, violation " << r.residual << " left at " << PoseText(r.X_WO) << ")";
    r.message = out.str();
    return r;
  }
  if (std::string why = NotHeld(p, *nlp, z, r.X_WO, status); !why.empty()) {
    r.status = PoseStatus::kLostContact;
    r.message = std::move(why);
    return r;
  }
  if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level) {
    r.message = std::string(StatusName(status));
    return r;
  }
  std::vector<int> active;
  std::vector<double> forces;
  ActivePairs(*nlp, pairs.size(), p.g_ext_W, &active, &forces);
  Refine(*nlp, pairs, active, p.g_ext_W, scale, &r.X_WO, &forces, &r.residual);
  // Safety net for what the pair set approximates (edge lines, projection window).
  const double penetration = contact::MaxPenetration(*p.object, r.X_WO, p.hand->polygons(), X_WH);
  if (penetration > kMaxPenetration * scale) {
    std::ostringstream out;
    out << "the optimum penetrates the hand by " << penetration << " at " << PoseText(r.X_WO)
        << " (a feature pair the search missed)";
    r.message = out.str();
    return r;
  }
  r.status = PoseStatus::kSolved;
  for (std::size_t k = 0; k < active.size(); ++k) {
    Contact c = pairs[active[k]];
    const ContactGap g = nlp->Gap(active[k], r.X_WO);
    c.p_WC = g.p_WC;
    c.n_C_W = g.n_C_W;
    c.gap = g.gap;
    r.active.push_back(c);
    r.forces.push_back(forces[k]);
  }
  return r;
}

}  // namespace regrasp::mechanics
