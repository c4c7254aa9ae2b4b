#include "regrasp/planner/planner.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "regrasp/contact/contact_finder.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/mechanics/wrench.h"
#include "regrasp/planner/random_scene.h"
#include "regrasp/planner/replay.h"

namespace regrasp::planner {
namespace {

Scene Heptagon() {
  return formats::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/heptagon.yaml");
}

// Start and goal the same grasp: the roots share their CF and the straight line between them is
// empty, so the plan is found at once, with the start and goal grasps as its two samples, and
// the self-check passes.
TEST(PlannerTest, IdenticalStartAndGoalConnectAtTheRoots) {
  Scene scene = Heptagon();
  scene.goal = scene.start;
  PlanOptions options;
  options.use_time_limit = false;
  const Plan plan = PlanScene(scene, options);
  ASSERT_EQ(plan.status, PlanStatus::kFound) << plan.message;
  ASSERT_EQ(plan.path.size(), 2u);
  EXPECT_EQ(plan.path[0].tree, SceneEnd::kStart);
  EXPECT_EQ(plan.path[1].tree, SceneEnd::kGoal);
  EXPECT_EQ(plan.path[0].cf, plan.path[1].cf);
  EXPECT_EQ(plan.stats.cf_transitions, 0);
  ASSERT_EQ(plan.trajectory.size(), 2u);
  EXPECT_EQ(plan.trajectory.front().state.joints_rad, plan.trajectory.back().state.joints_rad);
  EXPECT_EQ(plan.trajectory.front().t_s, 0.0);
  EXPECT_EQ(plan.trajectory.front().grasp, mechanics::GraspCondition::kFormClosure);
}

// A cancelled search ends as `cancelled` (not `budget`), with no trajectory, at its first check.
TEST(PlannerTest, CancelledSearchEndsCancelled) {
  Scene scene = Heptagon();
  std::atomic<bool> cancel{true};
  PlanOptions options;
  options.use_time_limit = false;
  options.cancel = &cancel;
  const Plan plan = PlanScene(scene, options);
  EXPECT_EQ(plan.status, PlanStatus::kCancelled) << plan.message;
  EXPECT_EQ(plan.message, "cancelled");
  EXPECT_TRUE(plan.trajectory.empty());
}

// A node budget ends the search as `budget`, naming the budget, with at most that many nodes in
// the tree that ran out; the same scene and options give the same search.
TEST(PlannerTest, NodeBudgetEndsCleanlyAndDeterministically) {
  Scene scene = Heptagon();
  scene.planner.max_nodes = 6;
  PlanOptions options;
  options.use_time_limit = false;
  const Plan a = PlanScene(scene, options);
  const Plan b = PlanScene(scene, options);
  EXPECT_EQ(a.status, PlanStatus::kBudget) << a.message;
  EXPECT_NE(a.message.find("max_nodes 6"), std::string::npos) << a.message;
  EXPECT_LE(std::max(a.stats.nodes_start_tree, a.stats.nodes_goal_tree), 6);
  EXPECT_TRUE(a.trajectory.empty());
  EXPECT_EQ(a.stats.nodes_start_tree, b.stats.nodes_start_tree);
  EXPECT_EQ(a.stats.nodes_goal_tree, b.stats.nodes_goal_tree);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
}

// Gravity pulling up: the heptagon's start grasp is still form closure, but with the object
// pulled off the palm no node is legal for long; whatever the search finds, it ends cleanly
// within its node budget and any plan it returns passed the self-check.
TEST(PlannerTest, UpwardGravityEndsCleanly) {
  Scene scene = Heptagon();
  scene.g_ext_W = {0.0, 1.0};
  scene.planner.max_nodes = 20;
  PlanOptions options;
  options.use_time_limit = false;
  const Plan plan = PlanScene(scene, options);
  EXPECT_TRUE(plan.status == PlanStatus::kExhausted || plan.status == PlanStatus::kBudget)
      << plan.message;
  EXPECT_FALSE(plan.message.empty());
}

// The nodes a search adds, by (tree, id), in the order they entered.
struct Collected {
  std::map<std::pair<int, int>, CfNode> nodes;
  std::vector<std::pair<int, int>> order;
};
Collected Collect(const Scene& scene, int max_nodes) {
  Scene s = scene;
  s.planner.max_nodes = max_nodes;
  Collected out;
  PlanOptions options;
  options.use_time_limit = false;
  options.on_node = [&out](int tree, const CfNode& node) {
    out.nodes[{tree, node.id}] = node;
    out.order.push_back({tree, node.id});
  };
  (void)PlanScene(s, options);
  return out;
}

bool IsContactMove(const std::string& move) {
  return move.rfind("keep", 0) == 0 || move.rfind("release", 0) == 0 || move.rfind("close", 0) == 0;
}

// Under the contact method the trees gain contact-constrained moves (rolls, slides, released
// contacts, re-closed fingers), and each such move is what the mechanics do: the node's segment,
// played forward from its parent by the replay (an independent integration at ten times finer
// increments), reproduces every state. At least one of them holds four touching contacts (a
// finger lying flat on an object edge).
TEST(PlannerTest, ContactMovesReplayForward) {
  Scene scene = Heptagon();
  scene.planner.method = PlannerMethod::kContact;
  const Collected c = Collect(scene, 60);
  const geometry::Hand hand(scene.hand);
  const contact::ContactFinder finder(geometry::ConvexPolygon(scene.object), hand.polygons(),
                                      contact::ContactOptions{scene.planner.contact_epsilon});
  int contact_moves = 0, four_touching = 0;
  for (const auto& key : c.order) {
    const CfNode& node = c.nodes.at(key);
    if (node.parent < 0 || !IsContactMove(node.move)) continue;
    ++contact_moves;
    std::vector<mechanics::HandObjectState> states = {c.nodes.at({key.first, node.parent}).state};
    states.insert(states.end(), node.segment.begin(), node.segment.end());
    const ReplayResult r = ReplayStates(hand, finder, scene.g_ext_W, states);
    EXPECT_EQ(r.status, ReplayStatus::kReplays) << node.move << ": " << r.message;
    if (node.touching.size() >= 4) ++four_touching;
  }
  EXPECT_GE(contact_moves, 5);
  EXPECT_GE(four_touching, 1);
}

// Under the contact method a node's children enter its tree shortest move first (the joint
// path of the move's segment from the parent), so the tree does not depend on the order in
// which the moves were generated (finger order, vertex numbering). Among the children of each
// parent, in the order they were added, the lengths never decrease (1e-12 relative), and some
// parent has children of clearly different lengths (the order is not vacuous).
TEST(PlannerTest, ContactMethodAddsChildrenShortestMoveFirst) {
  Scene scene = Heptagon();
  scene.planner.method = PlannerMethod::kContact;
  const Collected c = Collect(scene, 60);
  std::map<std::pair<int, int>, std::vector<double>> lengths;  // (tree, parent) -> in order
  for (const auto& key : c.order) {
    const CfNode& node = c.nodes.at(key);
    if (node.parent < 0) continue;
    const mechanics::HandObjectState* prev = &c.nodes.at({key.first, node.parent}).state;
    double length = 0.0;
    for (const auto& state : node.segment) {
      double sq = 0.0;
      for (std::size_t k = 0; k < state.joints_rad.size(); ++k)
        sq += (state.joints_rad[k] - prev->joints_rad[k]) *
              (state.joints_rad[k] - prev->joints_rad[k]);
      length += std::sqrt(sq);
      prev = &state;
    }
    lengths[{key.first, node.parent}].push_back(length);
  }
  int spread = 0;
  for (const auto& [parent, ls] : lengths) {
    for (std::size_t i = 1; i < ls.size(); ++i)
      EXPECT_LE(ls[i - 1], ls[i] * (1.0 + 1e-12))
          << "tree " << parent.first << " parent " << parent.second;
    if (ls.size() >= 2 && ls.back() > 2.0 * ls.front()) ++spread;
  }
  EXPECT_GE(spread, 1);
}

// The two growths' expansion orders, watched through on_node and on_expand. The contact method
// expands, each time, the unexpanded node (of either tree) nearest to the other tree: its
// distance to the other tree's nearest node — sqrt(dθ² + (|dp| / R)² + |dq|²), object rotation
// wrapped to (-π, π], translation over the bounding radius R, joints in rad — is the least of
// every unexpanded node's, recomputed here from the nodes seen so far (the planner treats
// separations within 1e-9 of max(1, least) as ties; 2e-9 allowed here). The thesis method
// expands row by row (never a shallower row after a deeper one). (A node the replay gates keep
// from growing is picked but never reported; it would count as unexpanded here. This search,
// 40 nodes of the heptagon, has none; one would make this test fail.)
TEST(PlannerTest, ContactMethodExpandsTheNodeNearestTheOtherTree) {
  for (PlannerMethod method : {PlannerMethod::kContact, PlannerMethod::kThesis}) {
    Scene scene = Heptagon();
    scene.planner.method = method;
    scene.planner.max_nodes = 40;
    double R = 0.0;
    for (const auto& v : scene.object) R = std::max(R, std::hypot(v.x, v.y));
    std::map<std::pair<int, int>, CfNode> nodes;
    std::set<std::pair<int, int>> expanded;
    int checked = 0, last_row = 0;
    auto separation = [&](const CfNode& a, const CfNode& b) {
      const double dtheta =
          std::remainder(a.state.X_WO.angle_rad() - b.state.X_WO.angle_rad(), 2.0 * geometry::kPi);
      const double dp = std::hypot(a.state.X_WO.translation().x - b.state.X_WO.translation().x,
                                   a.state.X_WO.translation().y - b.state.X_WO.translation().y) /
                        R;
      double sq = dtheta * dtheta + dp * dp;
      for (std::size_t k = 0; k < a.state.joints_rad.size(); ++k)
        sq += (a.state.joints_rad[k] - b.state.joints_rad[k]) *
              (a.state.joints_rad[k] - b.state.joints_rad[k]);
      return std::sqrt(sq);
    };
    auto to_other = [&](int tree, const CfNode& n) {
      double d = std::numeric_limits<double>::infinity();
      for (const auto& [key, m] : nodes)
        if (key.first != tree) d = std::min(d, separation(n, m));
      return d;
    };
    PlanOptions options;
    options.use_time_limit = false;
    options.on_node = [&](int tree, const CfNode& node) { nodes[{tree, node.id}] = node; };
    options.on_expand = [&](int tree, const CfNode& node) {
      ASSERT_TRUE(nodes.count({tree, node.id}));
      ASSERT_FALSE(expanded.count({tree, node.id})) << "expanded twice";
      if (method == PlannerMethod::kThesis) {
        EXPECT_GE(node.row, last_row);
        last_row = node.row;
      } else {
        const double mine = to_other(tree, node);
        double least = mine;
        for (const auto& [key, m] : nodes)
          if (!expanded.count(key)) least = std::min(least, to_other(key.first, m));
        EXPECT_LE(mine, least + 2e-9 * std::max(1.0, least))
            << "tree " << tree << " node " << node.id;
      }
      expanded.insert({tree, node.id});
      ++checked;
    };
    (void)PlanScene(scene, options);
    EXPECT_GE(checked, 5) << ToString(method);
  }
}

// A plan plays the start tree's moves forward and the goal tree's reversed, at the replay's
// resolution (ten sub-steps per sample, the grasp checked at each). Under the contact method
// the search grows only from nodes every plan through which can replay there: for a start-tree
// node its whole path from the start grasp replays forward, for a goal-tree node its move
// reverses — both replayed here, independently, from the nodes the search reports. Two random
// objects (gen-scenes seed 1, scenes 21 and 67) whose searches used to spend their 30 s time
// limit on stitched plans failing in one goal-tree move (21) or one start-tree move (67) that
// replayed only at their own increments; both are found now, plans the replay follows.
TEST(PlannerTest, ContactMethodGrowsOnlyFromNodesWhosePlansCanReplay) {
  for (std::uint64_t index : {21u, 67u}) {
    const Scene scene = RandomScene(RandomSceneOptions{}, 1, index);
    ASSERT_EQ(scene.planner.method, PlannerMethod::kContact);
    const geometry::Hand hand(scene.hand);
    const contact::ContactFinder finder(geometry::ConvexPolygon(scene.object), hand.polygons(),
                                        contact::ContactOptions{scene.planner.contact_epsilon});
    std::map<std::pair<int, int>, CfNode> nodes;
    int checked[2] = {0, 0};
    PlanOptions options;
    options.use_time_limit = false;
    options.on_node = [&](int tree, const CfNode& node) { nodes[{tree, node.id}] = node; };
    options.on_expand = [&](int tree, const CfNode& node) {
      if (node.parent < 0) return;
      if (tree == 1) {
        std::vector<mechanics::HandObjectState> back = {node.state};
        const auto reversed = ReversedMove(node, nodes.at({1, node.parent}).state);
        back.insert(back.end(), reversed.begin(), reversed.end());
        const ReplayResult r = ReplayStates(hand, finder, scene.g_ext_W, back);
        EXPECT_EQ(r.status, ReplayStatus::kReplays)
            << "goal node " << node.id << " (" << node.move << "): " << r.message;
      } else {
        std::vector<int> up;
        for (int x = node.id; x > 0; x = nodes.at({0, x}).parent) up.push_back(x);
        std::vector<mechanics::HandObjectState> down = {nodes.at({0, 0}).state};
        for (auto it = up.rbegin(); it != up.rend(); ++it) {
          const auto& seg = nodes.at({0, *it}).segment;
          down.insert(down.end(), seg.begin(), seg.end());
        }
        const ReplayResult r = ReplayStates(hand, finder, scene.g_ext_W, down);
        EXPECT_EQ(r.status, ReplayStatus::kReplays)
            << "start node " << node.id << " (" << node.move << "): " << r.message;
      }
      ++checked[tree];
    };
    const Plan plan = PlanScene(scene, options);
    EXPECT_GE(checked[0], 3) << index;
    EXPECT_GE(checked[1], 3) << index;
    ASSERT_EQ(plan.status, PlanStatus::kFound) << index << ": " << plan.message;
    EXPECT_EQ(ReplayPlan(scene, plan).status, ReplayStatus::kReplays) << index;
  }
}

// A node's releasable contacts are those the others can take over: with four touching, letting
// go of contact k leaves three whose forces are unique — the 3x3 solve W_rest f = -w_g — and k
// is releasable exactly when that solve gives non-negative forces (the planner decides by the
// grasp LP; forces within 1e-6 |g| of zero are left undecided here). The octagon's search
// reaches such nodes where a flat finger's end can be released.
TEST(PlannerTest, ReleasableContactsAreThoseTheOthersCanTakeOver) {
  Scene scene = Heptagon();
  scene.object.clear();
  for (int k = 0; k < 8; ++k)
    scene.object.push_back(
        {22 * std::cos(2 * geometry::kPi * k / 8), 22 * std::sin(2 * geometry::kPi * k / 8)});
  scene.start = {0, 0.0};
  scene.goal = {1, 0.0};
  scene.planner.method = PlannerMethod::kContact;
  const Collected c = Collect(scene, 300);
  const geometry::Hand hand(scene.hand);
  const geometry::ConvexPolygon object(scene.object);
  const contact::ContactFinder finder(object, hand.polygons(),
                                      contact::ContactOptions{scene.planner.contact_epsilon});
  int checked = 0, releasable = 0;
  for (const auto& [key, node] : c.nodes) {
    std::vector<contact::Contact> touching;
    for (const auto& k : finder.Find(node.state.X_WO, hand.PolygonPoses(node.state.joints_rad)))
      if (contact::Touching(k, object.BoundingRadius())) touching.push_back(k);
    if (touching.size() < 4) {
      EXPECT_TRUE(node.releasable.empty()) << node.move;
    }
    if (touching.size() != 4) continue;  // five or more: the rest's forces are not unique
    for (std::size_t k = 0; k < 4; ++k) {
      std::vector<contact::Contact> rest = touching;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k));
      const Eigen::Matrix3d W = mechanics::WrenchMatrix(rest, node.state.X_WO.translation());
      const Eigen::Vector3d f = W.fullPivLu().solve(-mechanics::ExternalWrench(scene.g_ext_W));
      if (std::abs(W.determinant()) < 1e-9 || std::abs(f.minCoeff()) < 1e-6) continue;
      const contact::FeatureKey key_k = contact::Features(touching[k]);
      const bool listed = std::count(node.releasable.begin(), node.releasable.end(), key_k) == 1;
      EXPECT_EQ(listed, f.minCoeff() > 0.0)
          << node.move << " contact " << k << ": forces " << f.transpose();
      ++checked;
      releasable += listed ? 1 : 0;
    }
  }
  EXPECT_GE(checked, 8);
  EXPECT_GE(releasable, 1);
}

