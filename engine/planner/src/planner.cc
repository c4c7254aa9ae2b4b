#include "regrasp/planner/planner.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <utility>
#include <sstream>

#include "regrasp/base/check.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/contact_family.h"
#include "regrasp/mechanics/contact_forces.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/mechanics/wrench.h"
#include "regrasp/planner/cf_tree.h"
#include "regrasp/planner/inspect.h"
#include "regrasp/planner/replay.h"

namespace regrasp::planner {

std::string_view ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kFound: return "found";
    case PlanStatus::kExhausted: return "exhausted";
    case PlanStatus::kBudget: return "budget";
  }
  return "?";
}

std::string_view ToString(PlannerMethod method) {
  switch (method) {
    case PlannerMethod::kThesis: return "thesis";
    case PlannerMethod::kContact: return "contact";
  }
  return "?";
}

namespace {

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
double JointDistance(const std::vector<double>& a, const std::vector<double>& b) {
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

  Description Describe(const HandObjectState& s, const std::vector<contact::Contact>& contacts) const;
  static CfNode Child(const CfNode& parent, const Description& d, const HandObjectState& s, std::string move,
                      std::vector<HandObjectState> segment) {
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
  std::optional<mechanics::StepResult> Advance(const HandObjectState& s, const std::vector<contact::Contact>* contacts,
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
  std::vector<FamilyMove> FamilyMoves(const CfNode& node, const std::vector<contact::Contact>& contacts) const;
  std::optional<CfNode> FollowFamily(const CfNode& node, const std::vector<contact::Contact>& contacts,
                                     const FamilyMove& move, double sign);
  std::optional<CfNode> Reclose(const CfNode& node, const std::vector<contact::Contact>& contacts, int finger);
  std::optional<CfNode> EdgeSearch(const CfNode& node, int finger, double sign);
  std::vector<CfNode> Expand(const CfNode& node);
  std::optional<std::vector<HandObjectState>> Connect(const CfNode& a, const CfNode& b);
  /// The straight joint line from `from` to `to` in quasi-static steps of at most step_rad,
  /// every state legal and in `cf`, ending at `to`'s pose (1e-7 R, 1e-7 rad); its states after
  /// `from`, the last one `to` itself.
  std::optional<std::vector<HandObjectState>> Line(const HandObjectState& from, const HandObjectState& to,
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
  /// `budget` (or "cancelled"): the time limit ran out or the search was cancelled.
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
  void SetTouching(CfNode* node) const {
    const std::vector<contact::Contact> touching =
        TouchingOnly(finder_.Find(node->state.X_WO, hand_.PolygonPoses(node->state.joints_rad)));
    node->touching.clear();
    for (const auto& c : touching) node->touching.push_back(contact::Features(c));
    std::sort(node->touching.begin(), node->touching.end());
    node->releasable = Releasable(node->state, touching);
  }
  /// CfNode::releasable at `s` with contacts `contacts`: with four or more touching, the
  /// features of those whose removal leaves a grasp that is not unstable.
  std::vector<contact::FeatureKey> Releasable(const HandObjectState& s,
                                              const std::vector<contact::Contact>& contacts) const {
    const double R = finder_.object().BoundingRadius();
    const std::vector<contact::Contact> touching = TouchingOnly(contacts);
    std::vector<contact::FeatureKey> keys;
    if (touching.size() < 4) return keys;
    for (std::size_t i = 0; i < touching.size(); ++i) {
      std::vector<contact::Contact> rest = touching;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
      const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(rest, s.X_WO.translation());
      if (mechanics::ClassifyGrasp(W, scene_.g_ext_W, R, options_.lp_backend).condition != GraspCondition::kUnstable)
        keys.push_back(contact::Features(touching[i]));
    }
    std::sort(keys.begin(), keys.end());
    return keys;
  }
  /// Relative: two moves' joint path lengths (or object turns) closer than this are equal.
  static constexpr double kMoveLengthTie = 1e-9;
  /// The contact method adds a node's children in an order that does not depend on how the
  /// problem is described (vertex numbering, finger order, mirroring), so that the tree keeps
  /// the same representative of two nearby entries into one CF: by the joint path length of
  /// each child's move, shortest first; lengths equal to kMoveLengthTie by how far the move
  /// turns the object, then how far it shifts it (stable: a full tie keeps the order found).
  static void OrderChildren(const CfNode& parent, std::vector<CfNode>* children) {
    auto length = [&](const CfNode& c) {
      double sum = 0.0;
      const HandObjectState* prev = &parent.state;
      for (const HandObjectState& s : c.segment) {
        sum += JointDistance(s.joints_rad, prev->joints_rad);
        prev = &s;
      }
      return sum;
    };
    // Secondary keys, for moves of equal length (two spokes that take the same increments): how
    // far the move turns and then shifts the object, which no description changes either.
    auto turn = [&](const CfNode& c) {
      return std::abs(geometry::WrapAngle(c.state.X_WO.angle_rad() - parent.state.X_WO.angle_rad()));
    };
    auto shift = [&](const CfNode& c) {
      return geometry::Distance(c.state.X_WO.translation(), parent.state.X_WO.translation());
    };
    struct Key {
      double length, turn, shift;
      std::size_t index;
    };
    std::vector<Key> keys;
    for (std::size_t i = 0; i < children->size(); ++i) {
      const CfNode& c = (*children)[i];
      keys.push_back({length(c), turn(c), shift(c), i});
    }
    // Sorts [lo, hi) by `value`, then treats values within kMoveLengthTie (relative) of a run's
    // first as one value (they differ by round-off only: the same number of equal increments)
    // and hands each such run to `within`. Every sort is by a plain `<`, a strict weak order.
    using It = std::vector<Key>::iterator;
    auto banded = [](It lo, It hi, double Key::*value, const auto& within) {
      std::stable_sort(lo, hi, [value](const Key& x, const Key& y) { return x.*value < y.*value; });
      for (It run = lo; run != hi;) {
        It end = run + 1;
        while (end != hi && (*end).*value - (*run).*value <= kMoveLengthTie * std::max(1e-300, (*run).*value)) ++end;
        within(run, end);
        run = end;
      }
    };
    banded(keys.begin(), keys.end(), &Key::length, [&](It lo, It hi) {
      banded(lo, hi, &Key::turn, [](It l, It h) {
        std::stable_sort(l, h, [](const Key& x, const Key& y) { return x.shift < y.shift; });
      });
    });
    std::vector<CfNode> ordered;
    for (const Key& k : keys) ordered.push_back(std::move((*children)[k.index]));
    *children = std::move(ordered);
  }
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

Search::Description Search::Describe(const HandObjectState& s, const std::vector<contact::Contact>& contacts) const {
  Description d;
  d.cf = contact::ContactFormation::FromContacts(contacts, finder_.object().size(), sizes_);
  // Only touching contacts carry force (contact.h); the CF lists every contact within epsilon.
  const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(TouchingOnly(contacts), s.X_WO.translation());
  d.grasp = mechanics::ClassifyGrasp(W, scene_.g_ext_W, finder_.object().BoundingRadius(), options_.lp_backend).condition;
  // The thesis program's rejections.
  bool palm = false;
  for (const auto& c : contacts) palm = palm || c.hand_polygon == 0;
  bool coincides = false;
  for (const auto& f : contacts) {
    if (f.hand_polygon == 0) continue;
    for (const auto& p : contacts)
      if (p.hand_polygon == 0 && geometry::Distance(f.p_WC, p.p_WC) < finder_.options().epsilon) coincides = true;
  }
  d.legal = contacts.size() >= 3 && palm && !coincides && d.grasp != GraspCondition::kUnstable;
  return d;
}

HandObjectState Search::Root(const mechanics::GraspDef& grasp, const char* which) const {
  const mechanics::PlacementResult placed =
      mechanics::PlaceGrasp(hand_, finder_.object(), grasp, finder_.options().epsilon);
  if (!placed.ok()) throw base::InputError(std::string(which) + ": " + placed.message);
  return placed.state;
}

// +1 when closing finger `f` onto the object increases its joint 0, -1 otherwise (the rule of
// mechanics::PlaceGrasp: a finger closes from the limit farther from the object's direction).
double Search::ClosingSign(const HandObjectState& s, int f) const {
  const geometry::FingerDef& finger = hand_.def().fingers[f];
  const geometry::Vec2 p_P = hand_.def().palm.X_WP.Inverse() * s.X_WO.translation();
  const geometry::Vec2 d = p_P - finger.p_PoJ_P;
  const double phi = std::atan2(d.y, d.x);
  const double to_lower = std::abs(geometry::WrapAngle(phi - finger.lower_rad));
  const double to_upper = std::abs(geometry::WrapAngle(phi - finger.upper_rad));
  return to_lower >= to_upper ? 1.0 : -1.0;
}

std::optional<mechanics::StepResult> Search::Advance(const HandObjectState& s,
                                                     const std::vector<contact::Contact>* contacts,
                                                     const std::vector<double>& dir, double* step) {
  for (;;) {
    std::vector<double> q = s.joints_rad;
    for (std::size_t j = 0; j < q.size(); ++j) q[j] += *step * dir[j];
    mechanics::StepResult r;
    if (!hand_.WithinLimits(q)) {
      r.outcome = MotionOutcome::kJointLimit;
    } else {
      ++steps_;
      // Newton alone while a smaller step can still help; Ipopt (optionally) as the last resort.
      mechanics::StepOptions step_options = StepOptions(contacts);
      step_options.allow_ipopt = options_.ipopt_last_resort && 0.5 * *step < scene_.planner.min_step_rad;
      r = mechanics::QuasiStaticStep(hand_, finder_, scene_.g_ext_W, s, q, step_options);
    }
    if (r.outcome == MotionOutcome::kReached) return r;
    // The LP's verdicts are first-order: no smaller step changes them.
    if (r.outcome == MotionOutcome::kLostStability || r.outcome == MotionOutcome::kInadmissible) return std::nullopt;
    *step *= 0.5;  // illegal (pose failure, penetration, joint limit): halve
    if (*step < scene_.planner.min_step_rad) return std::nullopt;
  }
}

std::vector<std::vector<double>> Search::SpokeDirections() const {
  const std::size_t n = static_cast<std::size_t>(hand_.num_joints());
  std::vector<std::vector<double>> dirs;
  // The thesis' circle in the plane of the first two fingers' joint 0.
  for (int k = 0; k < scene_.planner.spokes; ++k) {
    const double a = 2.0 * geometry::kPi * k / scene_.planner.spokes;
    std::vector<double> dir(n, 0.0);
    dir[static_cast<std::size_t>(hand_.FirstJoint(0))] = std::cos(a);
    if (hand_.num_fingers() > 1) dir[static_cast<std::size_t>(hand_.FirstJoint(1))] = std::sin(a);
    dirs.push_back(std::move(dir));
  }
  if (scene_.planner.method == PlannerMethod::kThesis) return dirs;
  // Every other joint: +-e_j, and +-e_a +- e_b (normalised) for every pair with at least one
  // joint outside the circle's plane — a deterministic set that grows with the dimension.
  std::vector<bool> in_circle(n, false);
  in_circle[static_cast<std::size_t>(hand_.FirstJoint(0))] = true;
  if (hand_.num_fingers() > 1) in_circle[static_cast<std::size_t>(hand_.FirstJoint(1))] = true;
  for (std::size_t j = 0; j < n; ++j) {
    if (in_circle[j]) continue;
    for (double sign : {1.0, -1.0}) {
      std::vector<double> dir(n, 0.0);
      dir[j] = sign;
      dirs.push_back(std::move(dir));
    }
  }
  const double h = std::sqrt(0.5);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      if (in_circle[a] && in_circle[b]) continue;
      for (double sa : {1.0, -1.0})
        for (double sb : {1.0, -1.0}) {
          std::vector<double> dir(n, 0.0);
          dir[a] = sa * h;
          dir[b] = sb * h;
          dirs.push_back(std::move(dir));
        }
    }
  return dirs;
}

std::optional<CfNode> Search::Spoke(const CfNode& node, int k, const std::vector<double>& dir) {
  HandObjectState s = node.state;
  std::vector<contact::Contact> contacts;  // at s, once a step has found them
  std::vector<HandObjectState> segment;
  double step = scene_.planner.step_rad;
  for (int accepted = 0; accepted < kMaxIncrementsPerMove && !OutOfTime(); ++accepted) {
    const std::optional<mechanics::StepResult> advanced = Advance(s, accepted > 0 ? &contacts : nullptr, dir, &step);
    if (!advanced) return std::nullopt;
    s = advanced->state;
    contacts = advanced->contacts;
    segment.push_back(s);
    const Description d = Describe(s, contacts);
    if (d.cf == node.cf && d.grasp == node.grasp) continue;
    if (!d.legal) return std::nullopt;
    return Child(node, d, s, "spoke " + std::to_string(k), std::move(segment));
  }
  return std::nullopt;
}

std::optional<CfNode> Search::EdgeSearch(const CfNode& node, int f, double sign) {
  const int g = 1 - f;
  const std::size_t jf = static_cast<std::size_t>(hand_.FirstJoint(f));
  const std::size_t jg = static_cast<std::size_t>(hand_.FirstJoint(g));
  const double close_f = ClosingSign(node.state, f);
  const double close_g = ClosingSign(node.state, g);
  const double step = scene_.planner.step_rad;
  HandObjectState s = node.state;
  std::vector<HandObjectState> segment;
  for (int accepted = 0; accepted < kMaxIncrementsPerMove && !OutOfTime(); ++accepted) {
    // 1. Pushing (sign +1): the compliant finger first yields by one step. Retreating (sign -1)
    //    needs no room.
    mechanics::StepResult r;
    r.state = s;
    std::vector<HandObjectState> part;
    if (sign > 0) {
      std::vector<double> q = s.joints_rad;
      q[jg] -= close_g * step;
      if (!hand_.WithinLimits(q)) return std::nullopt;
      ++steps_;
      r = mechanics::QuasiStaticStep(hand_, finder_, scene_.g_ext_W, s, q, StepOptions(nullptr));
      if (r.outcome != MotionOutcome::kReached || !Describe(r.state, r.contacts).legal) return std::nullopt;
      part.push_back(r.state);
    }
    // 2. The searching finger moves by one step (halving an illegal step).
    std::vector<double> dir(static_cast<std::size_t>(hand_.num_joints()), 0.0);
    dir[jf] = sign * close_f;
    double sub = step;
    const std::optional<mechanics::StepResult> advanced =
        Advance(r.state, sign > 0 ? &r.contacts : nullptr, dir, &sub);
    if (!advanced) return std::nullopt;
    r = *advanced;
    // Every state the search passes through must itself be a legal grasp (a trajectory sample).
    if (!Describe(r.state, r.contacts).legal) return std::nullopt;
    part.push_back(r.state);
    // 3. The compliant finger is placed back on the object, in steps of at most one step.
    const geometry::JointRange range = hand_.limits(static_cast<int>(jg));
    const double limit = close_g > 0 ? range.upper_rad : range.lower_rad;
    const mechanics::CloseResult closed =
        mechanics::CloseFinger(hand_, finder_.object(), r.state.X_WO, r.state.joints_rad, g, r.state.joints_rad[jg], limit);
    if (closed.status != mechanics::CloseStatus::kTouched) return std::nullopt;
    const double from = r.state.joints_rad[jg];
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(closed.angle_rad - from) / step)));
    for (int i = 1; i <= pieces; ++i) {
      HandObjectState t = r.state;
      t.joints_rad[jg] = i == pieces ? closed.angle_rad : from + (closed.angle_rad - from) * i / pieces;
      // The object does not move while the finger closes in free space; each piece is a
      // trajectory sample and must hold the object by itself.
      if (i < pieces && !Describe(t, finder_.Find(t.X_WO, hand_.PolygonPoses(t.joints_rad))).legal) return std::nullopt;
      part.push_back(t);
    }
    s = part.back();
    segment.insert(segment.end(), part.begin(), part.end());
    const std::vector<contact::Contact> contacts = finder_.Find(s.X_WO, hand_.PolygonPoses(s.joints_rad));
    const Description d = Describe(s, contacts);
    if (d.cf == node.cf && d.grasp == node.grasp) continue;
    if (!d.legal) return std::nullopt;
    return Child(node, d, s, "edge " + std::to_string(f) + (sign > 0 ? "+" : "-"), std::move(segment));
  }
  return std::nullopt;
}

std::vector<CfNode> Search::Expand(const CfNode& node) {
  std::vector<CfNode> children;
  if (node.grasp == GraspCondition::kForceClosure) {
    const std::vector<std::vector<double>> dirs = SpokeDirections();
    for (std::size_t k = 0; k < dirs.size(); ++k)
      if (auto c = Spoke(node, static_cast<int>(k), dirs[k])) children.push_back(std::move(*c));
  } else if (node.grasp == GraspCondition::kFormClosure && hand_.num_fingers() >= 2) {
    for (int f = 0; f < 2; ++f)
      for (double sign : {1.0, -1.0})
        if (auto c = EdgeSearch(node, f, sign)) children.push_back(std::move(*c));
  }
  if (scene_.planner.method == PlannerMethod::kThesis) return children;
  // Contact-constrained moves, in force and form closure alike.
  const std::vector<contact::Contact> contacts = finder_.Find(node.state.X_WO, hand_.PolygonPoses(node.state.joints_rad));
  for (const FamilyMove& move : FamilyMoves(node, contacts))
    for (double sign : {1.0, -1.0}) {
      if (OutOfTime()) return children;
      if (auto c = FollowFamily(node, contacts, move, sign)) children.push_back(std::move(*c));
    }
  for (int f = 0; f < hand_.num_fingers(); ++f)
    if (auto c = Reclose(node, contacts, f)) children.push_back(std::move(*c));
  return children;
}

// The contacts a node's families keep: every touching contact, and (with four or more) every
// set less one (the released contact lifts off or the move stops). Joints that move no kept
// contact are pinned; a family with more than one free direction is cut to a curve by at most
// one object pin (roll about a palm vertex, or slide at fixed angle) and joint pins (one finger
// moves while the others hold) — every combination, kept when it leaves exactly one free
// direction.
std::vector<Search::FamilyMove> Search::FamilyMoves(const CfNode& node,
                                                    const std::vector<contact::Contact>& contacts) const {
  const std::vector<contact::Contact> touching = TouchingOnly(contacts);
  std::vector<std::vector<contact::Contact>> sets = {touching};
  if (touching.size() >= 4)
    for (std::size_t i = 0; i < touching.size(); ++i) {
      std::vector<contact::Contact> less = touching;
      less.erase(less.begin() + static_cast<std::ptrdiff_t>(i));
      sets.push_back(std::move(less));
    }
  const int n = hand_.num_joints();
  const geometry::Pose2 X_PW = hand_.def().palm.X_WP.Inverse();
  std::vector<FamilyMove> moves;
  for (std::size_t set = 0; set < sets.size(); ++set) {
    const std::vector<contact::Contact>& kept = sets[set];
    if (kept.size() < 3) continue;
    mechanics::FamilyDef base;
    base.kept = kept;
    std::vector<int> moving;  // joints that move some kept contact
    for (int j = 0; j < n; ++j) {
      bool moves_contact = false;
      for (const auto& c : kept)
        moves_contact = moves_contact || (c.hand_polygon >= j + 1 && hand_.FingerOfPolygon(c.hand_polygon) ==
                                                                          hand_.FingerOfPolygon(j + 1));
      if (moves_contact) moving.push_back(j);
      else base.pins.push_back({mechanics::PinKind::kJoint, j, node.state.joints_rad[j]});
    }
    const std::string name = set == 0 ? "keep" : "release " + std::to_string(set - 1);
    const mechanics::ContactFamily family(hand_, finder_.object(), base);
    const Eigen::VectorXd z = family.ToZ(node.state);
    const int d = family.Dimension(z);
    if (d < 1) continue;
    if (d == 1) {
      moves.push_back({base, name});
      continue;
    }
    // Cut to a curve by d - 1 pins: at most one object pin (roll about a palm vertex, or
    // slide at a fixed angle) and the rest moving joints held still (one finger moves while
    // the others hold) — every combination that leaves exactly one free direction.
    std::vector<std::pair<mechanics::Pin, std::string>> object_pins = {{{}, ""}};
    for (const auto& c : kept)
      if (c.hand_polygon == 0 && c.kind == contact::ContactKind::kVertexEdge)
        object_pins.push_back({{mechanics::PinKind::kVertexPalmX, c.object_feature,
                                (X_PW * (node.state.X_WO * finder_.object().vertex(c.object_feature))).x},
                               " roll " + std::to_string(c.object_feature)});
    object_pins.push_back({{mechanics::PinKind::kObjectAngle, 0, node.state.X_WO.angle_rad()}, " slide"});
    for (std::size_t o = 0; o < object_pins.size(); ++o) {
      const int joint_pins = d - 1 - (o == 0 ? 0 : 1);
      if (joint_pins < 0 || joint_pins > static_cast<int>(moving.size())) continue;
      std::vector<std::vector<int>> combos;
      std::vector<int> pick;
      std::function<void(std::size_t)> choose = [&](std::size_t from) {
        if (static_cast<int>(pick.size()) == joint_pins) {
          combos.push_back(pick);
          return;
        }
        for (std::size_t i = from; i < moving.size(); ++i) {
          pick.push_back(moving[i]);
          choose(i + 1);
          pick.pop_back();
        }
      };
      choose(0);
      for (const auto& combo : combos) {
        mechanics::FamilyDef def = base;
        std::string label = name + object_pins[o].second;
        if (o > 0) def.pins.push_back(object_pins[o].first);
        for (int j : combo) {
          def.pins.push_back({mechanics::PinKind::kJoint, j, node.state.joints_rad[j]});
          label += " q" + std::to_string(j);
        }
        const mechanics::ContactFamily pinned(hand_, finder_.object(), def);
        if (pinned.Dimension(z) == 1) moves.push_back({std::move(def), std::move(label)});
      }
    }
  }
  return moves;
}

// Follows one family from the node (contact-constrained move): each increment predicts the next
// point of the curve (at most kFamilyIncrement of a step in any joint or object coordinate),
// corrects onto it, and hands its joint angles to the quasi-static step; the move goes on only
// while the mechanics follow the curve — the solved pose within 1e-6 (scaled length) of the
// family's and every kept contact touching. An increment whose pose solve fails or jumps
// (kPoseFailed, kDiscontinuous: e.g. a finger vertex swinging into the object) is halved down
// to min_step_rad. The move ends with a child where the CF or grasp condition changes, where a
// contact in the epsilon band comes to touch (the curve is solved to that point exactly), and
// where the mechanics leave the curve — a kept contact's force would turn negative and the
// object releases it: the child is the state the mechanics reached, with one contact fewer
// touching.
std::optional<CfNode> Search::FollowFamily(const CfNode& node, const std::vector<contact::Contact>& contacts_at_node,
                                           const FamilyMove& move, double sign) {
  const mechanics::ContactFamily family(hand_, finder_.object(), move.def);
  const double R = finder_.object().BoundingRadius();
  const double largest = kFamilyIncrement * scene_.planner.step_rad;
  Eigen::VectorXd z = family.ToZ(node.state);
  std::optional<Eigen::VectorXd> t = family.Tangent(z, nullptr, sign);
  if (!t) return std::nullopt;
  const std::string name = move.name + (sign > 0 ? "+" : "-");
  HandObjectState s = node.state;
  std::vector<contact::Contact> contacts = contacts_at_node;
  std::vector<HandObjectState> segment;
  auto is_kept = [&](const contact::Contact& c) {
    for (const auto& k : move.def.kept)
      if (contact::Features(k) == contact::Features(c)) return true;
    return false;
  };
  double increment = largest;
  // Where letting go of a kept contact becomes possible (a flat finger's end whose force the
  // others can take over), the move ends: that node's release moves start there.
  const bool watch_release = move.def.kept.size() >= 4;
  std::vector<contact::FeatureKey> releasable;
  if (watch_release) releasable = Releasable(s, contacts);
  for (int accepted = 0; accepted < kMaxIncrementsPerMove && !OutOfTime();) {
    if (increment < scene_.planner.min_step_rad) {
      // No smaller increment follows the curve further: the next moves start at the last state
      // the mechanics reached on it.
      if (segment.empty()) return std::nullopt;
      return Child(node, Describe(s, contacts), s, name, std::move(segment));
    }
    // Predict and correct: at most `increment` in any coordinate.
    std::optional<Eigen::VectorXd> next = family.Step(z, *t, increment / t->cwiseAbs().maxCoeff());
    // The corrected point must lie ahead along the tangent by a clear margin (no decision on the
    // sign of a vanishing dot product).
    const double ahead = 1e-3 * increment;
    if (!next || (*next - z).cwiseAbs().maxCoeff() > 2.0 * increment || (*next - z).dot(*t) <= ahead) {
      increment *= 0.5;
      continue;
    }
    // A contact in the band that the curve would push into: stop the curve where it touches.
    bool landed = false;
    const contact::Contact* deepest = nullptr;
    // Landing well inside the touching tolerance, so that the pose solve (which lets a feature
    // it does not keep penetrate by 1e-9 R at most) never meets a contact the curve crossed.
    double deepest_gap = -1e-3 * contact::kTouchingTolerance * std::max(1.0, R);
    for (const auto& c : contacts) {
      if (is_kept(c)) continue;
      const double g = family.Gap(*next, c);
      if (g < deepest_gap) {
        deepest = &c;
        deepest_gap = g;
      }
    }
    if (deepest != nullptr) {
      const std::optional<Eigen::VectorXd> land = family.Land(*next, *deepest);
      if (!land || (*land - z).cwiseAbs().maxCoeff() > 2.0 * increment || (*land - z).dot(*t) <= ahead) return std::nullopt;
      next = land;
      landed = true;
    }
    const HandObjectState target = family.FromZ(*next);
    if (!hand_.WithinLimits(target.joints_rad)) return std::nullopt;
    ++steps_;
    const mechanics::StepResult r =
        mechanics::QuasiStaticStep(hand_, finder_, scene_.g_ext_W, s, target.joints_rad, StepOptions(&contacts));
    if (r.outcome == MotionOutcome::kPoseFailed || r.outcome == MotionOutcome::kDiscontinuous) {
      increment *= 0.5;
      continue;
    }
    if (r.outcome != MotionOutcome::kReached) return std::nullopt;
    const Description d = Describe(r.state, r.contacts);
    if (!d.legal) return std::nullopt;
    const Eigen::VectorXd z_done = family.ToZ(r.state);
    bool follows = (z_done.head<3>() - next->head<3>()).cwiseAbs().maxCoeff() <= 1e-6;
    const std::vector<geometry::Pose2> X_WH = hand_.PolygonPoses(r.state.joints_rad);
    for (const auto& k : move.def.kept) {
      contact::Contact c = k;
      c.gap = mechanics::EvaluateGap(k, finder_.object(), r.state.X_WO, hand_.polygon(k.hand_polygon), X_WH[k.hand_polygon]).gap;
      follows = follows && contact::Touching(c, R);
    }
    s = r.state;
    contacts = r.contacts;
    segment.push_back(s);
    ++accepted;
    // Off the curve: the object released a kept contact; the next moves start here.
    if (!follows || !(d.cf == node.cf) || d.grasp != node.grasp || landed) return Child(node, d, s, name, std::move(segment));
    if (watch_release) {
      std::vector<contact::FeatureKey> now = Releasable(s, contacts);
      const bool gained = !std::includes(releasable.begin(), releasable.end(), now.begin(), now.end());
      if (gained) return Child(node, d, s, name, std::move(segment));
      releasable = std::move(now);
    }
    z = z_done;
    t = family.Tangent(z, &*t);
    if (!t) return Child(node, d, s, name, std::move(segment));
    increment = std::min(largest, 2.0 * increment);
  }
  return std::nullopt;
}

// Re-close a finger that touches nothing (thesis §4.4's compliant placement as a move of its
// own): joint 0 sweeps toward the object until the finger touches; the object does not move, so
// every piece must hold it without that finger.
std::optional<CfNode> Search::Reclose(const CfNode& node, const std::vector<contact::Contact>& contacts, int f) {
  const double R = finder_.object().BoundingRadius();
  for (const auto& c : contacts)
    if (hand_.FingerOfPolygon(c.hand_polygon) == f && contact::Touching(c, R)) return std::nullopt;
  const std::size_t j = static_cast<std::size_t>(hand_.FirstJoint(f));
  const double close = ClosingSign(node.state, f);
  const geometry::JointRange range = hand_.limits(static_cast<int>(j));
  const mechanics::CloseResult closed = mechanics::CloseFinger(hand_, finder_.object(), node.state.X_WO, node.state.joints_rad,
                                                               f, node.state.joints_rad[j], close > 0 ? range.upper_rad : range.lower_rad);
  if (closed.status != mechanics::CloseStatus::kTouched) return std::nullopt;
  const double from = node.state.joints_rad[j];
  if (closed.angle_rad == from) return std::nullopt;
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(closed.angle_rad - from) / scene_.planner.step_rad)));
  std::vector<HandObjectState> segment;
  for (int i = 1; i <= pieces; ++i) {
    HandObjectState t = node.state;
    t.joints_rad[j] = i == pieces ? closed.angle_rad : from + (closed.angle_rad - from) * i / pieces;
    if (!Describe(t, finder_.Find(t.X_WO, hand_.PolygonPoses(t.joints_rad))).legal) return std::nullopt;
    segment.push_back(t);
  }
  const HandObjectState& s = segment.back();
  const Description d = Describe(s, finder_.Find(s.X_WO, hand_.PolygonPoses(s.joints_rad)));
  if (!d.legal) return std::nullopt;
  return Child(node, d, s, "close " + std::to_string(f), std::move(segment));
}

