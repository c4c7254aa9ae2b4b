// Scene file reader (docs/formats.md §1). The YAML rules (numbers, keys, marks, one document, the
// format line, the "<file>:<line>:<column>: <key.path>: <what is wrong>" messages) are
// yaml_reader's; this file knows the scene schema and checks polygons, joints and grasps.
#include "regrasp/formats/scene_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/number_text.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/geometry/vec2.h"
#include "regrasp/mechanics/grasp.h"
#include "yaml_reader.h"

namespace regrasp::formats {
namespace {

using base::FormatNumber;
using geometry::Vec2;
using internal::Describe;
using internal::YamlMap;
using internal::YamlReader;
using internal::YamlValue;

constexpr std::string_view kFormat = "regrasp.scene/1";
// Limits that keep a hostile file from turning into a hang (aliases let a small file name the
// same big list many times). Far beyond any hand or object the planner can use.
constexpr std::uintmax_t kMaxFileBytes = 16u << 20;
constexpr std::size_t kMaxPolygonVertices = 1024;
constexpr std::size_t kMaxFingers = 16;
constexpr std::size_t kMaxLinksPerFinger = 16;
constexpr double kMaxJointDeg = 360.0;
// planner.contact_epsilon's floor per unit of the scene's size (see the check in ParseScene).
constexpr double kMinContactEpsilonPerSize = 1e-8;
// Names and descriptions are bounded by the file size only.
constexpr std::size_t kAnyLength = std::numeric_limits<std::size_t>::max();

// A default angle for a message, in degrees, without the round-off of the radian round trip.
std::string FormatDegrees(double rad) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.12g", geometry::RadToDeg(rad));
  return buf.data();
}

/// "" when options.min_step_rad <= options.step_rad, else the "reversed range" message quoting
/// the two values as `step_text` and `min_step_text`.
std::string StepRangeProblem(const planner::PlannerOptions& options, const std::string& step_text,
                             const std::string& min_step_text);

class SceneParser {
 public:
  explicit SceneParser(const YamlReader& reader) : r_(reader) {}

  planner::Scene Parse(const YAML::Node& document) const;

 private:
  // --- numbers: every length and coordinate is within kMaxSceneCoordinate -----------------
  double Number(const YamlValue& v) const { return r_.Number(v, kMaxSceneCoordinate); }
  /// A number in (0, hi].
  double Positive(const YamlValue& v, double hi = kMaxSceneCoordinate) const {
    return r_.Positive(v, hi, kMaxSceneCoordinate);
  }
  /// A positive number of degrees (at most `hi`), in radians: a subnormal that is 0 once
  /// converted is refused like 0.
  double PositiveRadians(const YamlValue& v, double hi) const {
    const double rad = geometry::DegToRad(Positive(v, hi));
    if (!(rad > 0)) r_.Fail(v, "must be > 0, got " + r_.Text(v) + " (0 in radians)");
    return rad;
  }
  Vec2 Point(const YamlValue& v) const {
    const auto [x, y] = r_.Pair(v, "[x, y]", kMaxSceneCoordinate);
    return {x, y};
  }

  /// A joint range [lo, hi] in degrees, lo < hi, both within [-360, 360]; returned in radians.
  std::pair<double, double> DegRange(const YamlValue& v) const {
    const std::vector<YamlValue> items = [&] {
      if (!v.node.IsSequence() || v.node.size() != 2) {
        r_.Fail(
            v, "expected [lower, upper] in degrees (a list of 2 numbers), got " + Describe(v.node));
      }
      return r_.Items(v, "[lower, upper]", 2);
    }();
    std::array<double, 2> deg{};
    for (int i = 0; i < 2; ++i) {
      deg[i] = Number(items[i]);
      if (std::fabs(deg[i]) > kMaxJointDeg) {
        r_.Fail(items[i], "joint limit must be in [-360, 360] degrees, got " + r_.Text(items[i]));
      }
    }
    if (!(deg[0] < deg[1])) {
      r_.Fail(v, "reversed range: lower limit " + r_.Text(items[0]) + " must be < upper limit " +
                     r_.Text(items[1]));
    }
    return {geometry::DegToRad(deg[0]), geometry::DegToRad(deg[1])};
  }

  /// A list of [x, y] vertices checked with geometry::FindPolygonProblem.
  std::vector<Vec2> Polygon(const YamlValue& v) const {
    std::vector<Vec2> vertices;
    for (const YamlValue& item : r_.Items(v, "a list of [x, y] vertices", kMaxPolygonVertices)) {
      vertices.push_back(Point(item));
    }
    CheckPolygon(v, vertices);
    return vertices;
  }

