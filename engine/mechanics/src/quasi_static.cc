#include "regrasp/mechanics/quasi_static.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/mechanics/object_motion.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

std::string_view ToString(MotionOutcome outcome) {
  switch (outcome) {
    case MotionOutcome::kReached:
      return "reached";
    case MotionOutcome::kLostStability:
      return "lost_stability";
    case MotionOutcome::kInadmissible:
      return "inadmissible";
    case MotionOutcome::kPoseFailed:
      return "pose_failed";
    case MotionOutcome::kDiscontinuous:
      return "discontinuous";
    case MotionOutcome::kJointLimit:
      return "joint_limit";
  }
  return "?";
}

namespace {

// Continuity (see the header): the solved pose may differ from the first-order prediction by
// kContinuityRel of the predicted motion plus kContinuityAbs of the object's size.
constexpr double kContinuityRel = 0.25;
constexpr double kContinuityAbs = 1e-6;
// Corner switch (below): two candidate contacts whose normals' alignment with the lost
// contact's differs by no more than this (a cosine) are a tie, and nothing is switched.
constexpr double kCornerAlignTie = 1e-6;

// A step's outcome and message, for the early returns below.
StepResult Ended(StepResult result, MotionOutcome outcome, std::string message) {
  result.outcome = outcome;
  result.message = std::move(message);
  return result;
}

// Steps 1-2 (see the header): the object-motion LP for the joint change from `from` to q_next,
// gap-aware — a contact in the epsilon band but apart (gap > 0) resists only once the motion
// has closed its gap, W_i^T nu >= (J_n dq)_i - gap_i (and one that overlaps within epsilon is
// pushed out by its depth). *largest: the largest joint change (rad).
ObjectMotion FirstOrderMotion(const geometry::Hand& hand, const contact::ContactFinder& finder,
                              const geometry::Vec2& g_ext_W, const HandObjectState& from,
                              const std::vector<double>& q_next,
                              const std::vector<contact::Contact>& contacts,
                              const StepOptions& options, double* largest) {
  const int n = hand.num_joints();
  const Eigen::Matrix3Xd W = WrenchMatrix(contacts, from.X_WO.translation());
  Eigen::VectorXd dq(n);
  *largest = 0.0;
  for (int k = 0; k < n; ++k) {
    dq(k) = q_next[k] - from.joints_rad[k];
    *largest = std::max(*largest, std::abs(dq(k)));
  }
  Eigen::VectorXd normal_velocity = NormalJacobian(hand, from.joints_rad, contacts) * dq;
  for (std::size_t i = 0; i < contacts.size(); ++i)
    normal_velocity(static_cast<Eigen::Index>(i)) -= contacts[i].gap;
  return SolveObjectMotion(W, g_ext_W, normal_velocity, options.lp_backend,
                           finder.object().BoundingRadius());
}

// Step 3: the pose at q_next holding the LP's maintained contacts (predicted by its first-order
// motion, corrected by Newton). The LP judges tightness to first order; a contact touching at
// `from` that it called slack may still be held to second order (a finger lying flat: two
// contacts with one normal), so a failed solve is retried keeping every touching contact as
// well (*problem becomes that problem when the retry solves).
PoseResult SolveNextPose(const geometry::Hand& hand, const contact::ContactFinder& finder,
                         const geometry::Vec2& g_ext_W, const HandObjectState& from,
                         const std::vector<double>& q_next,
                         const std::vector<contact::Contact>& contacts, const ObjectMotion& motion,
                         double largest, const StepOptions& options, PoseProblem* problem) {
  const double eps = finder.options().epsilon;
  problem->hand = &hand;
  problem->object = &finder.object();
  problem->joints_rad = q_next;
  problem->X_WO_guess =
      geometry::Pose2(from.X_WO.translation() + geometry::Vec2{motion.nu(0), motion.nu(1)},
                      from.X_WO.angle_rad() + motion.nu(2));
  problem->g_ext_W = g_ext_W;
  problem->fallback_on_penetration = options.fallback_on_penetration;
  problem->allow_ipopt = options.allow_ipopt;
  problem->search_radius = std::max(10.0 * eps, 4.0 * largest * finder.object().BoundingRadius());
  for (int i : motion.maintained) problem->maintained.push_back(contacts[i]);
  PoseResult pose = SolvePose(*problem);
  if (pose.status == PoseStatus::kFailed || pose.status == PoseStatus::kNoConvergence) {
    PoseProblem also = *problem;
    for (std::size_t i = 0; i < contacts.size(); ++i)
      if (contact::Touching(contacts[i], finder.object().BoundingRadius()) &&
          std::find(motion.maintained.begin(), motion.maintained.end(), static_cast<int>(i)) ==
              motion.maintained.end())
        also.maintained.push_back(contacts[i]);
    if (also.maintained.size() > problem->maintained.size()) {
      const PoseResult retry = SolvePose(also);
      if (retry.status == PoseStatus::kSolved) {
        pose = retry;
        *problem = also;
      }
    }
  }
  return pose;
}

// Step 4, continuity: the pose must be the one the object reaches along its motion, not another
// root of the contact equations (e.g. across a balance point the LP did not see). Empty when
// `solved` passes, else why not. length: the object's size (at least 1).
std::string Jump(const HandObjectState& from, const ObjectMotion& motion, const PoseResult& solved,
                 double length) {
  const Eigen::Vector3d& predicted = motion.nu;
  const geometry::Vec2 dp = solved.X_WO.translation() - from.X_WO.translation();
  const double dtheta = geometry::WrapAngle(solved.X_WO.angle_rad() - from.X_WO.angle_rad());
  const double off = std::hypot(dp.x - predicted(0), dp.y - predicted(1)) +
                     length * std::abs(dtheta - predicted(2));
  const double size = std::hypot(predicted(0), predicted(1)) + length * std::abs(predicted(2));
  if (off <= kContinuityRel * size + kContinuityAbs * length) return {};
  std::ostringstream out;
  out << "the solved pose is " << off << " from the first-order motion of size " << size
      << " (a jump to another branch)";
  return out.str();
}

// The maintained contacts (indices into p.maintained) that `at` does not list.
std::vector<std::size_t> LostMaintained(const PoseProblem& p,
                                        const std::vector<contact::Contact>& at) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < p.maintained.size(); ++i)
    if (std::none_of(at.begin(), at.end(), [&](const auto& c) {
          return contact::Features(c) == contact::Features(p.maintained[i]);
        }))
      out.push_back(i);
  return out;
}

