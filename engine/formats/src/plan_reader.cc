// The reader of plan.json (plan_file.h): PlanJson's layout, read back key by key.
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/text.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/plan_stats.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/pose2.h"
#include "yaml_reader.h"

namespace regrasp::formats {
namespace {

using nlohmann::json;

constexpr std::string_view kPlanFormat = "regrasp.plan/1";
constexpr std::uintmax_t kMaxPlanBytes = 256u << 20;

// A value in the document and its key path ("trajectory[12].object.x"; "" for the top level).
struct At {
  const json* j;
  std::string path;
};

// Reads values of one document; every failure is one InputError naming the key path and the
// value found there.
class PlanReader {
 public:
  explicit PlanReader(std::string_view source) : source_(internal::Printable(source, 4096)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
    const std::string where = path.empty() ? "" : path + ": ";
    throw base::InputError(base::OneLine(source_ + ": " + where + what));
  }
  [[noreturn]] void Expected(const At& v, const std::string& what) const {
    Fail(v.path, "expected " + what + ", got " + Show(*v.j));
  }

  // The JSON text of a value, cut short for a message (dump escapes control characters).
  static std::string Show(const json& v) {
    return internal::Printable(v.dump(-1, ' ', false, json::error_handler_t::replace), 40);
  }

  At Key(const At& object, const char* key) const {
    const std::string path = object.path.empty() ? std::string(key) : object.path + "." + key;
    const auto it = object.j->find(key);
    if (it == object.j->end()) Fail(path, "missing");
    return {&*it, path};
  }
  At Object(const At& object, const char* key) const {
    At v = Key(object, key);
    if (!v.j->is_object()) Expected(v, "an object");
    return v;
  }
  // The items of a list, each with its path `path[i]`.
  std::vector<At> Items(const At& v) const {
    if (!v.j->is_array()) Expected(v, "a list");
    std::vector<At> items;
    items.reserve(v.j->size());
    for (std::size_t i = 0; i < v.j->size(); ++i) {
      items.push_back({&(*v.j)[i], v.path + "[" + std::to_string(i) + "]"});
    }
    return items;
  }
  std::vector<At> List(const At& object, const char* key) const { return Items(Key(object, key)); }

  std::string String(const At& v) const {
    if (!v.j->is_string()) Expected(v, "a string");
    return v.j->get<std::string>();
  }
  std::string String(const At& object, const char* key) const { return String(Key(object, key)); }

  // Any JSON number (PlanJson writes whole doubles as "1.0", a hand-written file may say "1").
  double Number(const At& v) const {
    if (!v.j->is_number()) Expected(v, "a finite number");
    const double x = v.j->get<double>();
    if (!std::isfinite(x)) Expected(v, "a finite number");  // "1e999" parses to inf
    return x;
  }
  double Number(const At& object, const char* key) const { return Number(Key(object, key)); }

  // A JSON integer in [lo, hi].
  std::int64_t Integer(const At& v, std::int64_t lo, std::int64_t hi) const {
    const std::string range =
        "a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!v.j->is_number_integer()) Expected(v, range);
    if (v.j->is_number_unsigned() && v.j->get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) {
      Expected(v, range);
    }
    const std::int64_t x = v.j->get<std::int64_t>();
    if (x < lo || x > hi) Expected(v, range);
    return x;
  }
  int Int(const At& object, const char* key, int lo = 0,
          int hi = std::numeric_limits<int>::max()) const {
    return static_cast<int>(Integer(Key(object, key), lo, hi));
  }