std::optional<std::vector<HandObjectState>> Search::Connect(const CfNode& a, const CfNode& b) {
  return Line(a.state, b.state, a.cf);
}

std::optional<std::vector<HandObjectState>> Search::Line(const HandObjectState& from, const HandObjectState& to,
                                                         const contact::ContactFormation& cf) {
  const int n = hand_.num_joints();
  double span = 0.0;
  for (int k = 0; k < n; ++k) span = std::max(span, std::abs(to.joints_rad[k] - from.joints_rad[k]));
  const int pieces = std::max(1, static_cast<int>(std::ceil(span / scene_.planner.step_rad)));
  std::vector<HandObjectState> states;
  HandObjectState s = from;
  std::vector<contact::Contact> contacts;  // at s after the first piece
  // One quasi-static step to q that stays legal and in `cf`; with the contact method a step whose
  // pose solve fails or jumps (the piece crosses too much of a curved contact manifold at
  // once) is taken in two halves, recursively down to min_step_rad.
  std::function<bool(const std::vector<double>&, double)> step_to = [&](const std::vector<double>& q, double size) {
    ++steps_;
    const mechanics::StepResult r = mechanics::QuasiStaticStep(hand_, finder_, scene_.g_ext_W, s, q,
                                                               StepOptions(states.empty() ? nullptr : &contacts));
    if ((r.outcome == MotionOutcome::kPoseFailed || r.outcome == MotionOutcome::kDiscontinuous) &&
        scene_.planner.method != PlannerMethod::kThesis && 0.5 * size >= scene_.planner.min_step_rad) {
      std::vector<double> mid(q.size());
      for (std::size_t k = 0; k < q.size(); ++k) mid[k] = 0.5 * (s.joints_rad[k] + q[k]);
      return step_to(mid, 0.5 * size) && step_to(q, 0.5 * size);
    }
    if (r.outcome != MotionOutcome::kReached) return false;
    const Description d = Describe(r.state, r.contacts);
    if (!(d.cf == cf) || !d.legal) return false;
    s = r.state;
    contacts = r.contacts;
    states.push_back(s);
    return true;
  };
  for (int i = 1; i <= pieces; ++i) {
    std::vector<double> q(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k)
      q[k] = i == pieces ? to.joints_rad[k] : from.joints_rad[k] + (to.joints_rad[k] - from.joints_rad[k]) * i / pieces;
    if (OutOfTime() || !step_to(q, span / pieces)) return std::nullopt;
  }
  // The line must end at `to`'s pose (the other tree's entry into the CF).
  const double scale = std::max(1.0, finder_.object().BoundingRadius());
  const geometry::Vec2 dp = s.X_WO.translation() - to.X_WO.translation();
  if (geometry::Norm(dp) > 1e-7 * scale ||
      std::abs(geometry::WrapAngle(s.X_WO.angle_rad() - to.X_WO.angle_rad())) > 1e-7)
    return std::nullopt;
  if (!states.empty()) states.back() = to;  // the other end's own state, bit for bit
  return states;
}

