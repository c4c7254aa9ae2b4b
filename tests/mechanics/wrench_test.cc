#include "regrasp/mechanics/wrench.h"

#include <gtest/gtest.h>

#include "mechanics/mechanics_catalogue.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/grasp.h"

namespace regrasp::mechanics {
namespace {

// Columns (n, r x n) about the centre of gravity, worked by hand for the block on the palm.
TEST(WrenchTest, BlockOnPalmByHand) {
  const auto contacts = std::vector<contact::Contact>{
      testing::At(-1, 0, 0, 1), testing::At(1, 0, 0, 1), testing::At(1, 1.5, -1, 0)};
  const Eigen::Matrix3Xd W = WrenchMatrix(contacts, {0, 1});
  Eigen::Matrix3d expected;
  expected << 0, 0, -1,  //
      1, 1, 0,           //
      -1, 1, 0.5;
  EXPECT_LT((W - expected).norm(), 1e-15);
  EXPECT_EQ(ExternalWrench({0.25, -1}), Eigen::Vector3d(0.25, -1, 0));
}

// J_n on the thesis hand's heptagon grasp: zero for palm contacts and for the other finger's
// joint, and equal to the finite-difference normal velocity of the hand's material point.
TEST(WrenchTest, NormalJacobianMatchesFiniteDifferences) {
  const geometry::Hand hand(geometry::ThesisHand());
  std::vector<geometry::Vec2> hept;
  for (int k = 0; k < 7; ++k)
    hept.push_back(
        {22 * std::cos(2 * geometry::kPi * k / 7), 22 * std::sin(2 * geometry::kPi * k / 7)});
  const geometry::ConvexPolygon object(hept);
  const PlacementResult placed = PlaceGrasp(hand, object, GraspDef{1, 0.0}, 0.05);
  ASSERT_TRUE(placed.ok());
  const contact::ContactFinder finder(object, hand.polygons());
  const auto q = placed.state.joints_rad;
  const auto X_WH = hand.PolygonPoses(q);
  const auto contacts = finder.Find(placed.state.X_WO, X_WH);
  ASSERT_EQ(contacts.size(), 4u);
  const Eigen::MatrixXd J = NormalJacobian(hand, q, contacts);
  ASSERT_EQ(J.rows(), 4);
  ASSERT_EQ(J.cols(), 2);
  constexpr double kH = 1e-6;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const int h = contacts[i].hand_polygon;
    // The material point of polygon h at the contact, in h's frame.
    const geometry::Vec2 p_H = X_WH[h].Inverse() * contacts[i].p_WC;
    for (int k = 0; k < 2; ++k) {
      auto qp = q, qm = q;
      qp[k] += kH;
      qm[k] -= kH;
      const geometry::Vec2 vel =
          (hand.PolygonPoses(qp)[h] * p_H - hand.PolygonPoses(qm)[h] * p_H) / (2 * kH);
      EXPECT_NEAR(J(i, k), geometry::Dot(contacts[i].n_C_W, vel), 1e-6)
          << "contact " << i << " joint " << k;
      if (h == 0 || hand.FingerOfPolygon(h) != k) {
        EXPECT_EQ(J(i, k), 0.0);
      }
    }
  }
  // Closing the right finger (joint 0, CCW) pushes into the object: positive normal velocity.
  for (std::size_t i = 0; i < contacts.size(); ++i)
    if (contacts[i].hand_polygon == 1) {
      EXPECT_GT(J(i, 0), 0.0);
    }
}

// Two-link finger: the distal contact moves with both joints of its finger.
TEST(WrenchTest, NormalJacobianTwoLinkChain) {
  geometry::HandDef def = geometry::ThesisHand();
  geometry::LinkDef l1;
  l1.length = 30;
  l1.polygon = {{0, -2}, {30, -2}, {30, 2}, {0, 2}};
  def.fingers[0].links.push_back(l1);
  const geometry::Hand hand(def);
  const std::vector<double> q = {1.2, 0.4, 2.0};
  contact::Contact c = testing::At(0, 0, 0.6, 0.8);
  c.hand_polygon = 2;  // finger 0, link 1
  const auto X = hand.PolygonPoses(q);
  c.p_WC = X[2] * geometry::Vec2{20, 2};
  const Eigen::MatrixXd J = NormalJacobian(hand, q, std::vector<contact::Contact>{c});
  for (int k = 0; k < 2; ++k) {
    const geometry::Vec2 joint = X[k + 1].translation();
    EXPECT_NEAR(J(0, k), geometry::Dot(c.n_C_W, geometry::Perp(c.p_WC - joint)), 1e-12);
  }
  EXPECT_EQ(J(0, 2), 0.0);
}

}  // namespace
}  // namespace regrasp::mechanics
