#include "regrasp/formats/report.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_fields.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::formats {
namespace {

using nlohmann::ordered_json;

ordered_json GraspJson(const planner::GraspReport& g) {
  ordered_json j;
  j["joints_rad"] = g.state.joints_rad;
  j["object"] = internal::PoseJson(g.state.X_WO);
  ordered_json contacts = ordered_json::array();
  for (std::size_t i = 0; i < g.contacts.size(); ++i)
    contacts.push_back(internal::ContactJson(g.contacts[i], g.forces[i]));
  j["contacts"] = contacts;
  j["cf"] = g.cf.ToString();
  j["grasp"] = mechanics::ToString(g.grasp);
  return j;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The replay's message without its "sample K: " prefix (the sample is reported on its own).
std::string ReplayMessage(const planner::ReplayResult& result) {
  const std::string prefix = "sample " + std::to_string(result.sample) + ": ";
  if (result.message.rfind(prefix, 0) == 0) return result.message.substr(prefix.size());
  return result.message;
}

bool NothingToReplay(const planner::Plan& plan) { return plan.trajectory.empty(); }

std::string NothingToReplayMessage(const planner::Plan& plan) {
  return "nothing to replay: the plan is " + std::string(planner::ToString(plan.status)) +
         " (no trajectory)";
}

std::string Significant(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

void TextGrasp(std::ostringstream& out, const char* which, const planner::GraspReport& g) {
  out << which << " grasp\n";
  out << "  joints_deg:  ";
  for (std::size_t k = 0; k < g.state.joints_rad.size(); ++k)
    out << (k ? ", " : "") << Fixed(geometry::RadToDeg(g.state.joints_rad[k]), 4);
  out << "\n";
  const geometry::Pose2& X_WO = g.state.X_WO;
  out << "  object:      x " << Fixed(X_WO.translation().x, 4) << "  y "
      << Fixed(X_WO.translation().y, 4) << "  theta_deg "
      << Fixed(geometry::RadToDeg(geometry::WrapAngle(X_WO.angle_rad())), 4) << "\n";
  out << "  cf:          " << g.cf.ToString() << "\n";
  out << "  grasp:       " << mechanics::ToString(g.grasp) << "\n";
  out << "  penetration: " << Fixed(g.max_penetration, 6) << "\n";
  out << "  contacts (" << g.contacts.size() << "):\n";
  for (std::size_t i = 0; i < g.contacts.size(); ++i) {
    const contact::Contact& c = g.contacts[i];
    const bool ve = c.kind == contact::ContactKind::kVertexEdge;
    out << "    P" << c.hand_polygon << "  " << contact::ToString(c.kind) << "  object "
        << (ve ? "v" : "e") << c.object_feature << "  hand " << (ve ? "e" : "v") << c.hand_feature
        << "  at (" << Fixed(c.p_WC.x, 4) << ", " << Fixed(c.p_WC.y, 4) << ")  normal ("
        << Fixed(c.n_C_W.x, 4) << ", " << Fixed(c.n_C_W.y, 4) << ")  gap " << Fixed(c.gap, 6)
        << "  force " << Fixed(g.forces[i], 4) << "\n";
  }
}

}  // namespace

std::string InspectJson(const planner::InspectReport& report) {
  ordered_json j;
  j["format"] = "regrasp.inspect/1";
  j["scene"] = report.scene;
  j["grasps"] = {{"start", GraspJson(report.start)}, {"goal", GraspJson(report.goal)}};
  return j.dump(2) + "\n";
}

std::string StepJson(const planner::StepReport& report) {
  ordered_json j;
  j["format"] = "regrasp.step/1";
  j["scene"] = report.scene;
  j["from"] = planner::ToString(report.from);
  j["target_joints_rad"] = report.target_joints_rad;
  j["outcome"] = mechanics::ToString(report.outcome);
  j["message"] = report.message;
  j["steps"] = report.steps;
  j["solves"] = {{"newton", report.newton_solves}, {"ipopt", report.ipopt_solves}};
  j["max_residual"] = report.max_residual;
  j["final"] = GraspJson(report.final);
  return j.dump(2) + "\n";
}

std::string StepText(const planner::StepReport& report) {
  std::ostringstream out;
  out << "scene " << report.scene << "\n";
  out << "from " << planner::ToString(report.from) << " toward joints_deg ";
  for (std::size_t k = 0; k < report.target_joints_rad.size(); ++k)
    out << (k ? ", " : "") << Fixed(geometry::RadToDeg(report.target_joints_rad[k]), 4);
  out << "\n";
  out << "outcome " << mechanics::ToString(report.outcome) << " after " << report.steps
      << " steps (newton " << report.newton_solves << ", ipopt " << report.ipopt_solves
      << ", max residual " << report.max_residual << ")\n";
  if (!report.message.empty()) out << "why: " << report.message << "\n";
  out << "\n";
  TextGrasp(out, "final", report.final);
  return out.str();
}

std::string InspectText(const planner::InspectReport& report) {
  std::ostringstream out;
  out << "scene " << report.scene << "\n\n";
  TextGrasp(out, "start", report.start);
  out << "\n";
  TextGrasp(out, "goal", report.goal);
  return out.str();
}

std::string ReplayJson(const planner::Plan& plan, const planner::ReplayResult& result) {
  const bool replays = result.status == planner::ReplayStatus::kReplays;
  ordered_json j;
  j["format"] = "regrasp.replay/1";
  j["scene"] = plan.scene;
  j["plan_status"] = std::string(planner::ToString(plan.status));
  j["status"] = std::string(planner::ToString(result.status));
  j["sample"] = replays ? ordered_json(nullptr) : ordered_json(result.sample);
  j["message"] = NothingToReplay(plan) ? NothingToReplayMessage(plan) : ReplayMessage(result);
  j["samples"] = plan.trajectory.size();
  j["steps"] = result.steps;
  j["max_position_error"] = result.max_position_error;
  j["max_angle_error_deg"] = geometry::RadToDeg(result.max_angle_error_rad);
  return j.dump(2) + "\n";
}

std::string ReplayText(const planner::Plan& plan, const planner::ReplayResult& result) {
  if (NothingToReplay(plan)) return NothingToReplayMessage(plan) + "\n";
  if (result.status == planner::ReplayStatus::kReplays) {
    const std::size_t n = plan.trajectory.size();
    return "replays: " + std::to_string(n) + (n == 1 ? " sample, " : " samples, ") +
           std::to_string(result.steps) + (result.steps == 1 ? " increment" : " increments") +
           ", largest position error " + Significant(result.max_position_error) + ", angle error " +
           Significant(geometry::RadToDeg(result.max_angle_error_rad)) + " deg\n";
  }
  return std::string(planner::ToString(result.status)) + " at sample " +
         std::to_string(result.sample) + ": " + ReplayMessage(result) + "\n";
}

std::string RequestSummaryJson(const RequestSummary& summary) {
  ordered_json j;
  j["format"] = "regrasp.request-summary/1";
  j["request_id"] = summary.request_id;
  j["status"] = summary.status;
  j["nodes_start_tree"] = summary.nodes_start_tree;
  j["nodes_goal_tree"] = summary.nodes_goal_tree;
  j["cf_transitions"] = summary.cf_transitions;
  j["node_messages"] = summary.node_messages;
  // A request id is the user's text: bytes that are not UTF-8 are replaced, not a failure.
  return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace regrasp::formats