// Shortcuts inside each CF: from state i, the straight joint line (Line: every state re-solved
// by the quasi-static step, legal, in i's CF, ending at the other state's pose) to the farthest
// of i + 2, i + 4, i + 8, ... in the same run of one CF that it reaches, replacing the states
// between; where none is reached, the next state is kept. Stretches that are already straight
// in joint space are left alone. The caller replays the result before using it.
std::vector<HandObjectState> Search::Shorten(const std::vector<HandObjectState>& states) {
  std::vector<contact::ContactFormation> cfs;  // of every state (no grasp classification needed)
  for (const HandObjectState& s : states)
    cfs.push_back(contact::ContactFormation::FromContacts(finder_.Find(s.X_WO, hand_.PolygonPoses(s.joints_rad)),
                                                          finder_.object().size(), sizes_));
  std::vector<double> along = {0.0};  // joint path length from states[0]
  for (std::size_t i = 1; i < states.size(); ++i) along.push_back(along.back() + JointDistance(states[i - 1].joints_rad, states[i].joints_rad));
  std::vector<HandObjectState> out = {states.front()};
  std::size_t i = 0;
  while (i + 1 < states.size()) {
    std::size_t end = i;
    while (end + 1 < states.size() && cfs[end + 1] == cfs[i]) ++end;
    std::optional<std::vector<HandObjectState>> best;
    std::size_t best_j = i;
    for (std::size_t hop = 2; i + hop <= end && !OutOfTime(); hop *= 2) {
      const std::size_t j = i + hop;
      // Nothing to gain on a stretch that is straight already (to 1e-6 of its length).
      if (along[j] - along[i] <= (1.0 + 1e-6) * JointDistance(states[i].joints_rad, states[j].joints_rad)) continue;
      std::optional<std::vector<HandObjectState>> line = Line(states[i], states[j], cfs[i]);
      if (!line) break;
      best = std::move(line);
      best_j = j;
    }
    if (best) {
      out.insert(out.end(), best->begin(), best->end());
      i = best_j;
    } else {
      out.push_back(states[i + 1]);
      ++i;
    }
  }
  return out;
}

