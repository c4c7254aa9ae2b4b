#include "regrasp/formats/plan_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "json_fields.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::formats {
namespace {

using nlohmann::ordered_json;

void DemandFinite(double v, const char* what, std::size_t sample) {
  REGRASP_DEMAND_MSG(std::isfinite(v), std::string("plan trajectory sample ") +
                                           std::to_string(sample) + ": " + what + " is not finite");
}

// A contact's identity in the CSV: (hand polygon, kind, object feature, hand feature).
using ContactKey = contact::FeatureKey;

// The writers refuse a plan that breaks its own invariants rather than write a file a reader
// would misread (a null in JSON, a short CSV row, a force column counted twice).
void ValidatePlan(const planner::Plan& plan) {
  REGRASP_DEMAND(std::isfinite(plan.stats.wall_time_s));
  REGRASP_DEMAND(std::isfinite(plan.stats.joint_path_rad) && plan.stats.joint_path_rad >= 0.0);
  // "" is a plan whose method is not known (assembled from LCM messages, which do not carry it).
  REGRASP_DEMAND_MSG(plan.stats.method.empty() || ParsePlannerMethod(plan.stats.method),
                     "plan stats: unknown planner method '" + plan.stats.method + "'");
  for (std::size_t i = 0; i < plan.trajectory.size(); ++i) {
    const planner::TrajectorySample& s = plan.trajectory[i];
    REGRASP_DEMAND_MSG(s.contacts.size() == s.forces.size(),
                       "plan trajectory sample " + std::to_string(i) + ": " +
                           std::to_string(s.contacts.size()) + " contacts but " +
                           std::to_string(s.forces.size()) + " forces");
    REGRASP_DEMAND_MSG(
        s.state.joints_rad.size() == plan.trajectory.front().state.joints_rad.size(),
        "plan trajectory sample " + std::to_string(i) + ": joint count differs from sample 0");
    DemandFinite(s.t_s, "t", i);
    for (double q : s.state.joints_rad) DemandFinite(q, "a joint angle", i);
    DemandFinite(s.state.X_WO.translation().x, "object x", i);
    DemandFinite(s.state.X_WO.translation().y, "object y", i);
    DemandFinite(s.state.X_WO.angle_rad(), "object theta", i);
    std::set<ContactKey> seen;
    for (std::size_t k = 0; k < s.contacts.size(); ++k) {
      const contact::Contact& c = s.contacts[k];
      REGRASP_DEMAND_MSG(seen.insert(contact::Features(c)).second,
                         "plan trajectory sample " + std::to_string(i) + ": contact " +
                             std::to_string(k) + " listed twice");
      DemandFinite(c.p_WC.x, "a contact point", i);
      DemandFinite(c.p_WC.y, "a contact point", i);
      DemandFinite(c.n_C_W.x, "a contact normal", i);
      DemandFinite(c.n_C_W.y, "a contact normal", i);
      DemandFinite(s.forces[k], "a contact force", i);
    }
  }
}

ordered_json StatsJson(const planner::PlanStats& s) {
  ordered_json j;
  j["nodes_start_tree"] = s.nodes_start_tree;
  j["nodes_goal_tree"] = s.nodes_goal_tree;
  j["cf_transitions"] = s.cf_transitions;
  j["steps"] = s.steps;
  j["wall_time_s"] = s.wall_time_s;
  j["joint_path_rad"] = s.joint_path_rad;
  j["method"] = s.method;
  // Only when options replaced scene settings: without them the bytes stay those of every
  // earlier plan.json.
  if (!s.overrides.empty()) {
    ordered_json o = ordered_json::object();
    for (const planner::PlannerOverride& x : s.overrides) {
      REGRASP_DEMAND_MSG(IsOverrideKey(x.key), "plan stats: unknown override '" + x.key + "'");
      REGRASP_DEMAND(std::isfinite(x.value) && x.value > 0);
      if (x.key == "spokes" || x.key == "max_nodes") {
        o[x.key] = static_cast<long long>(x.value);
      } else {
        o[x.key] = x.value;
      }
    }
    j["overrides"] = o;
  }
  return j;
}

ordered_json SampleJson(const planner::TrajectorySample& s) {
  ordered_json j;
  j["t"] = s.t_s;
  j["joints_rad"] = s.state.joints_rad;
  j["object"] = internal::PoseJson(s.state.X_WO);
  j["grasp"] = mechanics::ToString(s.grasp);
  ordered_json contacts = ordered_json::array();
  for (std::size_t i = 0; i < s.contacts.size(); ++i)
    contacts.push_back(internal::ContactJson(s.contacts[i], s.forces[i]));
  j["contacts"] = contacts;
  return j;
}

// The header fields shared by plan.json and the summary.
ordered_json Header(const planner::Plan& plan, const char* format) {
  ordered_json j;
  j["format"] = format;
  j["scene"] = plan.scene;
  j["status"] = std::string(planner::ToString(plan.status));
  j["message"] = plan.message;
  j["stats"] = StatsJson(plan.stats);
  return j;
}

// %.17g: enough digits for any double to parse back to the same bits.
void AppendNumber(std::string& out, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out += buf;
}

std::string ColumnName(const ContactKey& key) {
  const auto [polygon, kind, object_feature, hand_feature] = key;
  const bool ve = kind == static_cast<int>(contact::ContactKind::kVertexEdge);
  return "f_P" + std::to_string(polygon) + (ve ? "_ve_v" : "_ev_e") +
         std::to_string(object_feature) + (ve ? "_e" : "_v") + std::to_string(hand_feature);
}

[[noreturn]] void FailOut(const std::filesystem::path& dir, const std::string& what) {
  throw base::InputError("--out " + dir.string() + ": " + what);
}

}  // namespace

