// Scene file reader (formats.md §1). yaml-cpp builds the node tree; everything else is done
// here by hand, because yaml-cpp 0.7 accepts duplicate keys, converts numbers loosely and
// reports problems as exceptions without a key path. Every problem leaves as one InputError
// line "<file>:<line>:<column>: <key.path>: <what is wrong>".
#include "regrasp/io/scene_file.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "regrasp/geometry/check.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/geometry/vec2.h"
#include "regrasp/mechanics/grasp.h"

namespace regrasp::io {
namespace {

using geometry::Vec2;

constexpr std::string_view kFormat = "regrasp.scene/1";
constexpr std::string_view kFormatFamily = "regrasp.scene/";
constexpr std::size_t kMaxNameLength = 100;
// Limits that keep a hostile file from turning into a hang (aliases let a small file name the
// same big list many times). Far beyond any hand or object the planner can use.
constexpr std::uintmax_t kMaxFileBytes = 16u << 20;
constexpr std::size_t kMaxPolygonVertices = 1024;
constexpr std::size_t kMaxFingers = 16;
constexpr std::size_t kMaxLinksPerFinger = 16;
constexpr double kMaxJointDeg = 360.0;

// ----------------------------------------------------------------------------------------
// Text helpers. Every user-supplied string shown in a message goes through Printable so the
// message stays one line.

std::string Printable(std::string_view s, std::size_t max_chars = 60) {
  std::string out;
  std::size_t shown = 0;
  for (char ch : s) {
    if (shown == max_chars) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += ch;
    }
    ++shown;
  }
  return out;
}

// Collapses any line breaks in text we did not write (exception messages) into spaces.
std::string OneLine(std::string_view s) {
  std::string out;
  bool pending_space = false;
  for (char ch : s) {
    if (ch == '\n' || ch == '\r') {
      pending_space = !out.empty();
      continue;
    }
    if (pending_space) {
      if (out.back() != ' ') out += ' ';
      pending_space = false;
    }
    out += ch;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// Shortest round-trip text of a computed number, exponent without '+' or leading zeros
// ("1e6", "0.005", "-3").
std::string FormatNumber(double v) {
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  if (ec != std::errc()) return "?";
  std::string s(buf.data(), end);
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e);
  std::string exponent = s.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
  return mantissa + "e" + sign + exponent;
}

// A default angle for a message, in degrees, without the round-off of the radian round trip.
std::string FormatDegrees(double rad) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.12g", geometry::RadToDeg(rad));
  return buf.data();
}

std::string Join(std::string_view path, std::string_view key) {
  if (path.empty()) return std::string(key);
  return std::string(path) + "." + std::string(key);
}

std::string Index(std::string_view path, std::size_t i) {
  return std::string(path) + "[" + std::to_string(i) + "]";
}

// What a node is, for "expected X, got Y" messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Scalar:
      if (node.Tag() == "!") return "the quoted string \"" + Printable(node.Scalar()) + "\"";
      return "'" + Printable(node.Scalar()) + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = above;
    }
  }
  return row[b.size()];
}

bool IsPlainName(std::string_view s) {
  if (s.empty() || s.size() > kMaxNameLength || s == "." || s == "..") return false;
  return std::all_of(s.begin(), s.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
           ch == '.' || ch == '_' || ch == '-';
  });
}

// ----------------------------------------------------------------------------------------
// Numbers. yaml-cpp's own conversion goes through iostreams (locale, hex, leading spaces); we
// accept exactly the YAML 1.2 core-schema decimal forms instead.

enum class NumberKind { kFinite, kNonFinite, kOverflow, kNotANumber };

struct ParsedNumber {
  NumberKind kind = NumberKind::kNotANumber;
  double value = 0.0;
};

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