std::vector<TrajectorySample> Search::Sample(const std::vector<HandObjectState>& states) const {
  std::vector<TrajectorySample> out;
  double t = 0.0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (i > 0) {
      double dq = 0.0;
      for (std::size_t k = 0; k < states[i].joints_rad.size(); ++k)
        dq = std::max(dq, std::abs(states[i].joints_rad[k] - states[i - 1].joints_rad[k]));
      t += dq / scene_.planner.joint_speed_rad_s;
    }
    const GraspReport g = DescribeState(hand_, finder_, scene_.g_ext_W, states[i]);
    TrajectorySample sample;
    sample.t_s = t;
    sample.state = states[i];
    sample.grasp = g.grasp;
    sample.contacts = g.contacts;
    sample.forces = g.forces;
    out.push_back(std::move(sample));
  }
  return out;
}

// The self-check (docs/formats.md §3): a failure is a bug in the planner, never a written plan.
void Search::Verify(const std::vector<TrajectorySample>& trajectory, const HandObjectState& first,
                    const HandObjectState& last) const {
  const double eps = finder_.options().epsilon;
  REGRASP_DEMAND(!trajectory.empty());
  REGRASP_DEMAND(trajectory.front().state.joints_rad == first.joints_rad);
  REGRASP_DEMAND(trajectory.back().state.joints_rad == last.joints_rad);
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const TrajectorySample& s = trajectory[i];
    const std::string at = "trajectory sample " + std::to_string(i);
    REGRASP_DEMAND_MSG(hand_.WithinLimits(s.state.joints_rad), at + " leaves the joint limits");
    const auto X_WH = hand_.PolygonPoses(s.state.joints_rad);
    const double pen = contact::MaxPenetration(finder_.object(), s.state.X_WO, hand_.polygons(), X_WH);
    REGRASP_DEMAND_MSG(pen <= eps, at + " penetrates by " + std::to_string(pen));
    REGRASP_DEMAND_MSG(s.contacts.size() >= 3, at + " has fewer than three contacts");
    for (std::size_t k = 0; k < s.contacts.size(); ++k) {
      const contact::Contact& c = s.contacts[k];
      REGRASP_DEMAND_MSG(std::abs(c.gap) < eps, at + " has a contact beyond epsilon");
      REGRASP_DEMAND_MSG(s.forces[k] == 0.0 || contact::Touching(c, finder_.object().BoundingRadius()),
                         at + " has force on a contact that does not touch");
    }
    REGRASP_DEMAND_MSG(s.grasp == "form_closure" || s.grasp == "force_closure", at + " is " + s.grasp);
    const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(s.contacts, s.state.X_WO.translation());
    const Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(s.forces.data(), static_cast<Eigen::Index>(s.forces.size()));
    const double imbalance = (W * c + mechanics::ExternalWrench(scene_.g_ext_W)).norm();
    REGRASP_DEMAND_MSG(imbalance <= 1e-9 * geometry::Norm(scene_.g_ext_W) * std::max(1.0, finder_.object().BoundingRadius()),
                       at + " is not in equilibrium (" + std::to_string(imbalance) + ")");
    if (i > 0) {
      for (std::size_t k = 0; k < s.state.joints_rad.size(); ++k)
        REGRASP_DEMAND_MSG(std::abs(s.state.joints_rad[k] - trajectory[i - 1].state.joints_rad[k]) <=
                               scene_.planner.step_rad * (1.0 + 1e-9),
                           at + ": joint " + std::to_string(k) + " jumps more than step_deg");
    }
  }
}

