#include "regrasp/planner/cf_tree.h"

#include <gtest/gtest.h>

#include "regrasp/geometry/check.h"

namespace regrasp::planner {
namespace {

contact::ContactFormation Cf(int object_vertex) {
  contact::Contact c;
  c.hand_polygon = 1;
  c.object_feature = object_vertex;
  c.hand_feature = 2;
  return contact::ContactFormation::FromContacts(std::vector<contact::Contact>{c}, 7, std::vector<int>{4, 4, 4});
}

CfNode Node(int parent, int vertex, double q0, double x = 0.0) {
  CfNode n;
  n.parent = parent;
  n.cf = Cf(vertex);
  n.grasp = mechanics::GraspCondition::kForceClosure;
  n.state.joints_rad = {q0, 1.0};
  n.state.X_WO = geometry::Pose2(geometry::Vec2{x, 0.0}, 0.0);
  return n;
}

const CfTree::Tolerance kTol{0.05, 0.5};

// Ids, parents, rows and paths of a small hand-built tree.
TEST(CfTreeTest, Bookkeeping) {
  CfTree tree(Node(-1, 0, 0.0), kTol);
  EXPECT_EQ(tree.size(), 1);
  EXPECT_EQ(tree.node(0).row, 0);
  EXPECT_EQ(tree.Add(Node(0, 1, 0.0)), 1);
  EXPECT_EQ(tree.Add(Node(0, 2, 0.0)), 2);
  EXPECT_EQ(tree.Add(Node(2, 3, 0.0)), 3);
  EXPECT_EQ(tree.node(3).row, 2);
  EXPECT_EQ(tree.node(3).parent, 2);
  EXPECT_EQ(tree.Row(1), (std::vector<int>{1, 2}));
  EXPECT_EQ(tree.Row(2), (std::vector<int>{3}));
  EXPECT_TRUE(tree.Row(3).empty());
  EXPECT_EQ(tree.PathFromRoot(3), (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(tree.PathFromRoot(0), (std::vector<int>{0}));
}

// The same CF and grasp at about the same configuration is a duplicate (of the root, an
// ancestor, or a sibling alike); far away, or another grasp condition, it is a new node.
TEST(CfTreeTest, DuplicateDetection) {
  CfTree tree(Node(-1, 0, 0.0), kTol);
  ASSERT_EQ(tree.Add(Node(0, 1, 0.0)), 1);
  EXPECT_EQ(tree.Add(Node(1, 0, 0.04)), -1);        // the root again, joints within 0.05
  EXPECT_EQ(tree.Add(Node(0, 1, 0.01, 0.4)), -1);   // its sibling again, object within 0.5
  EXPECT_EQ(tree.Add(Node(1, 0, 0.2)), 2);          // the root's CF entered 0.2 rad away
  EXPECT_EQ(tree.Add(Node(0, 1, 0.0, 0.6)), 3);     // the object 0.6 away
  CfNode form = Node(0, 1, 0.0);
  form.grasp = mechanics::GraspCondition::kFormClosure;
  EXPECT_EQ(tree.Add(form), 4);
  EXPECT_EQ(tree.Find(Cf(1), mechanics::GraspCondition::kForceClosure), (std::vector<int>{1, 3}));
  EXPECT_TRUE(tree.Find(Cf(5), mechanics::GraspCondition::kForceClosure).empty());
}

// Adding under a parent that does not exist is a bug.
TEST(CfTreeTest, BadParentIsABug) {
  CfTree tree(Node(-1, 0, 0.0), kTol);
  EXPECT_THROW(tree.Add(Node(7, 1, 0.0)), InternalError);
}

}  // namespace
}  // namespace regrasp::planner