ParsedNumber ParseNumber(std::string_view text) {
  std::string_view body = text;
  bool negative = false;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
    negative = body[0] == '-';
    body.remove_prefix(1);
  }
  const std::string lower = Lower(body);
  if (lower == ".inf" || lower == "inf" || lower == "infinity") {
    return {NumberKind::kNonFinite, negative ? -INFINITY : INFINITY};
  }
  if ((lower == ".nan" || lower == "nan") && text.size() == body.size()) {
    return {NumberKind::kNonFinite, NAN};
  }
  // [digits][.digits] with at least one digit, then an optional exponent.
  std::size_t i = 0;
  std::size_t mantissa_digits = 0;
  while (i < body.size() && IsDigit(body[i])) ++i, ++mantissa_digits;
  if (i < body.size() && body[i] == '.') {
    ++i;
    while (i < body.size() && IsDigit(body[i])) ++i, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return {};
  if (i < body.size() && (body[i] == 'e' || body[i] == 'E')) {
    ++i;
    if (i < body.size() && (body[i] == '+' || body[i] == '-')) ++i;
    std::size_t exponent_digits = 0;
    while (i < body.size() && IsDigit(body[i])) ++i, ++exponent_digits;
    if (exponent_digits == 0) return {};
  }
  if (i != body.size()) return {};

  double value = 0.0;
  const auto [end, ec] = std::from_chars(body.data(), body.data() + body.size(), value);
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow: a negative exponent can only underflow.
    const auto e = Lower(body).find('e');
    const bool underflow = e != std::string::npos && e + 1 < body.size() && body[e + 1] == '-';
    if (underflow) return {NumberKind::kFinite, 0.0};
    return {NumberKind::kOverflow, negative ? -INFINITY : INFINITY};
  }
  if (ec != std::errc() || end != body.data() + body.size()) return {};
  return {NumberKind::kFinite, negative ? -value : value};
}

// ----------------------------------------------------------------------------------------
// A value in the document: its node, where to point at it, and its key path.

struct Value {
  YAML::Node node;
  YAML::Mark mark;
  std::string path;
};

class Parser;

// A mapping whose keys were checked: every key a plain scalar, known and given once.
class Map {
 public:
  Map(const Parser& parser, const Value& value, std::span<const std::string_view> known);

  bool Has(std::string_view key) const { return Find(key) != nullptr; }
  std::optional<Value> Get(std::string_view key) const;
  Value Require(std::string_view key) const;
  /// Mark of the key itself (for errors about the key rather than its value).
  YAML::Mark KeyMark(std::string_view key) const;
  std::string Path(std::string_view key) const { return Join(value_.path, key); }

 private:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value_node;
  };
  const Entry* Find(std::string_view key) const;

  const Parser& parser_;
  Value value_;
  std::vector<Entry> entries_;
};

class Parser {
 public:
  explicit Parser(std::string_view source_name) : source_(source_name) {}

  [[noreturn]] void Fail(const YAML::Mark& mark, std::string_view path,
                         std::string_view what) const {
    std::string message = Printable(source_, 4096);
    if (mark.line >= 0 && mark.column >= 0) {
      message += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    }
    message += ": ";
    if (!path.empty()) message += std::string(path) + ": ";
    message += what;
    throw InputError(OneLine(message));
  }
  [[noreturn]] void Fail(const Value& v, std::string_view what) const {
    Fail(v.mark, v.path, what);
  }

  planner::Scene Parse(const YAML::Node& document);

  // --- scalar readers ---------------------------------------------------------------------
  ParsedNumber NumberOf(const Value& v) const {
    const YAML::Node& n = v.node;
    if (!n.IsScalar()) Fail(v, "expected a number, got " + Describe(n));
    const std::string& tag = n.Tag();
    if (tag == "!") {
      Fail(v, "expected a number, got " + Describe(n) + " (write numbers without quotes)");
    }
    if (tag != "?" && tag != "tag:yaml.org,2002:float" && tag != "tag:yaml.org,2002:int") {
      Fail(v, "expected a number, got a value tagged '" + Printable(tag) + "'");
    }
    ParsedNumber p = ParseNumber(n.Scalar());
    if (p.kind == NumberKind::kNotANumber) Fail(v, "expected a number, got " + Describe(n));
    return p;
  }

  /// A finite number that fits a double.
  double FiniteNumber(const Value& v) const {
    const ParsedNumber p = NumberOf(v);
    if (p.kind == NumberKind::kNonFinite) {
      Fail(v, "must be a finite number, got " + Printable(v.node.Scalar()));
    }
    if (p.kind == NumberKind::kOverflow) {
      Fail(v, "absurdly large number (it does not even fit a double), got " +
                  Printable(v.node.Scalar()));
    }
    return p.value;
  }