Plan Search::Run() {
  Plan plan;
  plan.scene = scene_.name;
  CfNode start_root, goal_root;
  start_root.state = Root(scene_.start, "start");
  goal_root.state = Root(scene_.goal, "goal");
  for (CfNode* root : {&start_root, &goal_root}) {
    const auto contacts = finder_.Find(root->state.X_WO, hand_.PolygonPoses(root->state.joints_rad));
    const Description d = Describe(root->state, contacts);
    root->cf = d.cf;
    root->grasp = d.grasp;
    if (!d.legal) {
      plan.status = PlanStatus::kExhausted;
      plan.message = std::string(root == &start_root ? "start" : "goal") + " grasp is not a legal stable grasp (" +
                     std::string(mechanics::ToString(d.grasp)) + ", " + d.cf.ToString() + ")";
      return Finish(plan, CfTree(start_root, Tolerance()), CfTree(goal_root, Tolerance()));
    }
  }
  if (scene_.planner.method != PlannerMethod::kThesis) {
    for (CfNode* root : {&start_root, &goal_root}) SetTouching(root);
  }
  CfTree trees[2] = {CfTree(start_root, Tolerance()), CfTree(goal_root, Tolerance())};
  if (options_.on_node) {
    options_.on_node(0, trees[0].node(0));
    options_.on_node(1, trees[1].node(0));
  }
  if (scene_.planner.method == PlannerMethod::kThesis) return GrowByRows(std::move(plan), trees);
  return GrowBestFirst(std::move(plan), trees);
}