  void CheckPolygon(const YamlValue& v, std::span<const Vec2> vertices) const {
    if (auto problem = geometry::FindPolygonProblem(vertices)) {
      r_.Fail(v, "invalid polygon: " + *problem);
    }
  }

  // --- sections ---------------------------------------------------------------------------
  geometry::HandDef Hand(const YamlValue& v) const;
  /// `names`: the name values of the fingers before this one (for uniqueness); this one's is added.
  geometry::FingerDef Finger(const YamlValue& v, std::vector<YamlValue>& names) const;
  geometry::LinkDef Link(const YamlValue& v, std::size_t index) const;
  std::vector<Vec2> Object(const YamlValue& v) const;
  mechanics::GraspDef Grasp(const YamlValue& v, std::size_t object_vertices) const;
  planner::PlannerOptions Planner(const YamlValue& v) const;

 public:
  /// Reads the value of the planner key `key` (one of kPlannerKeys) into `options`.
  void PlannerKey(std::string_view key, const YamlValue& v, planner::PlannerOptions& options) const;

 private:
  const YamlReader& r_;
};

// ----------------------------------------------------------------------------------------
// Sections

constexpr std::array<std::string_view, 9> kTopKeys = {
    "format", "name", "description", "gravity", "hand", "object", "start", "goal", "planner"};
constexpr std::array<std::string_view, 2> kHandKeys = {"palm", "fingers"};
constexpr std::array<std::string_view, 2> kPalmKeys = {"pose", "polygon"};
constexpr std::array<std::string_view, 3> kPoseKeys = {"x", "y", "theta_deg"};
constexpr std::array<std::string_view, 4> kFingerKeys = {"name", "base", "limits_deg", "links"};
constexpr std::array<std::string_view, 4> kLinkKeys = {"length", "polygon", "limits_deg",
                                                       "rest_deg"};
constexpr std::array<std::string_view, 2> kObjectKeys = {"polygon", "regular"};
constexpr std::array<std::string_view, 3> kRegularKeys = {"sides", "circumradius", "rotation_deg"};
constexpr std::array<std::string_view, 2> kGraspKeys = {"palm_edge", "x"};
constexpr std::array<std::string_view, 8> kPlannerKeys = {
    "method",       "spokes",    "contact_epsilon", "step_deg",
    "min_step_deg", "max_nodes", "time_limit_s",    "joint_speed_deg_s"};
// The words of planner.method, in the order of planner::PlannerMethod.
constexpr std::array<std::string_view, 2> kMethodWords = {"thesis", "contact"};

geometry::HandDef SceneParser::Hand(const YamlValue& v) const {
  const YamlMap hand(r_, v, kHandKeys);
  geometry::HandDef def;

  const YamlMap palm(r_, hand.Require("palm"), kPalmKeys);
  if (auto pose_value = palm.Get("pose")) {
    const YamlMap pose(r_, *pose_value, kPoseKeys);
    Vec2 p{0.0, 0.0};
    double theta_deg = 0.0;
    if (auto x = pose.Get("x")) p.x = Number(*x);
    if (auto y = pose.Get("y")) p.y = Number(*y);
    if (auto t = pose.Get("theta_deg")) theta_deg = Number(*t);
    def.palm.X_WP = geometry::Pose2(p, geometry::DegToRad(theta_deg));
  }
  def.palm.polygon = Polygon(palm.Require("polygon"));

  const YamlValue fingers = hand.Require("fingers");
  const std::vector<YamlValue> items = r_.Items(fingers, "a list of fingers", kMaxFingers);
  if (items.empty()) r_.Fail(fingers, "a hand needs at least one finger, got an empty list");
  std::vector<YamlValue> names;
  for (const YamlValue& item : items) def.fingers.push_back(Finger(item, names));
  return def;
}

geometry::FingerDef SceneParser::Finger(const YamlValue& v, std::vector<YamlValue>& names) const {
  const YamlMap finger(r_, v, kFingerKeys);
  geometry::FingerDef def;
  const YamlValue name = finger.Require("name");
  def.name = r_.PlainName(name, kAnyLength);
  for (const YamlValue& earlier : names) {
    if (earlier.node.Scalar() == def.name) {
      r_.Fail(name, "duplicate finger name '" + r_.Text(name) + "' (also " + earlier.path + ")");
    }
  }
  names.push_back(name);
  def.p_PoJ_P = Point(finger.Require("base"));
  std::tie(def.lower_rad, def.upper_rad) = DegRange(finger.Require("limits_deg"));
  const YamlValue links = finger.Require("links");
  const std::vector<YamlValue> items = r_.Items(links, "a list of links", kMaxLinksPerFinger);
  if (items.empty()) r_.Fail(links, "a finger needs at least one link, got an empty list");
  def.links.clear();
  for (std::size_t j = 0; j < items.size(); ++j) def.links.push_back(Link(items[j], j));
  return def;
}

geometry::LinkDef SceneParser::Link(const YamlValue& v, std::size_t index) const {
  const YamlMap link(r_, v, kLinkKeys);
  geometry::LinkDef def;
  if (index == 0) {
    for (std::string_view key : {std::string_view("limits_deg"), std::string_view("rest_deg")}) {
      if (link.Has(key)) {
        r_.Fail(link.KeyMark(key), link.Path(key),
                "not allowed on links[0]: joint 0 uses the finger's limits_deg and closes onto "
                "the object (give limits_deg and rest_deg on links 1 and later only)");
      }
    }
  }
  def.length = Positive(link.Require("length"));
  def.polygon = Polygon(link.Require("polygon"));
  double lower_deg = -180.0;
  double upper_deg = 180.0;
  std::string limits_text = "the default [-180, 180]";
  if (auto limits = link.Get("limits_deg")) {
    std::tie(def.lower_rad, def.upper_rad) = DegRange(*limits);
    const std::vector<YamlValue> bounds = r_.Items(*limits, "[lower, upper]", 2);
    lower_deg = Number(bounds[0]);
    upper_deg = Number(bounds[1]);
    limits_text = "[" + r_.Text(bounds[0]) + ", " + r_.Text(bounds[1]) + "]";
  } else {
    def.lower_rad = geometry::DegToRad(lower_deg);
    def.upper_rad = geometry::DegToRad(upper_deg);
  }
  if (auto rest = link.Get("rest_deg")) {
    const double rest_deg = Number(*rest);
    if (rest_deg < lower_deg || rest_deg > upper_deg) {
      r_.Fail(*rest,
              "must lie within the joint's limits_deg " + limits_text + ", got " + r_.Text(*rest));
    }
    def.rest_rad = geometry::DegToRad(rest_deg);
  } else if (0.0 < lower_deg || 0.0 > upper_deg) {
    r_.Fail(link.KeyMark("limits_deg"), link.Path("rest_deg"),
            "the default rest_deg 0 lies outside limits_deg " + limits_text +
                "; give a rest_deg within them");
  }
  return def;
}

std::vector<Vec2> SceneParser::Object(const YamlValue& v) const {
  const YamlMap object(r_, v, kObjectKeys);
  const bool has_polygon = object.Has("polygon");
  const bool has_regular = object.Has("regular");
  if (has_polygon && has_regular) {
    r_.Fail(v, "give exactly one of 'polygon' or 'regular', not both");
  }
  if (!has_polygon && !has_regular) {
    r_.Fail(v, "missing the object's shape: give exactly one of 'polygon' or 'regular'");
  }
  if (has_polygon) return Polygon(*object.Get("polygon"));

  const YamlValue regular_value = *object.Get("regular");
  const YamlMap regular(r_, regular_value, kRegularKeys);
  const long sides = r_.Integer(regular.Require("sides"), 3, 256);
  const double radius = Positive(regular.Require("circumradius"));
  double rotation_deg = 0.0;
  if (auto r = regular.Get("rotation_deg")) rotation_deg = Number(*r);
  std::vector<Vec2> vertices;
  for (long k = 0; k < sides; ++k) {
    const double angle = geometry::DegToRad(rotation_deg + 360.0 * static_cast<double>(k) /
                                                               static_cast<double>(sides));
    vertices.push_back({radius * std::cos(angle), radius * std::sin(angle)});
  }
  CheckPolygon(regular_value, vertices);
  return vertices;
}

mechanics::GraspDef SceneParser::Grasp(const YamlValue& v, std::size_t object_vertices) const {
  const YamlMap grasp(r_, v, kGraspKeys);
  mechanics::GraspDef def;
  const YamlValue edge = grasp.Require("palm_edge");
  const double e = Number(edge);
  if (e != std::floor(e))
    r_.Fail(edge, "must be an integer (an object edge index), got " + r_.Text(edge));
  if (e < 0.0 || e >= static_cast<double>(object_vertices)) {
    r_.Fail(edge, "index out of range: the object has " + std::to_string(object_vertices) +
                      " edges (0.." + std::to_string(object_vertices - 1) + "), got " +
                      r_.Text(edge));
  }
  def.palm_edge = static_cast<int>(e);
  def.x = 0.0;
  if (auto x = grasp.Get("x")) def.x = Number(*x);
  return def;
}

planner::PlannerOptions SceneParser::Planner(const YamlValue& v) const {
  const YamlMap planner(r_, v, kPlannerKeys);
  planner::PlannerOptions options;
  std::optional<YamlValue> step = planner.Get("step_deg");
  std::optional<YamlValue> min_step = planner.Get("min_step_deg");
  for (const std::string_view key : kPlannerKeys) {
    if (auto value = planner.Get(key)) PlannerKey(key, *value, options);
    // The step range is checked once both steps are known, before the keys after them.
    if (key == "min_step_deg") {
      const std::string step_text =
          step ? r_.Text(*step) : "the default " + FormatDegrees(options.step_rad);
      const std::string min_step_text =
          min_step ? r_.Text(*min_step) : "the default " + FormatDegrees(options.min_step_rad);
      if (const std::string what = StepRangeProblem(options, step_text, min_step_text);
          !what.empty()) {
        if (min_step) r_.Fail(*min_step, what);
        r_.Fail(*step, what);
      }
    }
  }
  return options;
}

void SceneParser::PlannerKey(std::string_view key, const YamlValue& v,
                             planner::PlannerOptions& options) const {
  if (key == "method") {
    options.method = *ParsePlannerMethod(r_.Choice(v, kMethodWords));
  } else if (key == "spokes") {
    options.spokes = static_cast<int>(r_.Integer(v, 1, 360));
  } else if (key == "contact_epsilon") {
    options.contact_epsilon = Positive(v, 10.0);
  } else if (key == "step_deg") {
    options.step_rad = PositiveRadians(v, 45.0);
  } else if (key == "min_step_deg") {
    options.min_step_rad = PositiveRadians(v, 45.0);
  } else if (key == "max_nodes") {
    options.max_nodes = static_cast<int>(r_.Integer(v, 1, 10000000));
  } else if (key == "time_limit_s") {
    options.time_limit_s = Positive(v, 1e6);
  } else if (key == "joint_speed_deg_s") {
    options.joint_speed_rad_s = PositiveRadians(v, 1e6);
  } else {
    REGRASP_DEMAND_MSG(false, "unknown planner key '" + std::string(key) + "'");
  }
}

std::string StepRangeProblem(const planner::PlannerOptions& options, const std::string& step_text,
                             const std::string& min_step_text) {
  // Compared in radians: equal degrees give equal radians, a degree round trip might not.
  if (options.min_step_rad <= options.step_rad) return "";
  return "reversed range: min_step_deg " + min_step_text + " must be <= step_deg " + step_text;
}

planner::Scene SceneParser::Parse(const YAML::Node& document) const {
  const YamlValue root{document, document.Mark(), ""};
  const YamlMap top(r_, root, kTopKeys);
  planner::Scene scene;
  scene.name = r_.PlainName(top.Require("name"), kAnyLength);
  if (auto d = top.Get("description")) scene.description = r_.String(*d, kAnyLength);
  if (auto g = top.Get("gravity")) {
    const auto [gx, gy] = r_.Pair(*g, "[gx, gy]", kMaxSceneCoordinate);
    if (gx == 0.0 && gy == 0.0) {
      r_.Fail(*g, "must not be zero, got [" + FormatNumber(gx) + ", " + FormatNumber(gy) + "]");
    }
    scene.g_ext_W = {gx, gy};
  }
  const YamlValue hand_value = top.Require("hand");
  scene.hand = Hand(hand_value);
  const YamlValue object_value = top.Require("object");
  scene.object = Object(object_value);
  scene.start = Grasp(top.Require("start"), scene.object.size());
  scene.goal = Grasp(top.Require("goal"), scene.object.size());
  if (auto p = top.Get("planner")) scene.planner = Planner(*p);

  // Semantic checks: both grasps must be buildable. The polygons were checked above with
  // their key paths, so these constructors should not throw; if they do, say where.
  std::optional<geometry::Hand> hand;
  try {
    hand.emplace(scene.hand);
  } catch (const base::InputError& e) {
    r_.Fail(hand_value, e.what());
  }
  std::optional<geometry::ConvexPolygon> object;
  try {
    object.emplace(scene.object);
  } catch (const base::InputError& e) {
    r_.Fail(object_value, e.what());
  }
  // A finger closes onto the object to about 1e-9 of the scene's size (the grasp placement's
  // touch tolerance); a contact band finer than 1e-8 of that size (10 times it) cannot be met.
  double scene_size = 1.0 + object->BoundingRadius();
  for (const geometry::FingerDef& finger : scene.hand.fingers) {
    double reach = geometry::Norm(finger.p_PoJ_P);
    for (const geometry::LinkDef& link : finger.links) reach += link.length;
    scene_size = std::max(scene_size, 1.0 + object->BoundingRadius() + reach);
  }
  if (scene.planner.contact_epsilon < kMinContactEpsilonPerSize * scene_size) {
    const std::optional<YamlValue> planner_value = top.Get("planner");
    std::optional<YamlValue> e;
    if (planner_value) e = YamlMap(r_, *planner_value, kPlannerKeys).Get("contact_epsilon");
    const std::string what =
        "must be >= " + base::FormatNumber(kMinContactEpsilonPerSize * scene_size) +
        " (1e-8 of the scene's size, the object's radius plus a finger's "
        "reach), got " +
        (e ? r_.Text(*e) : "the default " + base::FormatNumber(scene.planner.contact_epsilon));
    if (e) r_.Fail(*e, what);
    r_.Fail(object_value.mark, "planner.contact_epsilon", what);
  }
  for (const planner::SceneEnd end : {planner::SceneEnd::kStart, planner::SceneEnd::kGoal}) {
    const std::string_view key = planner::ToString(end);
    const mechanics::PlacementResult result = mechanics::PlaceGrasp(
        *hand, *object, planner::GraspAt(scene, end), scene.planner.contact_epsilon);
    if (!result.ok()) {
      const std::string what =
          result.message.empty() ? "the grasp cannot be placed" : result.message;
      r_.Fail(top.KeyMark(key), key, what);
    }
  }
  return scene;
}

}  // namespace