  /// A finite number with |value| <= max_abs.
  double Number(const Value& v, double max_abs = kMaxSceneCoordinate) const {
    const double d = FiniteNumber(v);
    if (std::fabs(d) > max_abs) {
      Fail(v, "absurdly large number (|value| must be <= " + FormatNumber(max_abs) + "), got " +
                  Printable(v.node.Scalar()));
    }
    return d;
  }

  std::string Text(const Value& v) const { return Printable(v.node.Scalar()); }

  /// An integral number in [lo, hi] (a range error says more than "absurdly large" would).
  long Integer(const Value& v, long lo, long hi) const {
    const double d = FiniteNumber(v);
    if (d != std::floor(d)) Fail(v, "must be an integer, got " + Text(v));
    if (d < static_cast<double>(lo) || d > static_cast<double>(hi)) {
      Fail(v, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "], got " + Text(v));
    }
    return static_cast<long>(d);
  }

  /// A number in (0, hi].
  double Positive(const Value& v, double hi = kMaxSceneCoordinate) const {
    const double d = Number(v);
    if (!(d > 0.0)) Fail(v, "must be > 0, got " + Text(v));
    if (d > hi) Fail(v, "must be <= " + FormatNumber(hi) + ", got " + Text(v));
    return d;
  }

  std::string String(const Value& v) const {
    if (!v.node.IsScalar()) Fail(v, "expected a string, got " + Describe(v.node));
    return v.node.Scalar();
  }

  std::string PlainName(const Value& v) const {
    std::string s = String(v);
    if (!IsPlainName(s)) {
      Fail(v, "not a plain name: '" + Printable(s) +
                  "' (use 1 to 100 of the characters A-Z a-z 0-9 . _ -, and not '.' or '..')");
    }
    return s;
  }

  // --- lists ------------------------------------------------------------------------------
  /// The items of a list, each with its path `path[i]`.
  std::vector<Value> Items(const Value& v, std::string_view expected, std::size_t max_items) const {
    if (!v.node.IsSequence())
      Fail(v, "expected " + std::string(expected) + ", got " + Describe(v.node));
    if (v.node.size() > max_items) {
      Fail(v, "too many items: at most " + std::to_string(max_items) + ", got " +
                  std::to_string(v.node.size()));
    }
    std::vector<Value> items;
    std::size_t i = 0;
    for (auto it = v.node.begin(); it != v.node.end(); ++it, ++i) {
      const YAML::Node item = *it;
      // A null item has no useful mark of its own; point at the list.
      items.push_back({item, item.IsNull() ? v.mark : item.Mark(), Index(v.path, i)});
    }
    return items;
  }

  /// Two numbers [a, b].
  std::pair<double, double> Pair(const Value& v, std::string_view expected,
                                 double max_abs = kMaxSceneCoordinate) const {
    if (!v.node.IsSequence() || v.node.size() != 2) {
      Fail(v,
           "expected " + std::string(expected) + " (a list of 2 numbers), got " + Describe(v.node));
    }
    const std::vector<Value> items = Items(v, expected, 2);
    return {Number(items[0], max_abs), Number(items[1], max_abs)};
  }

  Vec2 Point(const Value& v) const {
    const auto [x, y] = Pair(v, "[x, y]");
    return {x, y};
  }

  /// A joint range [lo, hi] in degrees, lo < hi, both within [-360, 360]; returned in radians.
  std::pair<double, double> DegRange(const Value& v) const {
    const std::vector<Value> items = [&] {
      if (!v.node.IsSequence() || v.node.size() != 2) {
        Fail(v,
             "expected [lower, upper] in degrees (a list of 2 numbers), got " + Describe(v.node));
      }
      return Items(v, "[lower, upper]", 2);
    }();
    std::array<double, 2> deg{};
    for (int i = 0; i < 2; ++i) {
      deg[i] = Number(items[i]);
      if (std::fabs(deg[i]) > kMaxJointDeg) {
        Fail(items[i], "joint limit must be in [-360, 360] degrees, got " + Text(items[i]));
      }
    }
    if (!(deg[0] < deg[1])) {
      Fail(v, "reversed range: lower limit " + Text(items[0]) + " must be < upper limit " +
                  Text(items[1]));
    }
    return {geometry::DegToRad(deg[0]), geometry::DegToRad(deg[1])};
  }

