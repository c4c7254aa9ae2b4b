#include "regrasp/planner/inspect.h"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "regrasp/base/check.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/contact_forces.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::planner {
namespace {

// The report of one scene grasp, or false with *problem naming it (`which`) and why it cannot be
// built.
bool Place(const geometry::Hand& hand, const contact::ContactFinder& finder,
           const geometry::Vec2& g_ext_W, const mechanics::GraspDef& grasp, const char* which,
           GraspReport* report, std::string* problem) {
  const mechanics::PlacementResult placed =
      mechanics::PlaceGrasp(hand, finder.object(), grasp, finder.options().epsilon);
  if (!placed.ok()) {
    *problem = std::string(which) + ": " + placed.message;
    return false;
  }
  *report = DescribeState(hand, finder, g_ext_W, placed.state);
  return true;
}

std::string Deg(double rad) {
  std::ostringstream out;
  out << geometry::RadToDeg(rad);
  return out.str();
}

}  // namespace

GraspReport DescribeState(const geometry::Hand& hand, const contact::ContactFinder& finder,
                          const geometry::Vec2& g_ext_W, const mechanics::HandObjectState& state) {
  GraspReport report;
  report.state = state;
  const std::vector<geometry::Pose2> X_WH = hand.PolygonPoses(report.state.joints_rad);
  report.contacts = finder.Find(report.state.X_WO, X_WH);
  report.forces.assign(report.contacts.size(), 0.0);
  // Only touching contacts carry force (contact/contact.h); the others are reported with 0.
  std::vector<contact::Contact> touching;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < report.contacts.size(); ++i)
    if (contact::Touching(report.contacts[i], finder.object().BoundingRadius())) {
      touching.push_back(report.contacts[i]);
      index.push_back(i);
    }
  const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(touching, report.state.X_WO.translation());
  report.grasp = mechanics::ClassifyGrasp(W, g_ext_W, finder.object().BoundingRadius()).condition;
  if (touching.size() <= static_cast<std::size_t>(mechanics::kMaxForceContacts)) {
    if (const auto f = mechanics::MinNormBalancingForces(W, g_ext_W))
      for (std::size_t i = 0; i < touching.size(); ++i)
        report.forces[index[i]] = f->c(static_cast<Eigen::Index>(i));
  }
  std::vector<int> sizes;
  for (const auto& p : hand.polygons()) sizes.push_back(p.size());
  report.cf =
      contact::ContactFormation::FromContacts(report.contacts, finder.object().size(), sizes);
  report.max_penetration =
      contact::MaxPenetration(finder.object(), report.state.X_WO, hand.polygons(), X_WH);
  return report;
}

std::string StepTargetProblem(const geometry::Hand& hand, const std::vector<double>& target) {
  if (static_cast<int>(target.size()) != hand.num_joints())
    return "expected " + std::to_string(hand.num_joints()) + " angles (one per joint), got " +
           std::to_string(target.size());
  for (int k = 0; k < hand.num_joints(); ++k) {
    const geometry::JointRange r = hand.limits(k);
    if (!std::isfinite(target[k]) || !r.Contains(target[k]))
      return "joint " + std::to_string(k) + " = " + Deg(target[k]) +
             " deg is outside its limits [" + Deg(r.lower_rad) + ", " + Deg(r.upper_rad) + "]";
  }
  return {};
}

StepReport StepScene(const Scene& scene, SceneEnd from, const std::vector<double>& target,
                     double max_increment_rad) {
  if (!(max_increment_rad > 0.0 && max_increment_rad <= geometry::DegToRad(kMaxStepIncrementDeg)))
    throw base::InputError("StepScene: the largest increment must be > 0 and <= " +
                           Deg(geometry::DegToRad(kMaxStepIncrementDeg)) + " deg, got " +
                           Deg(max_increment_rad));
  const geometry::Hand hand(scene.hand);
  if (const std::string problem = StepTargetProblem(hand, target); !problem.empty())
    throw base::InputError("StepScene: " + problem);
  const contact::ContactFinder finder(geometry::ConvexPolygon(scene.object), hand.polygons(),
                                      contact::ContactOptions{scene.planner.contact_epsilon});
  const mechanics::GraspDef& grasp = GraspAt(scene, from);
  const mechanics::PlacementResult placed =
      mechanics::PlaceGrasp(hand, finder.object(), grasp, finder.options().epsilon);
  if (!placed.ok()) throw base::InputError(std::string(ToString(from)) + ": " + placed.message);
  mechanics::MotionOptions options;
  options.max_increment_rad = max_increment_rad;
  const mechanics::MotionResult motion =
      mechanics::MoveFingers(hand, finder, scene.g_ext_W, placed.state, target, options);
  StepReport report;
  report.scene = scene.name;
  report.from = from;
  report.target_joints_rad = target;
  report.outcome = motion.outcome;
  report.message = motion.message;
  report.steps = motion.steps;
  report.newton_solves = motion.newton_solves;
  report.ipopt_solves = motion.ipopt_solves;
  report.max_residual = motion.max_residual;
  report.final = DescribeState(hand, finder, scene.g_ext_W, motion.state);
  return report;
}

InspectAttempt TryInspectScene(const Scene& scene) {
  const geometry::Hand hand(scene.hand);
  const contact::ContactFinder finder(geometry::ConvexPolygon(scene.object), hand.polygons(),
                                      contact::ContactOptions{scene.planner.contact_epsilon});
  InspectAttempt attempt;
  attempt.report.scene = scene.name;
  if (Place(hand, finder, scene.g_ext_W, scene.start, "start", &attempt.report.start,
            &attempt.problem))
    Place(hand, finder, scene.g_ext_W, scene.goal, "goal", &attempt.report.goal, &attempt.problem);
  return attempt;
}

InspectReport InspectScene(const Scene& scene) {
  InspectAttempt attempt = TryInspectScene(scene);
  if (!attempt.ok()) throw base::InputError(attempt.problem);
  return std::move(attempt.report);
}

}  // namespace regrasp::planner