// Plan shortening (the contact method): the shortened hexagon roll has fewer samples and no
// longer a joint path than the plan as the trees found it (each replaced stretch becomes the
// straight line between its ends), keeps its first and last state bit for bit, and replays
// forward by itself (the replay verifier at ten times finer increments).
TEST(PlannerTest, ShorteningKeepsTheEndsAndReplays) {
  Scene scene =
      formats::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/hexagon-roll.yaml");
  scene.planner.method = PlannerMethod::kContact;
  PlanOptions options;
  options.use_time_limit = false;
  options.shorten = false;
  const Plan raw = PlanScene(scene, options);
  options.shorten = true;
  const Plan shorter = PlanScene(scene, options);
  ASSERT_EQ(raw.status, PlanStatus::kFound) << raw.message;
  ASSERT_EQ(shorter.status, PlanStatus::kFound) << shorter.message;
  EXPECT_LT(shorter.trajectory.size(), raw.trajectory.size());
  EXPECT_LE(shorter.stats.joint_path_rad, raw.stats.joint_path_rad * (1.0 + 1e-12));
  EXPECT_EQ(shorter.stats.cf_transitions, raw.stats.cf_transitions);
  EXPECT_EQ(shorter.trajectory.front().state.joints_rad, raw.trajectory.front().state.joints_rad);
  EXPECT_EQ(shorter.trajectory.back().state.joints_rad, raw.trajectory.back().state.joints_rad);
  const ReplayResult r = ReplayPlan(scene, shorter);
  EXPECT_EQ(r.status, ReplayStatus::kReplays) << r.message;
}