  /// A list of [x, y] vertices checked with geometry::FindPolygonProblem.
  std::vector<Vec2> Polygon(const Value& v) const {
    std::vector<Vec2> vertices;
    for (const Value& item : Items(v, "a list of [x, y] vertices", kMaxPolygonVertices)) {
      vertices.push_back(Point(item));
    }
    CheckPolygon(v, vertices);
    return vertices;
  }

  void CheckPolygon(const Value& v, std::span<const Vec2> vertices) const {
    if (auto problem = geometry::FindPolygonProblem(vertices)) {
      Fail(v, "invalid polygon: " + *problem);
    }
  }

  // --- sections ---------------------------------------------------------------------------
  geometry::HandDef Hand(const Value& v) const;
  /// `names`: the name values of the fingers before this one (for uniqueness); this one's is added.
  geometry::FingerDef Finger(const Value& v, std::vector<Value>& names) const;
  geometry::LinkDef Link(const Value& v, std::size_t index) const;
  std::vector<Vec2> Object(const Value& v) const;
  mechanics::GraspDef Grasp(const Value& v, std::size_t object_vertices) const;
  planner::PlannerOptions Planner(const Value& v) const;

 private:
  std::string source_;
};

// ----------------------------------------------------------------------------------------
// Map

Map::Map(const Parser& parser, const Value& value, std::span<const std::string_view> known)
    : parser_(parser), value_(value) {
  if (!value.node.IsMap()) {
    parser.Fail(value, "expected a mapping (key: value pairs), got " + Describe(value.node));
  }
  for (auto it = value.node.begin(); it != value.node.end(); ++it) {
    const YAML::Node key_node = it->first;
    if (!key_node.IsScalar()) {
      parser.Fail(key_node.Mark(), value.path,
                  "keys must be plain words, got " + Describe(key_node) + " as a key");
    }
    const std::string key = key_node.Scalar();
    const std::string path = Join(value.path, Printable(key));
    if (const Entry* first = Find(key)) {
      const YAML::Mark m = first->key_node.Mark();
      parser.Fail(key_node.Mark(), path,
                  "duplicate key '" + Printable(key) + "' (first given at line " +
                      std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1) +
                      ")");
    }
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string what = "unknown key '" + Printable(key) + "'";
      std::string_view best;
      std::size_t best_distance = 3;
      for (std::string_view k : known) {
        const std::size_t d = EditDistance(Lower(key), k);
        if (d < best_distance && d < std::max(key.size(), k.size())) {
          best_distance = d;
          best = k;
        }
      }
      if (!best.empty()) {
        what += " (did you mean '" + std::string(best) + "'?)";
      } else {
        what += " (expected one of:";
        for (std::size_t i = 0; i < known.size(); ++i) {
          what += (i == 0 ? " " : ", ") + std::string(known[i]);
        }
        what += ")";
      }
      parser.Fail(key_node.Mark(), path, what);
    }
    entries_.push_back({key, key_node, it->second});
  }
}