 private:
  std::string source_;
};

planner::PlanStatus ReadStatus(const PlanReader& r, const At& top) {
  const At v = r.Key(top, "status");
  if (const auto status = planner::ParsePlanStatus(r.String(v))) return *status;
  r.Expected(v, "found, exhausted, budget or cancelled");
}

// A path node's or a sample's grasp: a plan holds stable grasps only.
mechanics::GraspCondition ReadStableGrasp(const PlanReader& r, const At& parent) {
  const At v = r.Key(parent, "grasp");
  const std::optional<mechanics::GraspCondition> grasp =
      mechanics::ParseGraspCondition(r.String(v));
  if (!grasp || *grasp == mechanics::GraspCondition::kUnstable) {
    r.Expected(v, "form_closure or force_closure");
  }
  return *grasp;
}

// stats.overrides: present only when command-line options replaced scene settings (PlanJson).
std::vector<planner::PlannerOverride> ReadOverrides(const PlanReader& r, const At& stats) {
  std::vector<planner::PlannerOverride> out;
  if (!stats.j->contains("overrides")) return out;
  const At overrides = r.Object(stats, "overrides");
  for (const auto& [key, value] : overrides.j->items()) {
    if (!IsOverrideKey(key))
      r.Fail(overrides.path + "." + key, "unknown key (expected a planner setting)");
  }
  for (const std::string_view key : kOverrideKeys) {
    const std::string k(key);
    if (!overrides.j->contains(k)) continue;
    const At v = r.Key(overrides, k.c_str());
    planner::PlannerOverride o{k, 0.0};
    if (key == "spokes" || key == "max_nodes") {
      o.value = static_cast<double>(r.Integer(v, 1, 10000000));
    } else {
      o.value = r.Number(v);
      if (!(o.value > 0)) r.Expected(v, "a number > 0");
    }
    out.push_back(o);
  }
  return out;
}

planner::PlanStats ReadStats(const PlanReader& r, const At& top) {
  const At stats = r.Object(top, "stats");
  planner::PlanStats s;
  s.nodes_start_tree = r.Int(stats, "nodes_start_tree");
  s.nodes_goal_tree = r.Int(stats, "nodes_goal_tree");
  s.cf_transitions = r.Int(stats, "cf_transitions");
  s.steps = r.Integer(r.Key(stats, "steps"), 0, std::numeric_limits<long long>::max());
  const At wall = r.Key(stats, "wall_time_s");
  s.wall_time_s = r.Number(wall);
  if (s.wall_time_s < 0.0) r.Expected(wall, "a number of seconds >= 0");
  // joint_path_rad and method came later within regrasp.plan/1 (an addition: older readers
  // ignore them), so a file written before them still reads: the length is then computed from
  // the trajectory (ParsePlanJson) and the method is "" (not recorded).
  s.method.clear();
  if (stats.j->contains("joint_path_rad")) {
    const At length = r.Key(stats, "joint_path_rad");
    s.joint_path_rad = r.Number(length);
    if (s.joint_path_rad < 0.0) r.Expected(length, "a joint-space length in radians >= 0");
  }
  if (stats.j->contains("method")) {
    const At method = r.Key(stats, "method");
    s.method = r.String(method);
    if (!s.method.empty() && !ParsePlannerMethod(s.method)) {
      r.Expected(method, "\"thesis\", \"contact\" or \"\" (not recorded)");
    }
  }
  s.overrides = ReadOverrides(r, stats);
  return s;
}

contact::ContactKind ReadKind(const PlanReader& r, const At& contact) {
  const At v = r.Key(contact, "kind");
  const std::string s = r.String(v);
  for (const contact::ContactKind kind :
       {contact::ContactKind::kVertexEdge, contact::ContactKind::kEdgeVertex}) {
    if (s == contact::ToString(kind)) return kind;
  }
  r.Expected(v, "vertex_edge or edge_vertex");
}

// [x, y] as ContactJson writes a point or a normal.
geometry::Vec2 ReadVec2(const PlanReader& r, const At& object, const char* key) {
  const At v = r.Key(object, key);
  if (!v.j->is_array() || v.j->size() != 2) r.Expected(v, "[x, y]");
  const std::vector<At> xy = r.Items(v);
  return {r.Number(xy[0]), r.Number(xy[1])};
}

planner::TrajectorySample ReadSample(const PlanReader& r, const At& v, int num_joints) {
  if (!v.j->is_object()) r.Expected(v, "an object");
  planner::TrajectorySample s;
  s.t_s = r.Number(v, "t");

  const At joints = r.Key(v, "joints_rad");
  if (!joints.j->is_array()) r.Expected(joints, "a list of joint angles (radians)");
  if (joints.j->size() != static_cast<std::size_t>(num_joints)) {
    r.Fail(joints.path, "expected " + std::to_string(num_joints) +
                            " angles (one per joint of the hand), got " +
                            std::to_string(joints.j->size()) + ": " + PlanReader::Show(*joints.j));
  }
  for (const At& q : r.Items(joints)) s.state.joints_rad.push_back(r.Number(q));

  const At object = r.Object(v, "object");
  const double x = r.Number(object, "x");
  const double y = r.Number(object, "y");
  s.state.X_WO = geometry::Pose2(geometry::Vec2{x, y}, r.Number(object, "theta_rad"));
  s.grasp = ReadStableGrasp(r, v);

  std::set<contact::FeatureKey> seen;
  for (const At& c : r.List(v, "contacts")) {
    if (!c.j->is_object()) r.Expected(c, "an object");
    contact::Contact k;
    k.hand_polygon = r.Int(c, "hand_polygon", 0, num_joints);  // the palm and one polygon per joint
    k.kind = ReadKind(r, c);
    k.object_feature = r.Int(c, "object_feature");
    k.hand_feature = r.Int(c, "hand_feature");
    k.p_WC = ReadVec2(r, c, "point");
    k.n_C_W = ReadVec2(r, c, "normal");
    // The writers refuse a sample listing the same contact twice (its CSV column would be
    // ambiguous), so a file that does is not one of theirs.
    if (!seen.insert(contact::Features(k)).second) {
      r.Fail(c.path, "the same contact is listed twice in this sample");
    }
    s.contacts.push_back(k);
    s.forces.push_back(r.Number(c, "force"));
  }
  return s;
}

}  // namespace

std::vector<planner::PlannerOverride> ReadPlanOverrides(std::string_view text,
                                                        std::string_view source) {
  const PlanReader r(source);
  json document;
  try {
    document = json::parse(text);
  } catch (const json::exception&) {
    r.Fail("", "not a regrasp plan (not JSON)");
  }
  const At top{&document, ""};
  if (!document.is_object()) r.Fail("", "not a regrasp plan (expected a JSON object)");
  return ReadOverrides(r, r.Object(top, "stats"));
}

std::string OverridesText(const std::vector<planner::PlannerOverride>& overrides) {
  if (overrides.empty()) return "none";
  std::string text;
  for (const planner::PlannerOverride& o : overrides) {
    text += (text.empty() ? "" : ", ") + o.key + " " + base::FormatNumber(o.value);
  }
  return text;
}

planner::Plan ParsePlanJson(std::string_view text, std::string_view source,
                            const planner::Scene& scene) {
  const int num_joints = geometry::Hand(scene.hand).num_joints();
  const PlanReader r(source);
  json document;
  try {
    document = json::parse(text);
  } catch (const json::exception& e) {
    // "[json.exception.parse_error.101] parse error at line 1, ..." without the bracketed id; a
    // number beyond a double's range is out_of_range.406 ("number overflow parsing '1e999'").
    std::string message = e.what();
    if (const auto at = message.find("] "); at != std::string::npos) message.erase(0, at + 2);
    const bool syntax = dynamic_cast<const json::parse_error*>(&e) != nullptr;
    r.Fail("", "not a regrasp plan (" + std::string(syntax ? "not JSON: " : "") + message + ")");
  }
  const At top{&document, ""};
  if (!document.is_object()) {
    r.Fail("", "not a regrasp plan (expected a JSON object with \"format\": \"" +
                   std::string(kPlanFormat) + "\", got " + PlanReader::Show(document) + ")");
  }
  const At format = r.Key(top, "format");
  if (!format.j->is_string() || format.j->get<std::string>() != kPlanFormat) {
    r.Expected(format, "\"" + std::string(kPlanFormat) + "\"");
  }

  planner::Plan plan;
  const At name = r.Key(top, "scene");
  plan.scene = r.String(name);
  if (plan.scene != scene.name) {
    r.Expected(name, "\"" + internal::Printable(scene.name) + "\" (the scene replayed in)");
  }
  plan.status = ReadStatus(r, top);
  plan.message = r.String(top, "message");
  plan.stats = ReadStats(r, top);
  for (const At& n : r.List(top, "path")) {
    if (!n.j->is_object()) r.Expected(n, "an object");
    planner::PathNode node;
    const At tree = r.Key(n, "tree");
    const std::optional<planner::SceneEnd> end = planner::ParseSceneEnd(r.String(tree));
    if (!end) r.Expected(tree, "start or goal");
    node.tree = *end;
    node.node = r.Int(n, "node");
    node.cf = r.String(n, "cf");
    node.grasp = ReadStableGrasp(r, n);
    plan.path.push_back(node);
  }
  for (const At& s : r.List(top, "trajectory")) {
    plan.trajectory.push_back(ReadSample(r, s, num_joints));
  }
  if (!top.j->at("stats").contains("joint_path_rad")) {
    plan.stats.joint_path_rad = JointPathRad(plan.trajectory);
    // Finite angles can still sum to an infinite path (1e308 rad, then -1e308), which no plan
    // has and the writers refuse as a bug.
    if (!std::isfinite(plan.stats.joint_path_rad)) {
      r.Fail("trajectory", "the joint path length (stats.joint_path_rad, missing) is not finite");
    }
  }

  // Plan's own invariant: path and trajectory are empty unless found, and a found plan starts at
  // the start grasp, so it has a sample.
  const std::string status(planner::ToString(plan.status));
  if (plan.status != planner::PlanStatus::kFound) {
    if (!plan.path.empty()) {
      r.Fail("path", "a plan that is " + status + " has no path, got " +
                         std::to_string(plan.path.size()) + " nodes");
    }
    if (!plan.trajectory.empty()) {
      r.Fail("trajectory", "a plan that is " + status + " has no trajectory, got " +
                               std::to_string(plan.trajectory.size()) + " samples");
    }
  } else if (plan.trajectory.empty()) {
    r.Fail("trajectory", "a found plan has at least one sample, got []");
  }
  return plan;
}

planner::Plan ReadPlanFile(const std::filesystem::path& path, const planner::Scene& scene) {
  return ParsePlanJson(base::ReadFile(path, {"plan", kMaxPlanBytes}), path.string(), scene);
}

}  // namespace regrasp::formats