std::optional<Plan> Search::TryConnect(const Plan& plan_so_far, const CfTree (&trees)[2], int a_id, int b_id) {
  tried_.insert({a_id, b_id});
  const CfNode& a = trees[0].node(a_id);
  const CfNode& b = trees[1].node(b_id);
  const auto line = Connect(a, b);
  if (!line) {
    ++failed_connections_;
    return std::nullopt;
  }
  if (scene_.planner.method != PlannerMethod::kThesis && b.id != 0 && !GoalMoveReversesFinely(trees[1], b.id)) {
    // Its own move is the first of the goal tree's part a plan plays; it would fail there.
    ++failed_replays_;
    last_replay_failure_ = "goal-tree node " + std::to_string(b.id) + "'s move does not reverse at the replay's resolution";
    return std::nullopt;
  }
  const std::vector<HandObjectState> states = Stitch(trees[0], a.id, *line, trees[1], b.id);
  // Forward validity: the goal tree's segments were grown backward in time; the stitched
  // motion must be what the mechanics do when the fingers are driven forward along it.
  // The start tree's part, root to a, is replayed move by move, each move once (PrefixOf); the
  // rest continues from where that replay got to (the same replay as the whole).
  const PrefixReplay& prefix = PrefixOf(trees[0], a.id);
  ReplayResult replay = prefix.result;
  if (replay.status == ReplayStatus::kReplays) {
    std::vector<HandObjectState> rest = {replay.final_state};
    rest.insert(rest.end(), states.begin() + static_cast<std::ptrdiff_t>(prefix.samples), states.end());
    replay = ReplayStates(hand_, finder_, scene_.g_ext_W, rest, PlannerReplayOptions());
    steps_ += replay.steps;
  }
  if (replay.status != ReplayStatus::kReplays) {
    ++failed_replays_;
    last_replay_failure_ = replay.message;
    return std::nullopt;
  }
  std::vector<HandObjectState> plan_states = states;
  if (scene_.planner.method != PlannerMethod::kThesis && options_.shorten) {
    // Plan quality: the shortcut plan, if it has fewer samples and replays forward as a
    // whole (its joint path is never longer: each replaced stretch becomes the straight
    // line between its ends).
    std::vector<HandObjectState> shorter = Shorten(states);
    if (shorter.size() < states.size()) {
      const ReplayResult r = ReplayStates(hand_, finder_, scene_.g_ext_W, shorter, PlannerReplayOptions());
      steps_ += r.steps;
      if (r.status == ReplayStatus::kReplays) plan_states = std::move(shorter);
    }
  }
  Plan plan = plan_so_far;
  const std::vector<int> up = trees[0].PathFromRoot(a.id);
  for (int id : up) plan.path.push_back({"start", id, trees[0].node(id).cf.ToString(),
                                         std::string(mechanics::ToString(trees[0].node(id).grasp))});
  for (int x = b.id; x >= 0; x = trees[1].node(x).parent)
    plan.path.push_back({"goal", x, trees[1].node(x).cf.ToString(), std::string(mechanics::ToString(trees[1].node(x).grasp))});
  plan.trajectory = Sample(plan_states);
  Verify(plan.trajectory, trees[0].node(0).state, trees[1].node(0).state);
  plan.status = PlanStatus::kFound;
  plan.message = "found: the trees meet in " + a.cf.ToString();
  if (failed_connections_ > 0 || failed_replays_ > 0)
    plan.message += " (before: " + std::to_string(failed_connections_) +
                    " straight-line connections through shared CFs failed, " + std::to_string(failed_replays_) +
                    " stitched plans did not replay forward)";
  return Finish(plan, trees[0], trees[1]);
}

