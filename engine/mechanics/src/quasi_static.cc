#include "regrasp/mechanics/quasi_static.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "regrasp/geometry/check.h"
#include "regrasp/mechanics/object_motion.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

std::string_view ToString(MotionOutcome outcome) {
  switch (outcome) {
    case MotionOutcome::kReached: return "reached";
    case MotionOutcome::kLostStability: return "lost_stability";
    case MotionOutcome::kInadmissible: return "inadmissible";
    case MotionOutcome::kPoseFailed: return "pose_failed";
    case MotionOutcome::kJointLimit: return "joint_limit";
  }
  return "?";
}

namespace {

}  // namespace

StepResult QuasiStaticStep(const geometry::Hand& hand, const contact::ContactFinder& finder,
                           const geometry::Vec2& g_ext_W, const HandObjectState& from,
                           std::span<const double> q_next_span, const StepOptions& options) {
  const int n = hand.num_joints();
  REGRASP_DEMAND(static_cast<int>(q_next_span.size()) == n);
  const std::vector<double> q_next(q_next_span.begin(), q_next_span.end());
  StepResult result;
  result.state = from;
  if (!hand.WithinLimits(q_next)) {
    result.outcome = MotionOutcome::kJointLimit;
    result.message = "the joint angles leave the joint limits";
    return result;
  }
  const double eps = finder.options().epsilon;
  const std::vector<geometry::Pose2> X_WH = hand.PolygonPoses(from.joints_rad);
  std::vector<contact::Contact> found;
  if (!options.contacts_at_from) found = finder.Find(from.X_WO, X_WH);
  const std::vector<contact::Contact>& contacts = options.contacts_at_from ? *options.contacts_at_from : found;
  const Eigen::Matrix3Xd W = WrenchMatrix(contacts, from.X_WO.translation());
  Eigen::VectorXd dq(n);
  double largest = 0.0;
  for (int k = 0; k < n; ++k) {
    dq(k) = q_next[k] - from.joints_rad[k];
    largest = std::max(largest, std::abs(dq(k)));
  }
  const Eigen::VectorXd normal_velocity = NormalJacobian(hand, from.joints_rad, contacts) * dq;
  const ObjectMotion motion =
      SolveObjectMotion(W, g_ext_W, normal_velocity, options.lp_backend, finder.object().BoundingRadius());
  if (motion.status == MotionStatus::kLosesStability) {
    result.outcome = MotionOutcome::kLostStability;
    result.message = "no non-negative contact forces balance g_ext (the object would fall)";
    return result;
  }
  if (motion.status == MotionStatus::kInadmissible) {
    result.outcome = MotionOutcome::kInadmissible;
    result.message = "the fingers would have to penetrate the object (form closure)";
    return result;
  }
  if (motion.status == MotionStatus::kFailed) {
    result.outcome = MotionOutcome::kPoseFailed;
    result.message = "object motion LP failed: " + motion.lp.message;
    return result;
  }
  PoseProblem problem;
  problem.hand = &hand;
  problem.object = &finder.object();
  problem.joints_rad = q_next;
  // Predictor: the LP's first-order object motion; Newton corrects it.
  problem.X_WO_guess = geometry::Pose2(from.X_WO.translation() + geometry::Vec2{motion.nu(0), motion.nu(1)},
                                       from.X_WO.angle_rad() + motion.nu(2));
  problem.g_ext_W = g_ext_W;
  problem.fallback_on_penetration = options.fallback_on_penetration;
  problem.allow_ipopt = options.allow_ipopt;
  problem.search_radius = std::max(10.0 * eps, 4.0 * largest * finder.object().BoundingRadius());
  for (int i : motion.maintained) problem.maintained.push_back(contacts[i]);
  const PoseResult pose = SolvePose(problem);
  result.solver = pose.solver;
  result.residual = pose.residual;
  if (pose.status == PoseStatus::kLostContact) {
    result.outcome = MotionOutcome::kPoseFailed;
    result.message = "the object is no longer held: " + pose.message;
    return result;
  }
  if (pose.status != PoseStatus::kSolved) {
    result.outcome = MotionOutcome::kPoseFailed;
    result.message = "pose solve failed: " + pose.message;
    return result;
  }
  // Check the new configuration before accepting it.
  const std::vector<geometry::Pose2> X_WH_next = hand.PolygonPoses(q_next);
  const double penetration = contact::MaxPenetration(finder.object(), pose.X_WO, finder.hand_polygons(), X_WH_next);
  std::vector<contact::Contact> after = finder.Find(pose.X_WO, X_WH_next);
  bool kept = true;
  for (const auto& m : problem.maintained)
    kept = kept && std::any_of(after.begin(), after.end(), [&](const auto& c) { return contact::Features(c) == contact::Features(m); });
  if (penetration > eps || !kept) {
    result.outcome = MotionOutcome::kPoseFailed;
    std::ostringstream out;
    out << "the solved pose " << (kept ? "" : "lost a maintained contact and ") << "penetrates by "
        << penetration;
    result.message = out.str();
    return result;
  }
  result.outcome = MotionOutcome::kReached;
  result.state.joints_rad = q_next;
  result.state.X_WO = pose.X_WO;
  result.contacts = std::move(after);
  return result;
}

MotionResult MoveFingers(const geometry::Hand& hand, const contact::ContactFinder& finder,
                         const geometry::Vec2& g_ext_W, const HandObjectState& start,
                         std::span<const double> target, const MotionOptions& options) {
  REGRASP_DEMAND(static_cast<int>(target.size()) == hand.num_joints());
  REGRASP_DEMAND(options.max_increment_rad > 0.0);
  MotionResult result;
  result.state = start;
  if (!hand.WithinLimits(target)) {
    result.outcome = MotionOutcome::kJointLimit;
    result.message = "the target joint angles are outside the joint limits";
    return result;
  }
  const int n = hand.num_joints();
  double span = 0.0;
  for (int k = 0; k < n; ++k) span = std::max(span, std::abs(target[k] - start.joints_rad[k]));
  const int increments = std::max(1, static_cast<int>(std::ceil(span / options.max_increment_rad)));
  REGRASP_DEMAND(increments <= options.max_steps);
  std::vector<contact::Contact> contacts;  // at result.state, from the step that reached it
  for (int step = 1; step <= increments; ++step) {
    // Joint angles on the straight line, computed from the start (no drift).
    std::vector<double> q_next(n);
    const double t = static_cast<double>(step) / increments;
    for (int k = 0; k < n; ++k) q_next[k] = start.joints_rad[k] + t * (target[k] - start.joints_rad[k]);
    StepOptions step_options;
    step_options.lp_backend = options.lp_backend;
    step_options.contacts_at_from = step > 1 ? &contacts : nullptr;
    StepResult r = QuasiStaticStep(hand, finder, g_ext_W, result.state, q_next, step_options);
    if (r.outcome != MotionOutcome::kReached) {
      result.outcome = r.outcome;
      result.message = "at step " + std::to_string(step) + " of " + std::to_string(increments) + ": " + r.message;
      return result;
    }
    (r.solver == PoseSolver::kNewton ? result.newton_solves : result.ipopt_solves)++;
    result.max_residual = std::max(result.max_residual, r.residual);
    result.state = r.state;
    contacts = std::move(r.contacts);
    result.steps = step;
  }
  return result;
}

}  // namespace regrasp::mechanics