// The thesis method keeps the thesis' move set: spokes in the first two joints, the compliant
// edge search; no contact-constrained move and no touching-set bookkeeping.
TEST(PlannerTest, ThesisMethodKeepsTheThesisMoves) {
  Scene scene = Heptagon();
  scene.planner.method = PlannerMethod::kThesis;
  const Collected c = Collect(scene, 60);
  ASSERT_GT(c.nodes.size(), 10u);
  for (const auto& [key, node] : c.nodes) {
    EXPECT_TRUE(node.move == "root" || node.move.rfind("spoke ", 0) == 0 ||
                node.move.rfind("edge ", 0) == 0)
        << node.move;
    if (node.move.rfind("spoke ", 0) == 0) {
      EXPECT_LT(std::stoi(node.move.substr(6)), scene.planner.spokes) << node.move;
    }
    EXPECT_TRUE(node.touching.empty());
  }
}

// Every joint moves under the contact method: on the two-link hand some node has a distal
// joint (1 or 3) away from where the grasp placed it, by more than a step's thousandth; under
// the thesis method the distal joints never move.
TEST(PlannerTest, ContactMethodMovesEveryJoint) {
  Scene scene = formats::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/two-link.yaml");
  auto distal_moved = [&](PlannerMethod method) {
    scene.planner.method = method;
    const Collected c = Collect(scene, 10);
    const auto& root = c.nodes.at({0, 0}).state.joints_rad;
    for (const auto& [key, node] : c.nodes)
      for (int j : {1, 3})
        if (key.first == 0 &&
            std::abs(node.state.joints_rad[j] - root[j]) > 1e-3 * scene.planner.step_rad)
          return true;
    return false;
  };
  EXPECT_TRUE(distal_moved(PlannerMethod::kContact));
  EXPECT_FALSE(distal_moved(PlannerMethod::kThesis));
}

// The contact method is deterministic: the same scene twice gives the same trees, node for
// node (move, CF, touching contacts, joint angles bit for bit).
TEST(PlannerTest, ContactMethodIsDeterministic) {
  Scene scene = Heptagon();
  scene.planner.method = PlannerMethod::kContact;
  const Collected a = Collect(scene, 30);
  const Collected b = Collect(scene, 30);
  ASSERT_EQ(a.order, b.order);
  for (const auto& key : a.order) {
    const CfNode& x = a.nodes.at(key);
    const CfNode& y = b.nodes.at(key);
    EXPECT_EQ(x.move, y.move);
    EXPECT_EQ(x.cf.ToString(), y.cf.ToString());
    EXPECT_EQ(x.touching, y.touching);
    EXPECT_EQ(x.state.joints_rad, y.state.joints_rad);
  }
}

}  // namespace
}  // namespace regrasp::planner