// Step 5's corner switch (see the header): each lost contact (indices `gone` into
// problem.maintained) continues as the other polygon's vertex on the adjacent edge at the same
// corner. Of the other kind's contacts in `after` between the same two polygons within epsilon
// of the lost contact's point, the one whose normal is nearest the lost one's (both of the
// corner vertex's edges are candidates; the one facing the other polygon continues the contact);
// two about equally near are a degenerate corner: no switch. The switched problem is solved
// again and must pass continuity, keep its contacts and not penetrate. On success *pose and
// *after are replaced and true is returned.
bool SwitchCorners(const contact::ContactFinder& finder, const HandObjectState& from,
                   const ObjectMotion& motion, const PoseProblem& problem,
                   const std::vector<std::size_t>& gone,
                   const std::vector<geometry::Pose2>& X_WH_next, double length, PoseResult* pose,
                   std::vector<contact::Contact>* after) {
  const double eps = finder.options().epsilon;
  PoseProblem switched = problem;
  for (std::size_t i : gone) {
    const contact::Contact& m = problem.maintained[i];
    const contact::Contact* best = nullptr;
    double align_best = -2.0, align_second = -2.0;
    for (const auto& c : *after) {
      if (c.hand_polygon != m.hand_polygon || c.kind == m.kind ||
          geometry::Distance(c.p_WC, m.p_WC) > eps)
        continue;
      const double align = geometry::Dot(c.n_C_W, m.n_C_W);
      if (align > align_best) {
        align_second = align_best;
        align_best = align;
        best = &c;
      } else if (align > align_second) {
        align_second = align;
      }
    }
    if (best == nullptr || align_best - align_second <= kCornerAlignTie) return false;
    switched.maintained[i] = *best;
  }
  const PoseResult again = SolvePose(switched);
  if (again.status != PoseStatus::kSolved || !Jump(from, motion, again, length).empty())
    return false;
  std::vector<contact::Contact> at = finder.Find(again.X_WO, X_WH_next);
  if (!LostMaintained(switched, at).empty() ||
      contact::MaxPenetration(finder.object(), again.X_WO, finder.hand_polygons(), X_WH_next) > eps)
    return false;
  *pose = again;
  *after = std::move(at);
  return true;
}

}  // namespace

