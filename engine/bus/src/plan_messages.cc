#include "regrasp/bus/plan_messages.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/bus/lcm_codec.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/formats/plan_stats.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/plan_node_t.hpp"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/trajectory_t.hpp"

namespace regrasp::bus {
namespace {

::regrasp::pose2_t Pose(const geometry::Pose2& X_WO) {
  ::regrasp::pose2_t p;
  p.x = X_WO.translation().x;
  p.y = X_WO.translation().y;
  p.theta_rad = geometry::WrapAngle(X_WO.angle_rad());
  return p;
}

std::int8_t Grasp(mechanics::GraspCondition grasp) {
  switch (grasp) {
    case mechanics::GraspCondition::kFormClosure:
      return ::regrasp::plan_node_t::GRASP_FORM_CLOSURE;
    case mechanics::GraspCondition::kForceClosure:
      return ::regrasp::plan_node_t::GRASP_FORCE_CLOSURE;
    case mechanics::GraspCondition::kUnstable:
      break;
  }
  return ::regrasp::plan_node_t::GRASP_UNSTABLE;
}

}  // namespace

std::int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

PlanPublisher::PlanPublisher(MessagePublisher& bus, Channels channels, std::string request_id)
    : bus_(bus), channels_(std::move(channels)), request_id_(std::move(request_id)) {}

void PlanPublisher::Node(int tree, const planner::CfNode& node) {
  ::regrasp::plan_node_t m{};
  m.utime = NowUtime();
  m.request_id = request_id_;
  m.tree = tree == 0 ? ::regrasp::plan_node_t::TREE_START : ::regrasp::plan_node_t::TREE_GOAL;
  m.node_id = node.id;
  m.parent_id = node.parent;
  m.row = node.row;
  m.cf = node.cf.ToString();
  m.grasp = Grasp(node.grasp);
  m.move = node.move;
  m.joints_rad = node.state.joints_rad;
  m.num_joints = static_cast<std::int32_t>(m.joints_rad.size());
  m.X_WO = Pose(node.state.X_WO);
  bus_.Publish(channels_.PlanNode(), EncodeLcm(m), m.utime);
  ++nodes_;
}

void PlanPublisher::Finish(const planner::Plan& plan) {
  const std::int64_t now = NowUtime();
  if (plan.status == planner::PlanStatus::kFound) {
    ::regrasp::trajectory_t t{};
    t.utime = now;
    t.request_id = request_id_;
    t.scene = plan.scene;
    for (const planner::PathNode& p : plan.path) {
      ::regrasp::path_node_t n{};
      n.tree = p.tree == planner::SceneEnd::kStart ? ::regrasp::plan_node_t::TREE_START
                                                   : ::regrasp::plan_node_t::TREE_GOAL;
      n.node_id = p.node;
      n.cf = p.cf;
      n.grasp = Grasp(p.grasp);
      t.path.push_back(n);
    }
    t.num_path = static_cast<std::int32_t>(t.path.size());
    for (const planner::TrajectorySample& s : plan.trajectory) {
      ::regrasp::trajectory_sample_t out{};
      out.t_s = s.t_s;
      out.grasp = Grasp(s.grasp);
      out.joints_rad = s.state.joints_rad;
      out.num_joints = static_cast<std::int32_t>(out.joints_rad.size());
      out.X_WO = Pose(s.state.X_WO);
      for (std::size_t i = 0; i < s.contacts.size(); ++i) {
        const contact::Contact& c = s.contacts[i];
        ::regrasp::contact_t k{};
        k.hand_polygon = c.hand_polygon;
        k.kind = c.kind == contact::ContactKind::kVertexEdge
                     ? ::regrasp::contact_t::KIND_VERTEX_EDGE
                     : ::regrasp::contact_t::KIND_EDGE_VERTEX;
        k.object_feature = c.object_feature;
        k.hand_feature = c.hand_feature;
        k.p_WC[0] = c.p_WC.x;
        k.p_WC[1] = c.p_WC.y;
        k.n_C_W[0] = c.n_C_W.x;
        k.n_C_W[1] = c.n_C_W.y;
        k.force = s.forces[i];
        out.contacts.push_back(k);
      }
      out.num_contacts = static_cast<std::int32_t>(out.contacts.size());
      t.samples.push_back(std::move(out));
    }
    t.num_samples = static_cast<std::int32_t>(t.samples.size());
    bus_.Publish(channels_.PlanTrajectory(), EncodeLcm(t), now);
  }
  ::regrasp::plan_status_t st{};
  st.utime = now;
  st.request_id = request_id_;
  switch (plan.status) {
    case planner::PlanStatus::kFound:
      st.state = ::regrasp::plan_status_t::STATE_FOUND;
      break;
    case planner::PlanStatus::kExhausted:
      st.state = ::regrasp::plan_status_t::STATE_EXHAUSTED;
      break;
    case planner::PlanStatus::kBudget:
      st.state = ::regrasp::plan_status_t::STATE_BUDGET;
      break;
    case planner::PlanStatus::kCancelled:
      st.state = ::regrasp::plan_status_t::STATE_CANCELLED;
      break;
  }
  st.message = plan.message;
  st.nodes_start_tree = plan.stats.nodes_start_tree;
  st.nodes_goal_tree = plan.stats.nodes_goal_tree;
  st.cf_transitions = plan.stats.cf_transitions;
  st.steps = plan.stats.steps;
  st.elapsed_s = plan.stats.wall_time_s;
  bus_.Publish(channels_.PlanStatus(), EncodeLcm(st), now);
}

// ---- PlanAssembler ------------------------------------------------------------------------

namespace {

// The checked decoder of wire_check.h, as an optional.
template <class T>
std::optional<T> Decode(const std::vector<std::uint8_t>& bytes) {
  T msg;
  if (!DecodeChecked(bytes, &msg)) return std::nullopt;
  return msg;
}

std::optional<mechanics::GraspCondition> GraspOf(std::int8_t grasp) {
  using mechanics::GraspCondition;
  switch (grasp) {
    case ::regrasp::plan_node_t::GRASP_FORM_CLOSURE:
      return GraspCondition::kFormClosure;
    case ::regrasp::plan_node_t::GRASP_FORCE_CLOSURE:
      return GraspCondition::kForceClosure;
    case ::regrasp::plan_node_t::GRASP_UNSTABLE:
      return GraspCondition::kUnstable;
    default:
      return std::nullopt;
  }
}

std::optional<planner::SceneEnd> TreeOf(std::int8_t tree) {
  if (tree == ::regrasp::plan_node_t::TREE_START) return planner::SceneEnd::kStart;
  if (tree == ::regrasp::plan_node_t::TREE_GOAL) return planner::SceneEnd::kGoal;
  return std::nullopt;
}

bool Finite(const ::regrasp::pose2_t& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta_rad);
}

// The path and trajectory of a trajectory_t, refused (nullopt) when they break an invariant
// the plan writers enforce (formats/plan_file.h): a refused message is counted, not thrown later.
std::optional<planner::Plan> PlanOf(const ::regrasp::trajectory_t& t) {
  planner::Plan plan;
  plan.scene = t.scene;
  for (const ::regrasp::path_node_t& n : t.path) {
    const auto tree = TreeOf(n.tree);
    const auto grasp = GraspOf(n.grasp);
    if (!tree || !grasp) return std::nullopt;
    plan.path.push_back({*tree, n.node_id, n.cf, *grasp});
  }
  for (const ::regrasp::trajectory_sample_t& in : t.samples) {
    planner::TrajectorySample s;
    const auto grasp = GraspOf(in.grasp);
    if (!grasp || !std::isfinite(in.t_s) || !Finite(in.X_WO)) return std::nullopt;
    if (!t.samples.empty() && in.num_joints != t.samples.front().num_joints) return std::nullopt;
    for (double q : in.joints_rad)
      if (!std::isfinite(q)) return std::nullopt;
    s.t_s = in.t_s;
    s.grasp = *grasp;
    s.state.joints_rad = in.joints_rad;
    // PlanPublisher sent the wrapped angle; PlanJson wraps again, which leaves it unchanged.
    s.state.X_WO = geometry::Pose2(geometry::Vec2{in.X_WO.x, in.X_WO.y}, in.X_WO.theta_rad);
    std::set<std::tuple<int, int, int, int>> seen;
    for (const ::regrasp::contact_t& k : in.contacts) {
      if (k.kind != ::regrasp::contact_t::KIND_VERTEX_EDGE &&
          k.kind != ::regrasp::contact_t::KIND_EDGE_VERTEX)
        return std::nullopt;
      for (double v : {k.p_WC[0], k.p_WC[1], k.n_C_W[0], k.n_C_W[1], k.force})
        if (!std::isfinite(v)) return std::nullopt;
      if (!seen.insert({k.hand_polygon, k.kind, k.object_feature, k.hand_feature}).second)
        return std::nullopt;
      contact::Contact c;
      c.hand_polygon = k.hand_polygon;
      c.kind = k.kind == ::regrasp::contact_t::KIND_VERTEX_EDGE ? contact::ContactKind::kVertexEdge
                                                                : contact::ContactKind::kEdgeVertex;
      c.object_feature = k.object_feature;
      c.hand_feature = k.hand_feature;
      c.p_WC = {k.p_WC[0], k.p_WC[1]};
      c.n_C_W = {k.n_C_W[0], k.n_C_W[1]};
      s.contacts.push_back(c);
      s.forces.push_back(k.force);
    }
    plan.trajectory.push_back(std::move(s));
  }
  // Finite joint angles can still make an infinite joint path (1e308 rad, then -1e308), whose
  // length AssembledPlan reports and the plan writers refuse as a bug.
  if (!std::isfinite(formats::JointPathRad(plan.trajectory))) return std::nullopt;
  return plan;
}

// The `name` of a scene file's text, or "" when the text is not YAML or names no scene. Only
// the name is read: validating the scene is the daemon's business, not an observer's.
std::string SceneNameOf(const std::string& yaml_text) {
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (root.IsMap()) {
      const YAML::Node name = root["name"];
      if (name && name.IsScalar()) return name.Scalar();
    }
  } catch (const std::exception&) {
  }
  return {};
}

}  // namespace

