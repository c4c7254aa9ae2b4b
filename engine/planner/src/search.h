// The planner's search (internal to the planner library): the state of one PlanScene call and
// its parts, each in a file of its own —
//   search.cc        the two growth loops (thesis rows, contact best-first), stitching a plan from
//                    two trees, and the end states (found, exhausted, budget);
//   expansion.cc     a node's moves: spokes, edge searches, contact-constrained families,
//   re-closing; connection.cc    joining two entries into one CF (the straight joint line) and
//   shortening a plan; verification.cc  sampling a path into a trajectory, the self-check, and the
//   replays that gate
//                    which moves and paths the search may keep.
// planner.cc holds the public entry point (PlanScene) and the status names.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/contact_family.h"
#include "regrasp/mechanics/contact_forces.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/mechanics/wrench.h"
#include "regrasp/planner/cf_tree.h"
#include "regrasp/planner/inspect.h"
#include "regrasp/planner/planner.h"
#include "regrasp/planner/replay.h"

namespace regrasp::planner::detail {

using mechanics::GraspCondition;
using mechanics::HandObjectState;
using mechanics::MotionOutcome;

// Spokes and edge searches give up after this many accepted increments (a spoke that never
// changes CF is walking in circles; joint limits normally end it long before).
constexpr int kMaxIncrementsPerMove = 4000;
// A contact-constrained move's increment, as a fraction of step_rad in any joint or object
// coordinate: the quasi-static step's first-order motion must agree with the curve (its
// continuity check, quasi_static.h), which at a finger lying flat — two contacts with one
// normal — needs increments well below the spokes'.
constexpr double kFamilyIncrement = 0.25;

// The Euclidean distance between two joint vectors (radians): one step of a joint path's length.
inline double JointDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double sq = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double d = a[k] - b[k];
    sq += d * d;
  }
  return std::sqrt(sq);
}

class Search {
 public:
  Search(const Scene& scene, const PlanOptions& options)
      : scene_(scene),
        options_(options),
        hand_(scene.hand),
        finder_(geometry::ConvexPolygon(scene.object), hand_.polygons(),
                contact::ContactOptions{scene.planner.contact_epsilon}),
        started_(std::chrono::steady_clock::now()) {
    for (const auto& p : hand_.polygons()) sizes_.push_back(p.size());
  }

  Plan Run();

 private:
  struct Description {
    contact::ContactFormation cf;
    GraspCondition grasp = GraspCondition::kUnstable;
    bool legal = false;
  };

