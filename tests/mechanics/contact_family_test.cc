#include "regrasp/mechanics/contact_family.h"

#include <gtest/gtest.h>

#include <cmath>

#include "regrasp/contact/contact_finder.h"

namespace regrasp::mechanics {
namespace {

using geometry::Vec2;

// A square of circumradius 21 resting on edge 0 on the thesis palm (top face y = 0), fingers
// closed: its two palm contacts are object vertices 0 and 1 on the palm's top edge.
struct Square {
  geometry::Hand hand{geometry::ThesisHand()};
  geometry::ConvexPolygon object{[] {
    std::vector<Vec2> v;
    for (int k = 0; k < 4; ++k) {
      const double a = geometry::DegToRad(45.0 + 90.0 * k);
      v.push_back({21 * std::cos(a), 21 * std::sin(a)});
    }
    return v;
  }()};
  contact::ContactFinder finder{object, hand.polygons(), contact::ContactOptions{0.05}};
  HandObjectState start = [this] {
    const PlacementResult r = PlaceGrasp(hand, object, GraspDef{0, 0.0}, 0.05);
    EXPECT_TRUE(r.ok());
    return r.state;
  }();
  std::vector<contact::Contact> PalmContacts() const {
    std::vector<contact::Contact> palm;
    for (const auto& c : finder.Find(start.X_WO, hand.PolygonPoses(start.joints_rad)))
      if (c.hand_polygon == 0) palm.push_back(c);
    return palm;
  }
  std::vector<Pin> JointPins() const {
    return {{PinKind::kJoint, 0, start.joints_rad[0]}, {PinKind::kJoint, 1, start.joints_rad[1]}};
  }
};

const contact::Contact* ContactOnVertex(const std::vector<contact::Contact>& cs, int vertex) {
  for (const auto& c : cs)
    if (c.kind == contact::ContactKind::kVertexEdge && c.object_feature == vertex) return &c;
  return nullptr;
}

// z = (x / R, y / R, theta, q) and back is the identity (R = the square's circumradius 21).
TEST(ContactFamilyTest, CoordinatesRoundTrip) {
  Square sq;
  const ContactFamily family(sq.hand, sq.object, {});
  const Eigen::VectorXd z = family.ToZ(sq.start);
  EXPECT_NEAR(z(0) * 21.0, sq.start.X_WO.translation().x, 1e-12);
  EXPECT_NEAR(z(1) * 21.0, sq.start.X_WO.translation().y, 1e-12);
  const HandObjectState back = family.FromZ(z);
  EXPECT_NEAR(back.X_WO.translation().y, sq.start.X_WO.translation().y, 1e-12);
  EXPECT_NEAR(geometry::WrapAngle(back.X_WO.angle_rad() - sq.start.X_WO.angle_rad()), 0.0, 1e-15);
  EXPECT_EQ(back.joints_rad, sq.start.joints_rad);
}

// At the placed grasp both palm contacts touch and the joint pins hold: every residual is zero
// (gaps within the placement's round-off, 1e-12 R).
TEST(ContactFamilyTest, ResidualVanishesOnTheFamily) {
  Square sq;
  const std::vector<contact::Contact> palm = sq.PalmContacts();
  ASSERT_EQ(palm.size(), 2u);
  const ContactFamily family(sq.hand, sq.object, {palm, sq.JointPins()});
  const Eigen::VectorXd r = family.Residual(family.ToZ(sq.start));
  ASSERT_EQ(r.size(), 4);
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12);
}

// Counting free directions: two palm contacts leave x and both joints free (3 of 5); pinning
// both joints leaves the slide (1); adding an angle pin, redundant with the flat edge, leaves 1.
TEST(ContactFamilyTest, DimensionCountsFreeDirections) {
  Square sq;
  const std::vector<contact::Contact> palm = sq.PalmContacts();
  const ContactFamily free(sq.hand, sq.object, {palm, {}});
  EXPECT_EQ(free.Dimension(free.ToZ(sq.start)), 3);
  EXPECT_FALSE(free.Tangent(free.ToZ(sq.start), nullptr).has_value());
  const ContactFamily slide(sq.hand, sq.object, {palm, sq.JointPins()});
  EXPECT_EQ(slide.Dimension(slide.ToZ(sq.start)), 1);
  std::vector<Pin> pins = sq.JointPins();
  pins.push_back({PinKind::kObjectAngle, 0, sq.start.X_WO.angle_rad()});
  const ContactFamily redundant(sq.hand, sq.object, {palm, pins});
  EXPECT_EQ(redundant.Dimension(redundant.ToZ(sq.start)), 1);
}

// The flat square with its joints pinned slides along the palm: the tangent is +-(1, 0, 0, 0, 0)
// (canonically +x, theta being still), and a step of scaled length 0.1 moves the object by
// 0.1 R = 2.1 in x with y and theta unchanged (hand calculation), residuals below 1e-12.
TEST(ContactFamilyTest, SlideAlongThePalm) {
  Square sq;
  const ContactFamily family(sq.hand, sq.object, {sq.PalmContacts(), sq.JointPins()});
  const Eigen::VectorXd z = family.ToZ(sq.start);
  const auto t = family.Tangent(z, nullptr);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR((*t)(0), 1.0, 1e-9);
  EXPECT_NEAR(t->tail(4).norm(), 0.0, 1e-9);
  const auto minus = family.Tangent(z, nullptr, -1.0);
  ASSERT_TRUE(minus.has_value());
  EXPECT_NEAR((*minus)(0), -1.0, 1e-9);
  const auto next = family.Step(z, *t, 0.1);
  ASSERT_TRUE(next.has_value());
  const HandObjectState s = family.FromZ(*next);
  EXPECT_NEAR(s.X_WO.translation().x - sq.start.X_WO.translation().x, 2.1, 1e-9);
  EXPECT_NEAR(s.X_WO.translation().y, sq.start.X_WO.translation().y, 1e-9);
  EXPECT_NEAR(geometry::WrapAngle(s.X_WO.angle_rad() - sq.start.X_WO.angle_rad()), 0.0, 1e-9);
  EXPECT_LT(family.Residual(*next).cwiseAbs().maxCoeff(), 1e-12);
}

// Rolling about the left palm vertex (its palm x pinned, joints pinned): the tangent turns the
// object (canonically theta increasing, i.e. counter-clockwise, which lifts vertex 0); after a step
// the world position of vertex 1 is where it was (1e-9) and vertex 0 is above the palm by 2 R
// sin(45 deg) sin(dtheta) = the edge length times sin(dtheta) (hand calculation).
TEST(ContactFamilyTest, RollAboutAPalmVertex) {
  Square sq;
  const std::vector<contact::Contact> palm = sq.PalmContacts();
  const contact::Contact* pivot = nullptr;
  for (const auto& c : palm)
    if (pivot == nullptr || (sq.start.X_WO * sq.object.vertex(c.object_feature)).x <
                                (sq.start.X_WO * sq.object.vertex(pivot->object_feature)).x)
      pivot = &c;  // the left-hand palm vertex: a CCW roll about it lifts the other one
  ASSERT_NE(pivot, nullptr);
  const int v = pivot->object_feature;
  const Vec2 p_before = sq.start.X_WO * sq.object.vertex(v);
  std::vector<Pin> pins = sq.JointPins();
  pins.push_back({PinKind::kVertexPalmX, v, p_before.x});
  const ContactFamily family(sq.hand, sq.object, {{*pivot}, pins});
  const Eigen::VectorXd z = family.ToZ(sq.start);
  ASSERT_EQ(family.Dimension(z), 1);
  const auto t = family.Tangent(z, nullptr);
  ASSERT_TRUE(t.has_value());
  EXPECT_GT((*t)(2), 0.5);
  const auto next = family.Step(z, *t, 0.05);
  ASSERT_TRUE(next.has_value());
  const HandObjectState s = family.FromZ(*next);
  const Vec2 p_after = s.X_WO * sq.object.vertex(v);
  EXPECT_NEAR(p_after.x, p_before.x, 1e-9);
  EXPECT_NEAR(p_after.y, p_before.y, 1e-9);
  const double dtheta = geometry::WrapAngle(s.X_WO.angle_rad() - sq.start.X_WO.angle_rad());
  // The centre moves R per radian about a vertex, so theta takes 1/sqrt(2) of the scaled step
  // (to first order; the curvature shortens it by O(h^2)).
  EXPECT_NEAR(dtheta, 0.05 / std::sqrt(2.0), 1e-3);
  const int other = palm[0].object_feature == v ? palm[1].object_feature : palm[0].object_feature;
  const double edge = 2.0 * 21.0 * std::sin(geometry::DegToRad(45.0));
  EXPECT_NEAR((s.X_WO * sq.object.vertex(other)).y, edge * std::sin(dtheta), 1e-9);
  // Landing on the lifted contact brings the curve back to where that vertex touches: the flat
  // pose, theta as at the start (1e-9).
  const auto landed = family.Land(*next, *ContactOnVertex(palm, other));
  ASSERT_TRUE(landed.has_value());
  EXPECT_NEAR(geometry::WrapAngle((*landed)(2) - sq.start.X_WO.angle_rad()), 0.0, 1e-9);
  EXPECT_NEAR(family.Gap(*landed, *ContactOnVertex(palm, other)), 0.0, 1e-9);
}

// Continuation keeps its direction: a tangent oriented along the previous one has a positive
// dot product with it, whatever the canonical sign.
TEST(ContactFamilyTest, TangentFollowsPrevious) {
  Square sq;
  const ContactFamily family(sq.hand, sq.object, {sq.PalmContacts(), sq.JointPins()});
  const Eigen::VectorXd z = family.ToZ(sq.start);
  const auto minus = family.Tangent(z, nullptr, -1.0);
  ASSERT_TRUE(minus.has_value());
  const auto next = family.Step(z, *minus, 0.05);
  ASSERT_TRUE(next.has_value());
  const auto t = family.Tangent(*next, &*minus);
  ASSERT_TRUE(t.has_value());
  EXPECT_GT(t->dot(*minus), 0.999);
}

// The analytic Jacobian (W^T and -J_n for the contacts, the pins' rows) agrees with central
// differences of the residual to 1e-6, at the grasp and at a pose off it, for every contact of
// the grasp (palm and both fingers) and one pin of each kind, on a palm turned by 10 degrees.
TEST(ContactFamilyTest, AnalyticJacobianMatchesDifferences) {
  Square sq;
  geometry::HandDef def = geometry::ThesisHand();
  def.palm.X_WP = geometry::Pose2({3.0, -2.0}, geometry::DegToRad(10.0));
  const geometry::Hand turned(def);
  const std::vector<contact::Contact> all =
      sq.finder.Find(sq.start.X_WO, sq.hand.PolygonPoses(sq.start.joints_rad));
  ASSERT_GE(all.size(), 4u);
  const std::vector<Pin> pins = {
      {PinKind::kJoint, 1, 0.3}, {PinKind::kObjectAngle, 0, 0.1}, {PinKind::kVertexPalmX, 2, 1.5}};
  for (const geometry::Hand* hand : {static_cast<const geometry::Hand*>(&sq.hand), &turned}) {
    const ContactFamily family(*hand, sq.object, {all, pins});
    Eigen::VectorXd z = family.ToZ(sq.start);
    for (int trial = 0; trial < 2; ++trial) {
      const Eigen::MatrixXd a = family.Jacobian(z);
      const Eigen::MatrixXd n = family.NumericJacobian(z);
      ASSERT_EQ(a.rows(), n.rows());
      EXPECT_LT((a - n).cwiseAbs().maxCoeff(), 1e-6) << "analytic\n" << a << "\nnumeric\n" << n;
      z += Eigen::VectorXd::Constant(z.size(), 0.01);
    }
  }
}

}  // namespace
}  // namespace regrasp::mechanics