const Map::Entry* Map::Find(std::string_view key) const {
  for (const Entry& e : entries_) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

std::optional<Value> Map::Get(std::string_view key) const {
  const Entry* e = Find(key);
  if (e == nullptr) return std::nullopt;
  // A null value ("key:" with nothing after it) is marked at the next token; point at the key.
  const YAML::Mark mark = e->value_node.IsNull() ? e->key_node.Mark() : e->value_node.Mark();
  return Value{e->value_node, mark, Path(key)};
}

Value Map::Require(std::string_view key) const {
  std::optional<Value> v = Get(key);
  if (!v) parser_.Fail(value_.mark, Path(key), "missing required key '" + std::string(key) + "'");
  return *v;
}

YAML::Mark Map::KeyMark(std::string_view key) const {
  const Entry* e = Find(key);
  return e != nullptr ? e->key_node.Mark() : value_.mark;
}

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
constexpr std::array<std::string_view, 7> kPlannerKeys = {
    "spokes",    "contact_epsilon", "step_deg",         "min_step_deg",
    "max_nodes", "time_limit_s",    "joint_speed_deg_s"};

geometry::HandDef Parser::Hand(const Value& v) const {
  const Map hand(*this, v, kHandKeys);
  geometry::HandDef def;

  const Map palm(*this, hand.Require("palm"), kPalmKeys);
  if (auto pose_value = palm.Get("pose")) {
    const Map pose(*this, *pose_value, kPoseKeys);
    Vec2 p{0.0, 0.0};
    double theta_deg = 0.0;
    if (auto x = pose.Get("x")) p.x = Number(*x);
    if (auto y = pose.Get("y")) p.y = Number(*y);
    if (auto t = pose.Get("theta_deg")) theta_deg = Number(*t);
    def.palm.X_WP = geometry::Pose2(p, geometry::DegToRad(theta_deg));
  }
  def.palm.polygon = Polygon(palm.Require("polygon"));

  const Value fingers = hand.Require("fingers");
  const std::vector<Value> items = Items(fingers, "a list of fingers", kMaxFingers);
  if (items.empty()) Fail(fingers, "a hand needs at least one finger, got an empty list");
  std::vector<Value> names;
  for (const Value& item : items) def.fingers.push_back(Finger(item, names));
  return def;
}

geometry::FingerDef Parser::Finger(const Value& v, std::vector<Value>& names) const {
  const Map finger(*this, v, kFingerKeys);
  geometry::FingerDef def;
  const Value name = finger.Require("name");
  def.name = PlainName(name);
  for (const Value& earlier : names) {
    if (earlier.node.Scalar() == def.name) {
      Fail(name, "duplicate finger name '" + Text(name) + "' (also " + earlier.path + ")");
    }
  }
  names.push_back(name);
  def.p_PoJ_P = Point(finger.Require("base"));
  std::tie(def.lower_rad, def.upper_rad) = DegRange(finger.Require("limits_deg"));
  const Value links = finger.Require("links");
  const std::vector<Value> items = Items(links, "a list of links", kMaxLinksPerFinger);
  if (items.empty()) Fail(links, "a finger needs at least one link, got an empty list");
  def.links.clear();
  for (std::size_t j = 0; j < items.size(); ++j) def.links.push_back(Link(items[j], j));
  return def;
}

geometry::LinkDef Parser::Link(const Value& v, std::size_t index) const {
  const Map link(*this, v, kLinkKeys);
  geometry::LinkDef def;
  if (index == 0) {
    for (std::string_view key : {std::string_view("limits_deg"), std::string_view("rest_deg")}) {
      if (link.Has(key)) {
        Fail(link.KeyMark(key), link.Path(key),
             "not allowed on links[0]: joint 0 uses the finger's limits_deg and closes onto the "
             "object (give limits_deg and rest_deg on links 1 and later only)");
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
    const std::vector<Value> bounds = Items(*limits, "[lower, upper]", 2);
    lower_deg = Number(bounds[0]);
    upper_deg = Number(bounds[1]);
    limits_text = "[" + Text(bounds[0]) + ", " + Text(bounds[1]) + "]";
  } else {
    def.lower_rad = geometry::DegToRad(lower_deg);
    def.upper_rad = geometry::DegToRad(upper_deg);
  }
  if (auto rest = link.Get("rest_deg")) {
    const double rest_deg = Number(*rest);
    if (rest_deg < lower_deg || rest_deg > upper_deg) {
      Fail(*rest, "must lie within the joint's limits_deg " + limits_text + ", got " + Text(*rest));
    }
    def.rest_rad = geometry::DegToRad(rest_deg);
  } else if (0.0 < lower_deg || 0.0 > upper_deg) {
    Fail(link.KeyMark("limits_deg"), link.Path("rest_deg"),
         "the default rest_deg 0 lies outside limits_deg " + limits_text +
             "; give a rest_deg within them");
  }
  return def;
}

std::vector<Vec2> Parser::Object(const Value& v) const {
  const Map object(*this, v, kObjectKeys);
  const bool has_polygon = object.Has("polygon");
  const bool has_regular = object.Has("regular");
  if (has_polygon && has_regular) {
    Fail(v, "give exactly one of 'polygon' or 'regular', not both");
  }
  if (!has_polygon && !has_regular) {
    Fail(v, "missing the object's shape: give exactly one of 'polygon' or 'regular'");
  }
  if (has_polygon) return Polygon(*object.Get("polygon"));

  const Value regular_value = *object.Get("regular");
  const Map regular(*this, regular_value, kRegularKeys);
  const long sides = Integer(regular.Require("sides"), 3, 256);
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

mechanics::GraspDef Parser::Grasp(const Value& v, std::size_t object_vertices) const {
  const Map grasp(*this, v, kGraspKeys);
  mechanics::GraspDef def;
  const Value edge = grasp.Require("palm_edge");
  const double e = Number(edge);
  if (e != std::floor(e))
    Fail(edge, "must be an integer (an object edge index), got " + Text(edge));
  if (e < 0.0 || e >= static_cast<double>(object_vertices)) {
    Fail(edge, "index out of range: the object has " + std::to_string(object_vertices) +
                   " edges (0.." + std::to_string(object_vertices - 1) + "), got " + Text(edge));
  }
  def.palm_edge = static_cast<int>(e);
  def.x = 0.0;
  if (auto x = grasp.Get("x")) def.x = Number(*x);
  return def;
}

planner::PlannerOptions Parser::Planner(const Value& v) const {
  const Map planner(*this, v, kPlannerKeys);
  planner::PlannerOptions options;
  if (auto s = planner.Get("spokes")) options.spokes = static_cast<int>(Integer(*s, 1, 360));
  if (auto e = planner.Get("contact_epsilon")) options.contact_epsilon = Positive(*e, 10.0);
  std::optional<Value> step = planner.Get("step_deg");
  std::optional<Value> min_step = planner.Get("min_step_deg");
  std::string step_text = "the default " + FormatDegrees(options.step_rad);
  std::string min_step_text = "the default " + FormatDegrees(options.min_step_rad);
  if (step) {
    options.step_rad = geometry::DegToRad(Positive(*step, 45.0));
    step_text = Text(*step);
  }
  if (min_step) {
    options.min_step_rad = geometry::DegToRad(Positive(*min_step, 45.0));
    min_step_text = Text(*min_step);
  }
  // Compared in radians: equal degrees give equal radians, a degree round trip might not.
  if (options.min_step_rad > options.step_rad) {
    const std::string what =
        "reversed range: min_step_deg " + min_step_text + " must be <= step_deg " + step_text;
    if (min_step) Fail(*min_step, what);
    Fail(*step, what);
  }
  if (auto n = planner.Get("max_nodes")) {
    options.max_nodes = static_cast<int>(Integer(*n, 1, 10000000));
  }
  if (auto t = planner.Get("time_limit_s")) options.time_limit_s = Positive(*t, 1e6);
  if (auto w = planner.Get("joint_speed_deg_s")) {
    options.joint_speed_rad_s = geometry::DegToRad(Positive(*w, 1e6));
  }
  return options;
}

planner::Scene Parser::Parse(const YAML::Node& document) {
  const Value root{document, document.Mark(), ""};
  if (!document.IsMap()) {
    Fail(root, "not a regrasp scene: the YAML document is " + Describe(document) +
                   ", expected a mapping that starts with 'format: " + std::string(kFormat) + "'");
  }
  // The format comes first, so that some other YAML file is called what it is rather than
  // a scene full of unknown keys.
  std::optional<Value> format;
  for (auto it = document.begin(); it != document.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == "format") {
      format =
          Value{it->second, it->second.IsNull() ? it->first.Mark() : it->second.Mark(), "format"};
      break;
    }
  }
  if (!format) {
    Fail(root.mark, "format",
         "not a regrasp scene: missing required key 'format' (a scene starts with 'format: " +
             std::string(kFormat) + "')");
  }
  if (!format->node.IsScalar() || format->node.Scalar() != kFormat) {
    const bool other_version =
        format->node.IsScalar() && format->node.Scalar().rfind(kFormatFamily, 0) == 0;
    Fail(*format,
         std::string(other_version ? "unsupported scene format version" : "not a regrasp scene") +
             ": expected '" + std::string(kFormat) + "', got " + Describe(format->node));
  }

  const Map top(*this, root, kTopKeys);
  planner::Scene scene;
  scene.name = PlainName(top.Require("name"));
  if (auto d = top.Get("description")) scene.description = String(*d);
  if (auto g = top.Get("gravity")) {
    const auto [gx, gy] = Pair(*g, "[gx, gy]");
    if (gx == 0.0 && gy == 0.0) {
      Fail(*g, "must not be zero, got [" + FormatNumber(gx) + ", " + FormatNumber(gy) + "]");
    }
    scene.g_ext_W = {gx, gy};
  }
  const Value hand_value = top.Require("hand");
  scene.hand = Hand(hand_value);
  const Value object_value = top.Require("object");
  scene.object = Object(object_value);
  scene.start = Grasp(top.Require("start"), scene.object.size());
  scene.goal = Grasp(top.Require("goal"), scene.object.size());
  if (auto p = top.Get("planner")) scene.planner = Planner(*p);

  // Semantic checks: both grasps must be buildable. The polygons were checked above with
  // their key paths, so these constructors should not throw; if they do, say where.
  std::optional<geometry::Hand> hand;
  try {
    hand.emplace(scene.hand);
  } catch (const InputError& e) {
    Fail(hand_value, e.what());
  }
  std::optional<geometry::ConvexPolygon> object;
  try {
    object.emplace(scene.object);
  } catch (const InputError& e) {
    Fail(object_value, e.what());
  }
  for (const auto& [key, grasp] :
       {std::pair<std::string_view, const mechanics::GraspDef*>{"start", &scene.start},
        std::pair<std::string_view, const mechanics::GraspDef*>{"goal", &scene.goal}}) {
    const mechanics::PlacementResult result =
        mechanics::PlaceGrasp(*hand, *object, *grasp, scene.planner.contact_epsilon);
    if (!result.ok()) {
      const std::string what =
          result.message.empty() ? "the grasp cannot be placed" : result.message;
      Fail(top.KeyMark(key), key, what);
    }
  }
  return scene;
}

// Scene files are UTF-8 text. yaml-cpp silently drops some control bytes and reads binary
// data as a plain scalar, so check first and say "not a text file" at the first bad byte.
void CheckText(const Parser& parser, std::string_view text) {
  int line = 0;
  int column = 0;
  std::size_t i = 0;
  auto fail = [&](std::string_view what) {
    YAML::Mark mark;
    mark.pos = static_cast<int>(i);
    mark.line = line;
    mark.column = column;
    parser.Fail(mark, "",
                "not a text file: " + std::string(what) + " (a scene file is UTF-8 YAML)");
  };
  auto hex = [](unsigned char c) {
    static constexpr char kHex[] = "0123456789abcdef";
    return std::string("0x") + kHex[c >> 4] + kHex[c & 15];
  };
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      column = 0;
      ++i;
      continue;
    }
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) fail("control byte " + hex(c));
      ++column;
      ++i;
      continue;
    }
    std::size_t length = 0;
    std::uint32_t code = 0;
    if ((c & 0xe0) == 0xc0) {
      length = 2;
      code = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      length = 3;
      code = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      length = 4;
      code = c & 0x07;
    } else {
      fail("invalid UTF-8 byte " + hex(c));
    }
    if (i + length > text.size()) fail("truncated UTF-8 sequence");
    for (std::size_t k = 1; k < length; ++k) {
      const auto cc = static_cast<unsigned char>(text[i + k]);
      if ((cc & 0xc0) != 0x80) fail("invalid UTF-8 byte " + hex(cc));
      code = (code << 6) | (cc & 0x3f);
    }
    static constexpr std::uint32_t kMinCode[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < kMinCode[length] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) {
      fail("invalid UTF-8 sequence");
    }
    if (code >= 0x80 && code <= 0x9f && code != 0x85) fail("control character");
    ++column;
    i += length;
  }
}

