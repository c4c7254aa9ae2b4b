#include "regrasp/planner/inspect.h"

#include "regrasp/contact/contact_finder.h"
#include "regrasp/geometry/check.h"
#include "regrasp/mechanics/contact_forces.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::planner {
namespace {

GraspReport Describe(const geometry::Hand& hand, const contact::ContactFinder& finder,
                     const geometry::Vec2& g_ext_W, const mechanics::GraspDef& grasp, const char* which) {
  const mechanics::PlacementResult placed =
      mechanics::PlaceGrasp(hand, finder.object(), grasp, finder.options().epsilon);
  if (!placed.ok()) throw InputError(std::string(which) + ": " + placed.message);
  GraspReport report;
  report.state = placed.state;
  const std::vector<geometry::Pose2> X_WH = hand.PolygonPoses(report.state.joints_rad);
  report.contacts = finder.Find(report.state.X_WO, X_WH);
  report.forces.assign(report.contacts.size(), 0.0);
  const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(report.contacts, report.state.X_WO.translation());
  report.grasp = std::string(mechanics::ToString(
      mechanics::ClassifyGrasp(W, g_ext_W, finder.object().BoundingRadius()).condition));
  if (report.contacts.size() <= static_cast<std::size_t>(mechanics::kMaxForceContacts)) {
    if (const auto f = mechanics::MinNormBalancingForces(W, g_ext_W))
      for (std::size_t i = 0; i < report.contacts.size(); ++i) report.forces[i] = f->c(static_cast<Eigen::Index>(i));
  }
  std::vector<int> sizes;
  for (const auto& p : hand.polygons()) sizes.push_back(p.size());
  report.cf = contact::ContactFormation::FromContacts(report.contacts, finder.object().size(), sizes);
  report.max_penetration =
      contact::MaxPenetration(finder.object(), report.state.X_WO, hand.polygons(), X_WH);
  return report;
}

}  // namespace

InspectReport InspectScene(const Scene& scene) {
  const geometry::Hand hand(scene.hand);
  const contact::ContactFinder finder(geometry::ConvexPolygon(scene.object), hand.polygons(),
                                      contact::ContactOptions{scene.planner.contact_epsilon});
  InspectReport report;
  report.scene = scene.name;
  report.start = Describe(hand, finder, scene.g_ext_W, scene.start, "start");
  report.goal = Describe(hand, finder, scene.g_ext_W, scene.goal, "goal");
  return report;
}

}  // namespace regrasp::planner