StepResult QuasiStaticStep(const geometry::Hand& hand, const contact::ContactFinder& finder,
                           const geometry::Vec2& g_ext_W, const HandObjectState& from,
                           std::span<const double> q_next_span, const StepOptions& options) {
  const int n = hand.num_joints();
  REGRASP_DEMAND(static_cast<int>(q_next_span.size()) == n);
  const std::vector<double> q_next(q_next_span.begin(), q_next_span.end());
  StepResult result;
  result.state = from;
  if (!hand.WithinLimits(q_next))
    return Ended(std::move(result), MotionOutcome::kJointLimit,
                 "the joint angles leave the joint limits");
  const double eps = finder.options().epsilon;
  std::vector<contact::Contact> found;
  if (!options.contacts_at_from) found = finder.Find(from.X_WO, hand.PolygonPoses(from.joints_rad));
  const std::vector<contact::Contact>& contacts =
      options.contacts_at_from ? *options.contacts_at_from : found;
  double largest = 0.0;
  const ObjectMotion motion =
      FirstOrderMotion(hand, finder, g_ext_W, from, q_next, contacts, options, &largest);
  if (motion.status == MotionStatus::kLosesStability)
    return Ended(std::move(result), MotionOutcome::kLostStability,
                 "no non-negative contact forces balance g_ext (the object would fall)");
  if (motion.status == MotionStatus::kInadmissible)
    return Ended(std::move(result), MotionOutcome::kInadmissible,
                 "the fingers would have to penetrate the object (form closure)");
  if (motion.status == MotionStatus::kFailed)
    return Ended(std::move(result), MotionOutcome::kPoseFailed,
                 "object motion LP failed: " + motion.lp.message);
  PoseProblem problem;
  PoseResult pose = SolveNextPose(hand, finder, g_ext_W, from, q_next, contacts, motion, largest,
                                  options, &problem);
  result.solver = pose.solver;
  result.residual = pose.residual;
  if (pose.status == PoseStatus::kLostContact)
    return Ended(std::move(result), MotionOutcome::kPoseFailed,
                 "the object is no longer held: " + pose.message);
  if (pose.status != PoseStatus::kSolved)
    return Ended(std::move(result), MotionOutcome::kPoseFailed,
                 "pose solve failed: " + pose.message);
  const double length = std::max(1.0, finder.object().BoundingRadius());
  if (std::string why = Jump(from, motion, pose, length); !why.empty())
    return Ended(std::move(result), MotionOutcome::kDiscontinuous, std::move(why));
  // Step 5: check the new configuration before accepting it.
  const std::vector<geometry::Pose2> X_WH_next = hand.PolygonPoses(q_next);
  std::vector<contact::Contact> after = finder.Find(pose.X_WO, X_WH_next);
  std::vector<std::size_t> gone = LostMaintained(problem, after);
  if (!gone.empty() &&
      SwitchCorners(finder, from, motion, problem, gone, X_WH_next, length, &pose, &after)) {
    result.solver = pose.solver;
    result.residual = pose.residual;
    gone.clear();
  }
  const double penetration =
      contact::MaxPenetration(finder.object(), pose.X_WO, finder.hand_polygons(), X_WH_next);
  const bool kept = gone.empty();
  if (penetration > eps || !kept) {
    std::ostringstream out;
    out << "the solved pose " << (kept ? "" : "lost a maintained contact and ") << "penetrates by "
        << penetration;
    return Ended(std::move(result), MotionOutcome::kPoseFailed, out.str());
  }
  result.outcome = MotionOutcome::kReached;
  result.state.joints_rad = q_next;
  result.state.X_WO = pose.X_WO;
  result.contacts = std::move(after);
  return result;
}

namespace {

// One increment of MoveFingers: QuasiStaticStep, and when its pose fails or leaves the
// first-order motion, the same increment in two halves (recursively, down to 1/2^depth).
StepResult SubdividedStep(const geometry::Hand& hand, const contact::ContactFinder& finder,
                          const geometry::Vec2& g_ext_W, const HandObjectState& from,
                          const std::vector<double>& q_next, const StepOptions& options, int depth,
                          MotionResult* totals) {
  StepResult r = QuasiStaticStep(hand, finder, g_ext_W, from, q_next, options);
  const bool retry =
      r.outcome == MotionOutcome::kPoseFailed || r.outcome == MotionOutcome::kDiscontinuous;
  if (r.outcome == MotionOutcome::kReached || !retry || depth == 0) {
    if (r.outcome == MotionOutcome::kReached) {
      (r.solver == PoseSolver::kNewton ? totals->newton_solves : totals->ipopt_solves)++;
      totals->max_residual = std::max(totals->max_residual, r.residual);
    }
    return r;
  }
  std::vector<double> q_mid(q_next.size());
  for (std::size_t k = 0; k < q_next.size(); ++k) q_mid[k] = 0.5 * (from.joints_rad[k] + q_next[k]);
  StepResult half = SubdividedStep(hand, finder, g_ext_W, from, q_mid, options, depth - 1, totals);
  if (half.outcome != MotionOutcome::kReached) return half;
  StepOptions second = options;
  second.contacts_at_from = &half.contacts;
  return SubdividedStep(hand, finder, g_ext_W, half.state, q_next, second, depth - 1, totals);
}

// MoveFingers halves a failing increment at most this many times (1/64 of it).
constexpr int kMaxSubdivisions = 6;

}  // namespace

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
    for (int k = 0; k < n; ++k)
      q_next[k] = start.joints_rad[k] + t * (target[k] - start.joints_rad[k]);
    StepOptions step_options;
    step_options.lp_backend = options.lp_backend;
    step_options.allow_ipopt = options.allow_ipopt;
    step_options.contacts_at_from = step > 1 ? &contacts : nullptr;
    StepResult r = SubdividedStep(hand, finder, g_ext_W, result.state, q_next, step_options,
                                  kMaxSubdivisions, &result);
    if (r.outcome != MotionOutcome::kReached) {
      result.outcome = r.outcome;
      result.message = "at step " + std::to_string(step) + " of " + std::to_string(increments) +
                       ": " + r.message;
      return result;
    }
    result.state = r.state;
    contacts = std::move(r.contacts);
    result.steps = step;
  }
  return result;
}

}  // namespace regrasp::mechanics