std::optional<RequestState> RequestStateOf(std::int8_t state) {
  if (state < ::regrasp::plan_status_t::STATE_QUEUED ||
      state > ::regrasp::plan_status_t::STATE_REFUSED_DUPLICATE)
    return std::nullopt;
  return static_cast<RequestState>(state - ::regrasp::plan_status_t::STATE_QUEUED);
}

std::string_view ToString(RequestState state) {
  switch (state) {
    case RequestState::kQueued:
      return "queued";
    case RequestState::kRunning:
      return "running";
    case RequestState::kFound:
      return "found";
    case RequestState::kExhausted:
      return "exhausted";
    case RequestState::kBudget:
      return "budget";
    case RequestState::kError:
      return "error";
    case RequestState::kCancelled:
      return "cancelled";
    case RequestState::kRefusedDuplicate:
      return "refused_duplicate";
  }
  return "?";
}

bool IsFinal(RequestState state) {
  return state != RequestState::kQueued && state != RequestState::kRunning &&
         state != RequestState::kRefusedDuplicate;
}

bool RequestFollower::Add(RequestState state) {
  if (answer_) return true;
  const bool first = !heard_;
  heard_ = true;
  if (state == RequestState::kRefusedDuplicate) {
    if (first) answer_ = state;  // this client sent the duplicate
  } else if (IsFinal(state)) {
    answer_ = state;
  }
  return answer_.has_value();
}