// Counts the YAML documents in `text` through yaml-cpp's public event interface. YAML::LoadAll
// in yaml-cpp 0.7 never returns on some malformed input (a stray ',' makes the parser report an
// empty document forever without consuming a character: yaml-cpp issue #1040, fixed upstream
// after 0.7), so we stop as soon as a document starts where the previous one did.
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { start_ = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  /// Number of documents; throws InputError where the parser gets stuck.
  std::size_t Count(const Parser& parser, std::string_view text) {
    std::istringstream in{std::string(text)};
    YAML::Parser yaml(in);
    std::size_t count = 0;
    int previous_start = -1;
    while (yaml.HandleNextDocument(*this)) {
      if (start_.pos == previous_start || count > text.size()) {
        const auto at = static_cast<std::size_t>(std::max(start_.pos, 0));
        parser.Fail(start_, "",
                    "not valid YAML: unexpected " + (at < text.size()
                                                         ? "'" + Printable(text.substr(at, 1)) + "'"
                                                         : std::string("end of input")));
      }
      previous_start = start_.pos;
      if (count == 1) second_start_ = start_;
      ++count;
    }
    return count;
  }
  /// Where the second document starts (valid when Count() > 1).
  const YAML::Mark& second_start() const { return second_start_; }

 private:
  YAML::Mark start_;
  YAML::Mark second_start_;
};

}  // namespace