std::string PlanJson(const planner::Plan& plan) {
  ValidatePlan(plan);
  ordered_json j = Header(plan, "regrasp.plan/1");
  ordered_json path = ordered_json::array();
  for (const planner::PathNode& n : plan.path) {
    ordered_json e;
    e["tree"] = planner::ToString(n.tree);
    e["node"] = n.node;
    e["cf"] = n.cf;
    e["grasp"] = mechanics::ToString(n.grasp);
    path.push_back(e);
  }
  j["path"] = path;
  ordered_json trajectory = ordered_json::array();
  for (const planner::TrajectorySample& s : plan.trajectory) trajectory.push_back(SampleJson(s));
  j["trajectory"] = trajectory;
  return j.dump(2) + "\n";
}

std::string PlanSummaryJson(const planner::Plan& plan) {
  ValidatePlan(plan);
  ordered_json j = Header(plan, "regrasp.plan-summary/1");
  ordered_json cfs = ordered_json::array();
  for (const planner::PathNode& n : plan.path) cfs.push_back(n.cf);
  j["path_cfs"] = cfs;
  j["samples"] = plan.trajectory.size();
  return j.dump(2) + "\n";
}

bool IsOverrideKey(std::string_view key) {
  return std::find(std::begin(kOverrideKeys), std::end(kOverrideKeys), key) !=
         std::end(kOverrideKeys);
}

std::string TrajectoryCsv(const planner::Plan& plan, std::optional<std::size_t> joint_count) {
  ValidatePlan(plan);
  // Column of every distinct contact, in key order (std::map iterates sorted).
  std::map<ContactKey, std::size_t> columns;
  for (const planner::TrajectorySample& s : plan.trajectory)
    for (const contact::Contact& c : s.contacts) columns.emplace(contact::Features(c), 0);
  std::size_t next = 0;
  for (auto& [key, column] : columns) column = next++;

  const std::size_t joints = plan.trajectory.empty()
                                 ? joint_count.value_or(0)
                                 : plan.trajectory.front().state.joints_rad.size();
  REGRASP_DEMAND_MSG(!joint_count || *joint_count == joints,
                     "trajectory.csv: the samples have " + std::to_string(joints) +
                         " joints, the hand " + std::to_string(*joint_count));
  std::string out = "t";
  for (std::size_t k = 0; k < joints; ++k) {
    out += ",q";  // appended piecewise: GCC 12 flags `",q" + to_string(k)` with a false -Wrestrict
    out += std::to_string(k);
    out += "_rad";
  }
  out += ",x,y,theta_rad";
  for (const auto& [key, column] : columns) {
    out += ",";
    out += ColumnName(key);
  }
  out += "\n";

  std::vector<double> forces(columns.size());
  for (const planner::TrajectorySample& s : plan.trajectory) {
    AppendNumber(out, s.t_s);
    for (double q : s.state.joints_rad) {
      out += ",";
      AppendNumber(out, q);
    }
    const geometry::Pose2& X_WO = s.state.X_WO;
    for (double v :
         {X_WO.translation().x, X_WO.translation().y, geometry::WrapAngle(X_WO.angle_rad())}) {
      out += ",";
      AppendNumber(out, v);
    }
    std::fill(forces.begin(), forces.end(), 0.0);
    for (std::size_t i = 0; i < s.contacts.size(); ++i)
      forces[columns.at(contact::Features(s.contacts[i]))] = s.forces[i];
    for (double f : forces) {
      out += ",";
      AppendNumber(out, f);
    }
    out += "\n";
  }
  return out;
}

void WritePlanFiles(const planner::Plan& plan, const std::filesystem::path& out_dir,
                    std::optional<std::size_t> joints) {
  if (out_dir.empty()) throw base::InputError("--out: empty directory name");
  // Render first: a plan the writers refuse must not leave anything behind.
  const std::string json = PlanJson(plan);
  const std::string csv = TrajectoryCsv(plan, joints);

  if (const std::string problem = base::MakeOutputDirectory(out_dir); !problem.empty())
    FailOut(out_dir, problem);
  base::OutputDirectory dir(out_dir);
  base::RemoveStaleTemporaries(out_dir);  // what a killed writer left here

  // Both temporaries exist before either rename, so a failed write changes neither target.
  const std::string json_tmp = dir.WriteTemporary("plan.json", json);
  std::string csv_tmp;
  try {
    csv_tmp = dir.WriteTemporary("trajectory.csv", csv);
  } catch (...) {
    dir.Discard(json_tmp);
    throw;
  }
  try {
    dir.Commit(csv_tmp, "trajectory.csv");
  } catch (...) {
    dir.Discard(json_tmp);
    throw;
  }
  dir.Commit(json_tmp, "plan.json");
}

}  // namespace regrasp::formats