// The thesis' growth (§4.5): connect through every CF both trees hold (in the start tree's node
// order), then grow one row of each tree; exhausted when neither adds a node.
Plan Search::GrowByRows(Plan plan, CfTree (&trees)[2]) {
  bool growing[2] = {true, true};
  for (int row = 0;; ++row) {
    std::vector<std::pair<int, int>> pairs;
    for (const CfNode& a : trees[0].nodes())
      for (int b_id : trees[1].Find(a.cf, a.grasp))
        if (!tried_.count({a.id, b_id})) pairs.push_back({a.id, b_id});
    for (const auto& [a_id, b_id] : pairs) {
      if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      if (std::optional<Plan> found = TryConnect(plan, trees, a_id, b_id)) return std::move(*found);
    }
    if (!growing[0] && !growing[1]) return Exhausted(std::move(plan), trees);
    for (int t = 0; t < 2; ++t) {
      if (!growing[t]) continue;
      bool added = false;
      for (int id : trees[t].Row(row)) {
        const CfNode parent = trees[t].node(id);
        if (options_.on_expand) options_.on_expand(t, parent);
        for (CfNode& child : Expand(parent)) {
          if (t == 1 && !ReversalReplays(parent, child)) {
            ++irreversible_moves_;
            continue;
          }
          const int added_id = trees[t].Add(std::move(child));
          if (added_id >= 0) {
            added = true;
            if (options_.on_node) options_.on_node(t, trees[t].node(added_id));
          }
          if (trees[t].size() >= scene_.planner.max_nodes) return NodeBudget(std::move(plan), trees, t);
        }
        if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      }
      growing[t] = added;
    }
  }
}

double Search::Separation(const HandObjectState& a, const HandObjectState& b) const {
  const double R = std::max(1.0, finder_.object().BoundingRadius());
  const double dtheta = geometry::WrapAngle(a.X_WO.angle_rad() - b.X_WO.angle_rad());
  const double dp = geometry::Distance(a.X_WO.translation(), b.X_WO.translation()) / R;
  const double dq = JointDistance(a.joints_rad, b.joints_rad);
  return std::sqrt(dtheta * dtheta + dp * dp + dq * dq);
}

// Separations (dimensionless: radians and sizes) closer than this are one value when the
// growth picks the next node to expand; far above round-off (1e-16 relative), far below the
// difference one planner step makes (1.5 deg = 0.026).
constexpr double kSeparationTie = 1e-9;

// The contact method's growth: the trees grow toward each other. The next node expanded (of
// either tree) is the one nearest to the other tree (Separation to its nearest node; the tree
// and id break ties); a node's children are tried for a connection to the other tree's entries
// into the same CF as they enter (the shallowest first). Exhausted when every node of both
// trees has been expanded (or found unable to carry a plan: the gates below).
Plan Search::GrowBestFirst(Plan plan, CfTree (&trees)[2]) {
  std::vector<double> nearest[2];
  std::vector<bool> expanded[2];
  auto enter = [&](int t, int id) {
    const CfNode& n = trees[t].node(id);
    double d = std::numeric_limits<double>::infinity();
    for (const CfNode& m : trees[1 - t].nodes()) {
      const double sep = Separation(n.state, m.state);
      d = std::min(d, sep);
      auto& other = nearest[1 - t][static_cast<std::size_t>(m.id)];
      other = std::min(other, sep);
    }
    nearest[t].push_back(d);
    expanded[t].push_back(false);
  };
  nearest[0].push_back(std::numeric_limits<double>::infinity());
  expanded[0].push_back(false);
  enter(1, 0);
  // Connections of a new node of tree t to the other tree's entries into its CF.
  auto connect = [&](int t, int id) -> std::optional<Plan> {
    const CfNode& n = trees[t].node(id);
    std::vector<int> others = trees[1 - t].Find(n.cf, n.grasp);
    std::stable_sort(others.begin(), others.end(), [&](int x, int y) {
      return trees[1 - t].node(x).row < trees[1 - t].node(y).row;
    });
    for (int m : others) {
      const int a_id = t == 0 ? id : m;
      const int b_id = t == 0 ? m : id;
      if (tried_.count({a_id, b_id})) continue;
      if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      if (std::optional<Plan> found = TryConnect(plan, trees, a_id, b_id)) return found;
    }
    return std::nullopt;
  };
  if (std::optional<Plan> done = connect(0, 0)) return std::move(*done);
  for (;;) {
    // The smallest separation, then the first node (start tree first, then by id) within a
    // relative kSeparationTie of it: separations that differ only by round-off (a mirrored or
    // rotated description of the same problem) are a tie, broken by the trees' own order.
    double least = std::numeric_limits<double>::infinity();
    for (int u = 0; u < 2; ++u)
      for (std::size_t k = 0; k < nearest[u].size(); ++k)
        if (!expanded[u][k]) least = std::min(least, nearest[u][k]);
    int t = -1, id = -1;
    for (int u = 0; u < 2 && t < 0; ++u)
      for (std::size_t k = 0; k < nearest[u].size(); ++k)
        if (!expanded[u][k] && nearest[u][k] <= least + kSeparationTie * std::max(1.0, least)) {
          t = u;
          id = static_cast<int>(k);
          break;
        }
    if (t < 0) return Exhausted(std::move(plan), trees);
    expanded[t][static_cast<std::size_t>(id)] = true;
    const CfNode parent = trees[t].node(id);
    // A goal-tree move entered on its reversal at its own increments; before the tree grows
    // from it, also at the plan's replay resolution. One that reverses only coarsely steps over
    // a moment where the object is locked and a finger would push into it: every plan through
    // it (its subtree's) would fail its replay, so it is not grown from. (Checked here, not
    // on entry: most goal-tree nodes are never expanded, and the check costs ten times the
    // coarse one.)
    if (t == 1 && id != 0 && !GoalMoveReversesFinely(trees[1], id)) {
      ++irreversible_moves_;
      if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      continue;
    }
    // Likewise a start-tree node whose path from the start grasp does not replay forward at
    // that resolution: every plan through it would fail there.
    if (t == 0 && id != 0 && PrefixOf(trees[0], id).result.status != ReplayStatus::kReplays) {
      ++unreplayable_moves_;
      if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      continue;
    }
    if (options_.on_expand) options_.on_expand(t, parent);
    std::vector<CfNode> children = Expand(parent);
    OrderChildren(parent, &children);
    for (CfNode& child : children) {
      SetTouching(&child);
      if (trees[t].IsDuplicate(child)) continue;
      // The goal tree grows backward in time: a plan plays its moves reversed. A move whose
      // reversal the mechanics do not follow (a push reversed is a retreat nothing follows on
      // a frictionless palm) cannot be on any plan; it is not added.
      if (t == 1 && !ReversalReplays(parent, child)) {
        ++irreversible_moves_;
        continue;
      }
      const int added_id = trees[t].Add(std::move(child));
      REGRASP_DEMAND(added_id >= 0);
      enter(t, added_id);
      if (options_.on_node) options_.on_node(t, trees[t].node(added_id));
      if (std::optional<Plan> done = connect(t, added_id)) return std::move(*done);
      if (trees[t].size() >= scene_.planner.max_nodes) return NodeBudget(std::move(plan), trees, t);
    }
    if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
  }
}