planner::Scene ParseScene(std::string_view yaml_text, std::string_view source_name) {
  const Parser parser(source_name);
  try {
    CheckText(parser, yaml_text);
    DocumentCounter counter;
    const std::size_t count = counter.Count(parser, yaml_text);
    const YAML::Node document = count == 0 ? YAML::Node() : YAML::Load(std::string(yaml_text));
    // A document that is only "---" or "~" is as empty as a file of comments.
    if (count == 0 || (count == 1 && document.IsNull())) {
      parser.Fail(YAML::Mark::null_mark(), "",
                  "empty scene file: no YAML content (a scene starts with 'format: " +
                      std::string(kFormat) + "')");
    }
    if (count > 1) {
      parser.Fail(counter.second_start(), "",
                  "a scene file holds one YAML document, found " + std::to_string(count) +
                      " (remove the extra '---' separators)");
    }
    Parser document_parser(source_name);
    return document_parser.Parse(document);
  } catch (const InputError&) {
    throw;
  } catch (const YAML::ParserException& e) {
    parser.Fail(e.mark, "", "not valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    parser.Fail(e.mark, "", "could not read the YAML: " + e.msg);
  } catch (const InternalError& e) {
    // Still an InputError at this edge (callers reject the file and carry on), but the text
    // says it is a bug.
    parser.Fail(YAML::Mark::null_mark(), "", e.what());
  } catch (const std::exception& e) {
    parser.Fail(
        YAML::Mark::null_mark(), "",
        std::string("internal error (a bug in regrasp) while reading the scene: ") + e.what());
  } catch (...) {
    parser.Fail(YAML::Mark::null_mark(), "",
                "internal error (a bug in regrasp) while reading the scene: unknown exception");
  }
}

planner::Scene LoadSceneFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  auto fail = [&](const std::string& what) -> void {
    throw InputError(OneLine(Printable(name, 4096) + ": " + what));
  };
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    if (ec && ec != std::errc::no_such_file_or_directory) {
      fail("cannot read scene file: " + ec.message());
    }
    fail("cannot read scene file: no such file");
  }
  if (std::filesystem::is_directory(status)) fail("cannot read scene file: it is a directory");
  if (!std::filesystem::is_regular_file(status)) {
    fail("cannot read scene file: not a regular file");
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes) {
    fail("scene file too large: " + std::to_string(size) + " bytes (at most " +
         std::to_string(kMaxFileBytes) + ")");
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    fail("cannot read scene file: " +
         std::string(errno != 0 ? std::strerror(errno) : "cannot open"));
  }
  std::string text;
  std::array<char, 65536> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    text.append(buffer.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes) {
      fail("scene file too large: more than " + std::to_string(kMaxFileBytes) + " bytes");
    }
  }
  if (in.bad()) {
    fail("cannot read scene file: " +
         std::string(errno != 0 ? std::strerror(errno) : "read error"));
  }
  return ParseScene(text, name);
}

}  // namespace regrasp::io