int RequestProgress::missing() const {
  if (!finished()) return 0;
  const int nodes = std::max(0, reported_nodes_start_tree - nodes_start_tree) +
                    std::max(0, reported_nodes_goal_tree - nodes_goal_tree);
  return nodes + (*state == RequestState::kFound && !trajectory ? 1 : 0);
}

PlanAssembler::PlanAssembler(Channels channels) : channels_(std::move(channels)) {}

PlanAssembler::Record& PlanAssembler::RecordFor(const std::string& request_id) {
  const auto [it, inserted] = records_.try_emplace(request_id);
  if (inserted) order_.push_back(request_id);
  last_request_id_ = request_id;
  return it->second;
}

bool PlanAssembler::Add(const BusMessage& message) {
  last_request_id_.clear();
  const std::string& channel = message.channel;
  const auto bad = [this] {
    ++undecodable_;
    return false;
  };
  // True when the request is already closed (the message is then counted and ignored).
  const auto late = [this](const std::string& id) {
    const auto it = records_.find(id);
    if (it == records_.end() || !it->second.progress.finished()) return false;
    ++late_;
    return true;
  };

  if (channel == channels_.PlanNode()) {
    const auto m = Decode<::regrasp::plan_node_t>(message.bytes);
    if (!m || !TreeOf(m->tree)) return bad();
    if (late(m->request_id)) return true;
    RequestProgress& p = RecordFor(m->request_id).progress;
    ++(m->tree == ::regrasp::plan_node_t::TREE_START ? p.nodes_start_tree : p.nodes_goal_tree);
    return true;
  }
  if (channel == channels_.PlanTrajectory()) {
    const auto m = Decode<::regrasp::trajectory_t>(message.bytes);
    if (!m) return bad();
    std::optional<planner::Plan> plan = PlanOf(*m);
    if (!plan) return bad();
    if (late(m->request_id)) return true;
    Record& r = RecordFor(m->request_id);
    r.plan = std::move(*plan);
    r.progress.trajectory = true;
    return true;
  }
  if (channel == channels_.PlanStatus()) {
    const auto m = Decode<::regrasp::plan_status_t>(message.bytes);
    if (!m) return bad();
    const std::optional<RequestState> state = RequestStateOf(m->state);
    if (!state || !std::isfinite(m->elapsed_s)) return bad();
    if (late(m->request_id)) return true;
    Record& r = RecordFor(m->request_id);
    if (*state == RequestState::kRefusedDuplicate) return true;  // about another request
    r.progress.state = *state;
    r.progress.message = m->message;
    if (IsFinal(*state)) {
      r.progress.reported_nodes_start_tree = m->nodes_start_tree;
      r.progress.reported_nodes_goal_tree = m->nodes_goal_tree;
      r.plan.message = m->message;
      r.plan.stats.nodes_start_tree = m->nodes_start_tree;
      r.plan.stats.nodes_goal_tree = m->nodes_goal_tree;
      r.plan.stats.cf_transitions = m->cf_transitions;
      r.plan.stats.steps = m->steps;
      r.plan.stats.wall_time_s = m->elapsed_s;
      if (*state == RequestState::kFound) r.plan.status = planner::PlanStatus::kFound;
      if (*state == RequestState::kExhausted) r.plan.status = planner::PlanStatus::kExhausted;
      if (*state == RequestState::kBudget) r.plan.status = planner::PlanStatus::kBudget;
      newly_finished_.push_back(m->request_id);
    }
    return true;
  }
  if (channel == channels_.PlanRequest()) {
    const auto m = Decode<::regrasp::plan_request_t>(message.bytes);
    if (!m) return bad();
    if (late(m->request_id)) return true;
    Record& r = RecordFor(m->request_id);
    if (r.request_scene.empty()) r.request_scene = SceneNameOf(m->scene_yaml);
    return true;
  }
  return false;
}

