#include "regrasp/io/plan_messages.h"

#include <chrono>
#include <vector>

#include "regrasp/geometry/check.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/plan_node_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/trajectory_t.hpp"

namespace regrasp::io {
namespace {

// lcm-gen's C++ encoder trusts the num_* length fields: every array goes through here.
template <class T>
std::vector<std::uint8_t> Encode(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  REGRASP_DEMAND(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
  return bytes;
}

::regrasp::pose2_t Pose(const geometry::Pose2& X_WO) {
  ::regrasp::pose2_t p;
  p.x = X_WO.translation().x;
  p.y = X_WO.translation().y;
  p.theta_rad = geometry::WrapAngle(X_WO.angle_rad());
  return p;
}

std::int8_t Grasp(const std::string& grasp) {
  if (grasp == "form_closure") return ::regrasp::plan_node_t::GRASP_FORM_CLOSURE;
  if (grasp == "force_closure") return ::regrasp::plan_node_t::GRASP_FORCE_CLOSURE;
  return ::regrasp::plan_node_t::GRASP_UNSTABLE;
}

}  // namespace

std::int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

PlanPublisher::PlanPublisher(MessageBus& bus, Channels channels, std::string request_id)
    : bus_(bus), channels_(std::move(channels)), request_id_(std::move(request_id)) {}

void PlanPublisher::Node(int tree, const planner::CfNode& node) {
  ::regrasp::plan_node_t m;
  m.utime = NowUtime();
  m.request_id = request_id_;
  m.tree = tree == 0 ? ::regrasp::plan_node_t::TREE_START : ::regrasp::plan_node_t::TREE_GOAL;
  m.node_id = node.id;
  m.parent_id = node.parent;
  m.row = node.row;
  m.cf = node.cf.ToString();
  m.grasp = Grasp(std::string(mechanics::ToString(node.grasp)));
  m.move = node.move;
  m.joints_rad = node.state.joints_rad;
  m.num_joints = static_cast<std::int32_t>(m.joints_rad.size());
  m.X_WO = Pose(node.state.X_WO);
  bus_.Publish(channels_.PlanNode(), Encode(m), m.utime);
  ++nodes_;
}

void PlanPublisher::Finish(const planner::Plan& plan) {
  const std::int64_t now = NowUtime();
  if (plan.status == planner::PlanStatus::kFound) {
    ::regrasp::trajectory_t t;
    t.utime = now;
    t.request_id = request_id_;
    t.scene = plan.scene;
    for (const planner::PathNode& p : plan.path) {
      ::regrasp::path_node_t n;
      n.tree = p.tree == "start" ? ::regrasp::plan_node_t::TREE_START : ::regrasp::plan_node_t::TREE_GOAL;
      n.node_id = p.node;
      n.cf = p.cf;
      n.grasp = Grasp(p.grasp);
      t.path.push_back(n);
    }
    t.num_path = static_cast<std::int32_t>(t.path.size());
    for (const planner::TrajectorySample& s : plan.trajectory) {
      ::regrasp::trajectory_sample_t out;
      out.t_s = s.t_s;
      out.grasp = Grasp(s.grasp);
      out.joints_rad = s.state.joints_rad;
      out.num_joints = static_cast<std::int32_t>(out.joints_rad.size());
      out.X_WO = Pose(s.state.X_WO);
      for (std::size_t i = 0; i < s.contacts.size(); ++i) {
        const contact::Contact& c = s.contacts[i];
        ::regrasp::contact_t k;
        k.hand_polygon = c.hand_polygon;
        k.kind = c.kind == contact::ContactKind::kVertexEdge ? ::regrasp::contact_t::KIND_VERTEX_EDGE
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
    bus_.Publish(channels_.PlanTrajectory(), Encode(t), now);
  }
  ::regrasp::plan_status_t st;
  st.utime = now;
  st.request_id = request_id_;
  switch (plan.status) {
    case planner::PlanStatus::kFound: st.state = ::regrasp::plan_status_t::STATE_FOUND; break;
    case planner::PlanStatus::kExhausted: st.state = ::regrasp::plan_status_t::STATE_EXHAUSTED; break;
    case planner::PlanStatus::kBudget: st.state = ::regrasp::plan_status_t::STATE_BUDGET; break;
  }
  st.message = plan.message;
  st.nodes_start_tree = plan.stats.nodes_start_tree;
  st.nodes_goal_tree = plan.stats.nodes_goal_tree;
  st.cf_transitions = plan.stats.cf_transitions;
  st.steps = plan.stats.steps;
  st.elapsed_s = plan.stats.wall_time_s;
  bus_.Publish(channels_.PlanStatus(), Encode(st), now);
}

}  // namespace regrasp::io
