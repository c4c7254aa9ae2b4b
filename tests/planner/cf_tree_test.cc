#include "regrasp/planner/cf_tree.h"

#include <gtest/gtest.h>

#include "regrasp/base/check.h"

namespace regrasp::planner {
namespace {

contact::ContactFormation Cf(int object_vertex) {
  contact::Contact c;
  c.hand_polygon = 1;
  c.object_feature = object_vertex;
  c.hand_feature = 2;
  return contact::ContactFormation::FromContacts(std::vector<contact::Contact>{c}, 7,
                                                 std::vector<int>{4, 4, 4});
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
  EXPECT_EQ(tree.Add(Node(1, 0, 0.04)), -1);       // the root again, joints within 0.05
  EXPECT_EQ(tree.Add(Node(0, 1, 0.01, 0.4)), -1);  // its sibling again, object within 0.5
  EXPECT_EQ(tree.Add(Node(1, 0, 0.2)), 2);         // the root's CF entered 0.2 rad away
  EXPECT_EQ(tree.Add(Node(0, 1, 0.0, 0.6)), 3);    // the object 0.6 away
  CfNode form = Node(0, 1, 0.0);
  form.grasp = mechanics::GraspCondition::kFormClosure;
  EXPECT_EQ(tree.Add(form), 4);
  EXPECT_EQ(tree.Find(Cf(1), mechanics::GraspCondition::kForceClosure), (std::vector<int>{1, 3}));
  EXPECT_TRUE(tree.Find(Cf(5), mechanics::GraspCondition::kForceClosure).empty());
}

// A state labelled by one number (joint 0), for following states through Stitch.
mechanics::HandObjectState S(double q0) {
  mechanics::HandObjectState s;
  s.joints_rad = {q0, 0.0};
  return s;
}

// Stitching hand-made trees: start root 0 -> node 1 (segment 1, 2) -> node 2 (segment 3);
// line 4, 5; goal root 9 <- node 1 (segment 8, 7, 6 from the root's side) <- node 2 (segment 5).
// The plan runs 0 1 2 3 4 5, then the goal side reversed: 6 7 8 9.
TEST(CfTreeTest, StitchFollowsStartDownAndGoalUpReversed) {
  CfNode root = Node(-1, 0, 0.0);
  root.state = S(0);
  CfTree start(root, kTol);
  CfNode n1 = Node(0, 1, 0.0);
  n1.state = S(2);
  n1.segment = {S(1), S(2)};
  ASSERT_EQ(start.Add(n1), 1);
  CfNode n2 = Node(1, 2, 0.0);
  n2.state = S(3);
  n2.segment = {S(3)};
  ASSERT_EQ(start.Add(n2), 2);
  CfNode groot = Node(-1, 0, 0.0);
  groot.state = S(9);
  CfTree goal(groot, kTol);
  CfNode g1 = Node(0, 1, 0.0);
  g1.state = S(6);
  g1.segment = {S(8), S(7), S(6)};
  ASSERT_EQ(goal.Add(g1), 1);
  CfNode g2 = Node(1, 2, 0.0);
  g2.state = S(5);
  g2.segment = {S(5)};
  ASSERT_EQ(goal.Add(g2), 2);
  const auto states = Stitch(start, 2, {S(4), S(5)}, goal, 2);
  std::vector<double> labels;
  for (const auto& s : states) labels.push_back(s.joints_rad[0]);
  EXPECT_EQ(labels, (std::vector<double>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  // Meeting at both roots with an empty line: just the two roots.
  const auto roots = Stitch(start, 0, {}, goal, 0);
  ASSERT_EQ(roots.size(), 1u);  // the line is empty and both trees contribute nothing more
  EXPECT_EQ(roots[0].joints_rad[0], 0.0);
}

// The two halves Stitch is made of, on hand-made trees: the root 0 and node 1 (segment 1, 2) give
// 0 1 2 from the root to node 1 (0 alone for the root); a move with segment 8, 7, 6 from a
// parent at 9 played backward runs 7 8 9 (its last state, 6, is where it starts); a one-state
// move backward is just the parent.
TEST(CfTreeTest, StatesFromRootAndReversedMove) {
  CfNode root = Node(-1, 0, 0.0);
  root.state = S(0);
  CfTree tree(root, kTol);
  CfNode n1 = Node(0, 1, 0.0);
  n1.state = S(2);
  n1.segment = {S(1), S(2)};
  ASSERT_EQ(tree.Add(n1), 1);
  auto labels = [](const std::vector<mechanics::HandObjectState>& states) {
    std::vector<double> out;
    for (const auto& s : states) out.push_back(s.joints_rad[0]);
    return out;
  };
  EXPECT_EQ(labels(StatesFromRoot(tree, 1)), (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(labels(StatesFromRoot(tree, 0)), (std::vector<double>{0}));
  CfNode move = Node(0, 1, 0.0);
  move.state = S(6);
  move.segment = {S(8), S(7), S(6)};
  EXPECT_EQ(labels(ReversedMove(move, S(9))), (std::vector<double>{7, 8, 9}));
  move.segment = {S(6)};
  EXPECT_EQ(labels(ReversedMove(move, S(9))), (std::vector<double>{9}));
}

// The touching contacts are part of the duplicate test: the same CF at the same configuration is
// a new node when a different set of its contacts touches, and a duplicate when the same set does.
TEST(CfTreeTest, TouchingContactsTellNodesApart) {
  CfTree tree(Node(-1, 0, 0.0), kTol);
  CfNode four = Node(0, 1, 0.0);
  four.touching = {{0, 0, 1, 2}, {1, 0, 3, 2}, {1, 1, 4, 1}, {2, 0, 6, 0}};
  ASSERT_EQ(tree.Add(four), 1);
  CfNode three = four;
  three.touching.pop_back();
  EXPECT_EQ(tree.Add(three), 2);
  EXPECT_EQ(tree.Add(four), -1);
  EXPECT_EQ(tree.Add(three), -1);
}

// The contacts a grasp could let go of are part of a node's identity too: a flat finger's family
// reaches, at the same touching set and about the same configuration, a state where one end can
// be released; that state is a node of its own, added once.
TEST(CfTreeTest, ReleasableContactsTellNodesApart) {
  CfTree tree(Node(-1, 0, 0.0), kTol);
  CfNode flat = Node(0, 1, 0.0);
  flat.touching = {{0, 0, 1, 2}, {1, 0, 3, 2}, {1, 0, 4, 2}, {2, 0, 6, 0}};
  ASSERT_EQ(tree.Add(flat), 1);
  CfNode can_release = flat;
  can_release.releasable = {{1, 0, 3, 2}};
  EXPECT_EQ(tree.Add(can_release), 2);
  EXPECT_EQ(tree.Add(can_release), -1);
  CfNode other_end = flat;
  other_end.releasable = {{1, 0, 4, 2}};
  EXPECT_EQ(tree.Add(other_end), 3);
}

// Adding under a parent that does not exist is a bug.
TEST(CfTreeTest, BadParentIsABug) {
  CfTree tree(Node(-1, 0, 0.0), kTol);
  EXPECT_THROW(tree.Add(Node(7, 1, 0.0)), base::InternalError);
}

}  // namespace
}  // namespace regrasp::planner