std::optional<planner::PlannerMethod> ParsePlannerMethod(std::string_view word) {
  for (const planner::PlannerMethod method :
       {planner::PlannerMethod::kThesis, planner::PlannerMethod::kContact}) {
    if (word == planner::ToString(method)) return method;
  }
  return std::nullopt;
}

planner::Scene ParseScene(std::string_view yaml_text, std::string_view source_name) {
  const YamlReader reader{std::string(source_name)};
  return internal::Guarded(reader, "scene", [&] {
    const YAML::Node document =
        internal::LoadDocument(reader, yaml_text, kFormat, "scene", /*opener=*/"a scene");
    return SceneParser(reader).Parse(document);
  });
}

planner::PlannerOptions OverridePlannerOptions(planner::PlannerOptions options,
                                               std::span<const PlannerFlag> flags) {
  const PlannerFlag* step = nullptr;
  const PlannerFlag* min_step = nullptr;
  for (const PlannerFlag& o : flags) {
    // Not method (its own option check) nor contact_epsilon (checked against the whole scene).
    REGRASP_DEMAND_MSG(std::any_of(std::begin(kPlannerFlagNames), std::end(kPlannerFlagNames),
                                   [&](const PlannerFlagName& n) { return n.key == o.key; }),
                       "not an overridable planner key '" + o.key + "'");
    // The flag stands for the file and the value for the key's: "--spokes: must be ...".
    const YamlReader reader{o.flag};
    YAML::Node node(o.value);
    node.SetTag("?");  // a plain scalar, as a number written in a file
    const YamlValue value{node, YAML::Mark::null_mark(), ""};
    internal::Guarded(reader, "option",
                      [&] { SceneParser(reader).PlannerKey(o.key, value, options); });
    if (o.key == "step_deg") step = &o;
    if (o.key == "min_step_deg") min_step = &o;
  }
  if (step || min_step) {
    const std::string step_text =
        step ? base::Printable(step->value) : "the scene's " + FormatDegrees(options.step_rad);
    const std::string min_step_text = min_step
                                          ? base::Printable(min_step->value)
                                          : "the scene's " + FormatDegrees(options.min_step_rad);
    if (const std::string what = StepRangeProblem(options, step_text, min_step_text);
        !what.empty()) {
      YamlReader((min_step ? min_step : step)->flag).Fail(YAML::Mark::null_mark(), "", what);
    }
  }
  return options;
}

planner::Scene LoadSceneFile(const std::filesystem::path& path) {
  return ParseScene(base::ReadFile(path, {"scene", kMaxFileBytes}), path.string());
}

}  // namespace regrasp::formats