  Description Describe(const HandObjectState& s,
                       const std::vector<contact::Contact>& contacts) const;
  static CfNode Child(const CfNode& parent, const Description& d, const HandObjectState& s,
                      std::string move, std::vector<HandObjectState> segment) {
    CfNode child;
    child.parent = parent.id;
    child.cf = d.cf;
    child.grasp = d.grasp;
    child.state = s;
    child.move = std::move(move);
    child.segment = std::move(segment);
    return child;
  }
  HandObjectState Root(const mechanics::GraspDef& grasp, const char* which) const;
  double ClosingSign(const HandObjectState& s, int finger) const;
  /// One accepted quasi-static increment from `s` along `dir` (joint change per unit step),
  /// trying `*step` and halving an illegal one down to min_step_rad (`*step` keeps the size
  /// that worked). nullopt when the motion cannot go on.
  std::optional<mechanics::StepResult> Advance(const HandObjectState& s,
                                               const std::vector<contact::Contact>* contacts,
                                               const std::vector<double>& dir, double* step);
  /// The planner's step: its LP backend, no Ipopt, and a penetrating Newton pose reported (the
  /// caller halves); `contacts` at the step's start when already known.
  mechanics::StepOptions StepOptions(const std::vector<contact::Contact>* contacts) const {
    mechanics::StepOptions o;
    o.lp_backend = options_.lp_backend;
    o.fallback_on_penetration = false;
    o.allow_ipopt = false;
    o.contacts_at_from = contacts;
    return o;
  }
  /// The planner replays as it plans: its LP backend and pose solvers (Newton; Ipopt only with
  /// ipopt_last_resort).
  ReplayOptions PlannerReplayOptions() const {
    ReplayOptions o;
    o.lp_backend = options_.lp_backend;
    o.allow_ipopt = options_.ipopt_last_resort;
    return o;
  }
  /// The spokes' joint-velocity directions: the thesis' circle in the plane of the first two
  /// fingers' joint 0; with the contact method also every other joint and pair (planner.h).
  std::vector<std::vector<double>> SpokeDirections() const;
  std::optional<CfNode> Spoke(const CfNode& node, int k, const std::vector<double>& dir);
  struct FamilyMove {
    mechanics::FamilyDef def;
    std::string name;
  };
  std::vector<FamilyMove> FamilyMoves(const CfNode& node,
                                      const std::vector<contact::Contact>& contacts) const;
  std::vector<std::pair<mechanics::Pin, std::string>> ObjectPins(
      const CfNode& node, const std::vector<contact::Contact>& kept) const;
  std::optional<CfNode> FollowFamily(const CfNode& node,
                                     const std::vector<contact::Contact>& contacts,
                                     const FamilyMove& move, double sign);
  std::optional<CfNode> Reclose(const CfNode& node, const std::vector<contact::Contact>& contacts,
                                int finger);
  /// A family's next point ahead (FollowFamily's predictor-corrector, see the definition).
  struct FamilyPoint {
    enum Kind { kHalve, kStop, kNext } kind = kHalve;
    Eigen::VectorXd z;
    bool landed = false;  // stopped where a contact in the band comes to touch
  };
  FamilyPoint NextOnFamily(const mechanics::ContactFamily& family, const FamilyMove& move,
                           const Eigen::VectorXd& z, const Eigen::VectorXd& t, double increment,
                           const std::vector<contact::Contact>& contacts) const;
  bool OnFamily(const FamilyMove& move, const Eigen::VectorXd& next, const Eigen::VectorXd& z_done,
                const HandObjectState& reached) const;
  std::optional<CfNode> EdgeSearch(const CfNode& node, int finger, double sign);
  std::vector<CfNode> Expand(const CfNode& node);
  std::optional<std::vector<HandObjectState>> Connect(const CfNode& a, const CfNode& b);
  /// The straight joint line from `from` to `to` in quasi-static steps of at most step_rad,
  /// every state legal and in `cf`, ending at `to`'s pose (1e-7 R, 1e-7 rad); its states after
  /// `from`, the last one `to` itself.
  std::optional<std::vector<HandObjectState>> Line(const HandObjectState& from,
                                                   const HandObjectState& to,
                                                   const contact::ContactFormation& cf);
  /// Plan quality (the contact method): shortcuts inside each CF (see the definition).
  std::vector<HandObjectState> Shorten(const std::vector<HandObjectState>& states);
  bool Cancelled() const { return options_.cancel != nullptr && options_.cancel->load(); }
  bool OutOfTime() const {
    if (Cancelled()) return true;
    return options_.use_time_limit &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count() >
               scene_.planner.time_limit_s;
  }
  Plan Finish(Plan plan, const CfTree& start, const CfTree& goal) const;
  Plan GrowByRows(Plan plan, CfTree (&trees)[2]);
  Plan GrowBestFirst(Plan plan, CfTree (&trees)[2]);
  /// Whether the contact method grows from node id of tree t (the replay gates; see the
  /// definition).
  bool MayGrowFrom(const CfTree (&trees)[2], int t, int id);
  /// The stitched plan through start node a_id and goal node b_id when the connection, the
  /// forward replay and the self-check hold (found); nullopt otherwise (counted).
  std::optional<Plan> TryConnect(const Plan& plan, const CfTree (&trees)[2], int a_id, int b_id);
  Plan Exhausted(Plan plan, const CfTree (&trees)[2]) const;
  Plan NodeBudget(Plan plan, const CfTree (&trees)[2], int t) const;
  /// The configuration distance the contact method's growth orders nodes by: object rotation
  /// (rad), translation over the object's size and joint angles (rad), Euclidean.
  double Separation(const HandObjectState& a, const HandObjectState& b) const;
  /// Whether driving the fingers from `child` back through its segment to `parent` reproduces
  /// the segment: replayed at the increments it was grown with, or (`fine`) at the written
  /// plan's replay resolution (ten sub-steps per sample, the grasp at each).
  bool ReversalReplays(const CfNode& parent, const CfNode& child, bool fine = false);
  /// `budget` when the time limit ran out, `cancelled` when the search was cancelled.
  Plan OutOfTimeBudget(Plan plan, const CfTree& start, const CfTree& goal) const;
  CfTree::Tolerance Tolerance() const {
    // Two entries of one CF are the same node when every joint is within 1.75 steps and the
    // object within that rotation and a tenth of its size (not 2: entries exactly two equal
    // increments apart would sit on the tolerance, and round-off would decide).
    return {1.75 * scene_.planner.step_rad, 0.1 * finder_.object().BoundingRadius()};
  }
  /// The contacts of `contacts` that touch (contact::Touching): the ones that carry force.
  std::vector<contact::Contact> TouchingOnly(const std::vector<contact::Contact>& contacts) const {
    std::vector<contact::Contact> touching;
    for (const auto& c : contacts)
      if (contact::Touching(c, finder_.object().BoundingRadius())) touching.push_back(c);
    return touching;
  }
  /// The contact method's node identity beyond the CF (cf_tree.h): CfNode::touching and
  /// CfNode::releasable at the node's state, from one contact search.
  void SetTouching(CfNode* node) const;
  /// CfNode::releasable at `s` with contacts `contacts`: with four or more touching, the
  /// features of those whose removal leaves a grasp that is not unstable.
  std::vector<contact::FeatureKey> Releasable(const HandObjectState& s,
                                              const std::vector<contact::Contact>& contacts) const;
  /// Relative: two moves' joint path lengths (or object turns) closer than this are equal.
  static constexpr double kMoveLengthTie = 1e-9;
  /// The contact method adds a node's children in an order that does not depend on how the
  /// problem is described (vertex numbering, finger order, mirroring), so that the tree keeps
  /// the same representative of two nearby entries into one CF: by the joint path length of
  /// each child's move, shortest first; lengths equal to kMoveLengthTie by how far the move
  /// turns the object, then how far it shifts it (stable: a full tie keeps the order found).
  static void OrderChildren(const CfNode& parent, std::vector<CfNode>* children);
  std::vector<TrajectorySample> Sample(const std::vector<HandObjectState>& states) const;
  void Verify(const std::vector<TrajectorySample>& trajectory, const HandObjectState& first,
              const HandObjectState& last) const;

  const Scene& scene_;
  PlanOptions options_;
  geometry::Hand hand_;
  contact::ContactFinder finder_;
  std::vector<int> sizes_;
  std::chrono::steady_clock::time_point started_;
  long long steps_ = 0;
  std::set<std::pair<int, int>> tried_;  // (start node, goal node) pairs already tried
  int failed_connections_ = 0;
  int failed_replays_ = 0;
  int irreversible_moves_ = 0;
  // The replay of the start tree's path to a node (by node id) and how many states it covers.
  struct PrefixReplay {
    ReplayResult result;
    std::size_t samples = 0;
  };
  std::map<int, PrefixReplay> prefix_replays_;
  /// The forward replay of the start tree's path root -> id (StatesFromRoot), continued from
  /// its parent's (exactly the replay of the whole path, each move replayed once); cached.
  const PrefixReplay& PrefixOf(const CfTree& start, int id);
  /// Per goal-tree node (contact method): whether its move reverses at the plan's replay
  /// resolution (ReversalReplays fine); cached.
  bool GoalMoveReversesFinely(const CfTree& goal, int id);
  std::map<int, bool> goal_fine_;
  int unreplayable_moves_ = 0;
  std::string last_replay_failure_;
};

}  // namespace regrasp::planner::detail