std::vector<std::string> PlanAssembler::RequestIds() const { return order_; }

bool PlanAssembler::Finished(const std::string& request_id) const {
  const auto it = records_.find(request_id);
  return it != records_.end() && it->second.progress.finished();
}

std::optional<RequestProgress> PlanAssembler::Progress(const std::string& request_id) const {
  const auto it = records_.find(request_id);
  if (it == records_.end()) return std::nullopt;
  return it->second.progress;
}

std::optional<planner::Plan> PlanAssembler::AssembledPlan(const std::string& request_id) const {
  const auto it = records_.find(request_id);
  if (it == records_.end()) return std::nullopt;
  const Record& r = it->second;
  if (!r.progress.finished()) return std::nullopt;
  switch (*r.progress.state) {
    case RequestState::kFound: {
      if (!r.progress.trajectory) return std::nullopt;
      planner::Plan plan = r.plan;
      // Not in plan_status_t: the length follows from the trajectory (bit for bit the planner's);
      // the method is not carried, so it is "" (not recorded).
      plan.stats.joint_path_rad = formats::JointPathRad(plan.trajectory);
      plan.stats.method.clear();
      return plan;
    }
    case RequestState::kExhausted:
    case RequestState::kBudget: {
      planner::Plan plan;
      plan.scene = r.request_scene.empty() ? request_id : r.request_scene;
      plan.status = r.plan.status;
      plan.message = r.plan.message;
      plan.stats = r.plan.stats;
      plan.stats.joint_path_rad = 0.0;
      plan.stats.method.clear();
      return plan;
    }
    default:
      return std::nullopt;  // error, cancelled
  }
}

std::vector<std::string> PlanAssembler::TakeNewlyFinished() {
  std::vector<std::string> out;
  out.swap(newly_finished_);
  return out;
}

void PlanAssembler::Forget(const std::string& request_id) {
  if (records_.erase(request_id) == 0) return;
  order_.erase(std::remove(order_.begin(), order_.end(), request_id), order_.end());
  newly_finished_.erase(std::remove(newly_finished_.begin(), newly_finished_.end(), request_id),
                        newly_finished_.end());
}

}  // namespace regrasp::bus