Plan Search::Exhausted(Plan plan, const CfTree (&trees)[2]) const {
  plan.status = PlanStatus::kExhausted;
  plan.message = "exhausted: neither tree can add a node (no plan at this resolution)";
  if (failed_connections_ > 0)
    plan.message += "; " + std::to_string(failed_connections_) + " straight-line connections through shared CFs failed";
  if (failed_replays_ > 0)
    plan.message += "; " + std::to_string(failed_replays_) + " stitched plans did not replay forward (last: " +
                    last_replay_failure_ + ")";
  if (irreversible_moves_ > 0)
    plan.message += "; " + std::to_string(irreversible_moves_) + " goal-tree moves do not replay reversed";
  if (unreplayable_moves_ > 0)
    plan.message += "; " + std::to_string(unreplayable_moves_) + " start-tree paths do not replay forward";
  return Finish(plan, trees[0], trees[1]);
}

Plan Search::NodeBudget(Plan plan, const CfTree (&trees)[2], int t) const {
  plan.status = PlanStatus::kBudget;
  plan.message = std::string("budget: max_nodes ") + std::to_string(scene_.planner.max_nodes) + " reached in the " +
                 (t == 0 ? "start" : "goal") + " tree";
  return Finish(plan, trees[0], trees[1]);
}

const Search::PrefixReplay& Search::PrefixOf(const CfTree& start, int id) {
  std::vector<int> chain;
  for (int x = id; x >= 0 && !prefix_replays_.count(x); x = start.node(x).parent) chain.push_back(x);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const CfNode& n = start.node(*it);
    PrefixReplay p;
    if (n.parent < 0) {
      p.result.final_state = n.state;  // the root: nothing to replay
      p.samples = 1;
    } else {
      const PrefixReplay& up = prefix_replays_.at(n.parent);
      p.samples = up.samples + n.segment.size();
      if (up.result.status != ReplayStatus::kReplays) {
        p.result = up.result;
        p.result.steps = 0;
      } else {
        std::vector<HandObjectState> states = {up.result.final_state};
        states.insert(states.end(), n.segment.begin(), n.segment.end());
        p.result = ReplayStates(hand_, finder_, scene_.g_ext_W, states, PlannerReplayOptions());
        steps_ += p.result.steps;
        if (p.result.status != ReplayStatus::kReplays) {
          p.result.sample += static_cast<int>(up.samples) - 1;
          p.result.message = "start-tree node " + std::to_string(n.id) + "'s move: " + p.result.message;
        }
        p.result.max_position_error = std::max(p.result.max_position_error, up.result.max_position_error);
        p.result.max_angle_error_rad = std::max(p.result.max_angle_error_rad, up.result.max_angle_error_rad);
      }
    }
    prefix_replays_.emplace(*it, std::move(p));
  }
  return prefix_replays_.at(id);
}

bool Search::GoalMoveReversesFinely(const CfTree& goal, int id) {
  auto it = goal_fine_.find(id);
  if (it == goal_fine_.end()) {
    const CfNode& n = goal.node(id);
    it = goal_fine_.emplace(id, ReversalReplays(goal.node(n.parent), n, /*fine=*/true)).first;
  }
  return it->second;
}

bool Search::ReversalReplays(const CfNode& parent, const CfNode& child, bool fine) {
  std::vector<HandObjectState> back = {child.state};
  const std::vector<HandObjectState> reversed = ReversedMove(child, parent.state);
  back.insert(back.end(), reversed.begin(), reversed.end());
  ReplayOptions options = PlannerReplayOptions();
  if (!fine) {
    options.subdivisions = 1;
    options.grasp_at_every_sample = false;
  }
  const ReplayResult r = ReplayStates(hand_, finder_, scene_.g_ext_W, back, options);
  steps_ += r.steps;
  return r.status == ReplayStatus::kReplays;
}

Plan Search::OutOfTimeBudget(Plan plan, const CfTree& start, const CfTree& goal) const {
  plan.status = PlanStatus::kBudget;
  plan.message = Cancelled() ? "cancelled"
                             : "budget: time_limit_s " + std::to_string(scene_.planner.time_limit_s) + " ran out";
  return Finish(plan, start, goal);
}

Plan Search::Finish(Plan plan, const CfTree& start, const CfTree& goal) const {
  plan.stats.nodes_start_tree = start.size();
  plan.stats.nodes_goal_tree = goal.size();
  plan.stats.cf_transitions = plan.path.empty() ? 0 : static_cast<int>(plan.path.size()) - 2;
  plan.stats.steps = steps_;
  plan.stats.method = std::string(ToString(scene_.planner.method));
  for (std::size_t i = 1; i < plan.trajectory.size(); ++i)
    plan.stats.joint_path_rad +=
        JointDistance(plan.trajectory[i].state.joints_rad, plan.trajectory[i - 1].state.joints_rad);
  plan.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return plan;
}

}  // namespace

Plan PlanScene(const Scene& scene, const PlanOptions& options) {
  Search search(scene, options);
  return search.Run();
}

}  // namespace regrasp::planner
