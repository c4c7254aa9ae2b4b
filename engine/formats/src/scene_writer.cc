// Scene file writer: the inverse of scene_file.cc. Text is built by hand rather than through
// yaml-cpp's emitter so that the layout, the quoting and every digit are ours and stable.
#include "regrasp/formats/scene_writer.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/text.h"
#include "regrasp/base/utf8.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/geometry/vec2.h"

namespace regrasp::formats {
namespace {

using geometry::Vec2;

constexpr std::size_t kMaxNameLength = 100;

[[noreturn]] void FailField(std::string_view path, std::string_view what) {
  throw base::InputError("cannot write scene: " + std::string(path) + ": " + std::string(what));
}

// Shortest text that reads back to exactly `v`, exponent without '+' or leading zeros.
std::string Number(double v, std::string_view path) {
  if (!std::isfinite(v)) FailField(path, "not a finite number");
  return base::FormatNumber(v);
}

// Degrees for a radian value. The reader computes DegToRad(d) = d * kPi / 180, which is
// monotone in d. A degree double is 32 or 64 radian doubles wide, so consecutive d land about
// 0.56 or 1.1 radian doubles apart: a radian value has zero, one or two degree preimages, all
// within a few doubles of RadToDeg(rad) (four roundings separate them). We look there and take
// the exact preimage with the shortest text ("1.5" rather than "1.5000000000000002"); if none
// hits `rad` exactly (an angle that did not come from degrees), the d whose image is nearest.
std::string Degrees(double rad, std::string_view path) {
  if (!std::isfinite(rad)) FailField(path, "not a finite number");
  const double centre = geometry::RadToDeg(rad);
  if (!std::isfinite(centre)) FailField(path, "angle too large to write in degrees");
  constexpr int kReach = 16;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Candidates in the order centre, centre-1, centre+1, centre-2, ... (ties go to the nearest).
  std::array<double, 2 * kReach + 1> candidates{};
  candidates[0] = centre;
  double below = centre;
  double above = centre;
  for (int k = 1; k <= kReach; ++k) {
    below = std::nextafter(below, -kInf);
    above = std::nextafter(above, kInf);
    candidates[2 * k - 1] = below;
    candidates[2 * k] = above;
  }
  double best_error = kInf;
  for (double d : candidates) {
    best_error = std::min(best_error, std::fabs(geometry::DegToRad(d) - rad));
  }
  std::string best;
  for (double d : candidates) {
    if (std::fabs(geometry::DegToRad(d) - rad) != best_error) continue;
    std::string text = Number(d, path);
    if (best.empty() || text.size() < best.size()) best = std::move(text);
  }
  return best;
}

std::string Point(const Vec2& p, std::string_view path) {
  return "[" + Number(p.x, path) + ", " + Number(p.y, path) + "]";
}

std::string Polygon(std::span<const Vec2> vertices, std::string_view path) {
  std::string out = "[";
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (i > 0) out += ", ";
    out += Point(vertices[i], std::string(path) + "[" + std::to_string(i) + "]");
  }
  return out + "]";
}

std::string DegRange(double lower_rad, double upper_rad, std::string_view path) {
  return "[" + Degrees(lower_rad, path) + ", " + Degrees(upper_rad, path) + "]";
}

// A plain name as the reader accepts it. The YAML null words are plain names too, but unquoted
// they would read back as an empty value, so those are quoted.
std::string Name(const std::string& name, std::string_view path) {
  const bool plain = !name.empty() && name.size() <= kMaxNameLength && name != "." &&
                     name != ".." && std::all_of(name.begin(), name.end(), [](char ch) {
                       return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                              (ch >= '0' && ch <= '9') || ch == '.' || ch == '_' || ch == '-';
                     });
  if (!plain) {
    FailField(path,
              "not a plain name (1 to 100 of the characters A-Z a-z 0-9 . _ -, not '.' or '..')");
  }
  if (name == "null" || name == "Null" || name == "NULL") return "\"" + name + "\"";
  return name;
}

// A YAML double-quoted scalar. Control characters (C0, DEL, C1) are escaped, because the reader
// rejects them raw; everything else, UTF-8 included, is copied. Invalid UTF-8 cannot be held by
// a YAML document at all.
std::string Quoted(std::string_view text, std::string_view path) {
  static constexpr char kHex[] = "0123456789abcdef";
  auto hex_escape = [](std::uint32_t code) {
    return std::string("\\x") + kHex[(code >> 4) & 15] + kHex[code & 15];
  };
  std::string out = "\"";
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if (c == '"') {
        out += "\\\"";
      } else if (c == '\\') {
        out += "\\\\";
      } else if (!base::AppendControlEscape(c, out)) {
        out += static_cast<char>(c);
      }
      ++i;
      continue;
    }
    using Problem = base::Utf8Char::Problem;
    const base::Utf8Char ch = base::DecodeUtf8(text, i);
    if (ch.problem == Problem::kTruncated)
      FailField(path, "not valid UTF-8 (truncated at the end)");
    if (ch.problem != Problem::kNone) {
      const std::size_t bad = ch.problem == Problem::kBadContinuation ? ch.bad_at : i;
      FailField(path, "not valid UTF-8 (byte " + std::to_string(bad) + ")");
    }
    if (ch.code <= 0x9f) {
      out += hex_escape(ch.code);
    } else {
      out.append(text.substr(i, ch.length));
    }
    i += ch.length;
  }
  return out + "\"";
}

[[noreturn]] void FailPath(const std::filesystem::path& path, const std::string& what) {
  throw base::InputError(path.string() + ": " + what);
}

}  // namespace

std::string SceneYaml(const planner::Scene& scene) {
  std::string out;
  auto line = [&out](std::string_view indent, std::string_view key, const std::string& value) {
    out.append(indent).append(key).append(": ").append(value).append("\n");
  };
  line("", "format", "regrasp.scene/1");
  line("", "name", Name(scene.name, "name"));
  line("", "description", Quoted(scene.description, "description"));
  line("", "gravity", Point(scene.g_ext_W, "gravity"));

  const geometry::HandDef& hand = scene.hand;
  out += "hand:\n  palm:\n";
  const geometry::Pose2& X_WP = hand.palm.X_WP;
  line("    ", "pose",
       "{x: " + Number(X_WP.translation().x, "hand.palm.pose.x") +
           ", y: " + Number(X_WP.translation().y, "hand.palm.pose.y") +
           ", theta_deg: " + Degrees(X_WP.angle_rad(), "hand.palm.pose.theta_deg") + "}");
  line("    ", "polygon", Polygon(hand.palm.polygon, "hand.palm.polygon"));
  out += "  fingers:\n";
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    const geometry::FingerDef& finger = hand.fingers[f];
    const std::string path = "hand.fingers[" + std::to_string(f) + "]";
    line("    - ", "name", Name(finger.name, path + ".name"));
    line("      ", "base", Point(finger.p_PoJ_P, path + ".base"));
    line("      ", "limits_deg",
         DegRange(finger.lower_rad, finger.upper_rad, path + ".limits_deg"));
    out += "      links:\n";
    for (std::size_t j = 0; j < finger.links.size(); ++j) {
      const geometry::LinkDef& link = finger.links[j];
      const std::string link_path = path + ".links[" + std::to_string(j) + "]";
      line("        - ", "length", Number(link.length, link_path + ".length"));
      line("          ", "polygon", Polygon(link.polygon, link_path + ".polygon"));
      // links[0]'s joint is the finger's joint 0: the format keeps its range on the finger.
      if (j > 0) {
        line("          ", "limits_deg",
             DegRange(link.lower_rad, link.upper_rad, link_path + ".limits_deg"));
        line("          ", "rest_deg", Degrees(link.rest_rad, link_path + ".rest_deg"));
      }
    }
  }

  out += "object:\n";
  line("  ", "polygon", Polygon(scene.object, "object.polygon"));
  for (const auto& [key, grasp] :
       {std::pair<std::string_view, const mechanics::GraspDef*>{"start", &scene.start},
        std::pair<std::string_view, const mechanics::GraspDef*>{"goal", &scene.goal}}) {
    line("", key,
         "{palm_edge: " + std::to_string(grasp->palm_edge) +
             ", x: " + Number(grasp->x, std::string(key) + ".x") + "}");
  }

  const planner::PlannerOptions& p = scene.planner;
  out += "planner:\n";
  const std::string_view method = planner::ToString(p.method);
  if (!ParsePlannerMethod(method)) FailField("planner.method", "not a planner method");
  line("  ", "method", std::string(method));
  line("  ", "spokes", std::to_string(p.spokes));
  line("  ", "contact_epsilon", Number(p.contact_epsilon, "planner.contact_epsilon"));
  line("  ", "step_deg", Degrees(p.step_rad, "planner.step_deg"));
  line("  ", "min_step_deg", Degrees(p.min_step_rad, "planner.min_step_deg"));
  line("  ", "max_nodes", std::to_string(p.max_nodes));
  line("  ", "time_limit_s", Number(p.time_limit_s, "planner.time_limit_s"));
  line("  ", "joint_speed_deg_s", Degrees(p.joint_speed_rad_s, "planner.joint_speed_deg_s"));
  return out;
}

void WriteSceneFile(const planner::Scene& scene, const std::filesystem::path& path,
                    bool overwrite) {
  if (path.empty()) throw base::InputError("cannot write scene file: empty file name");
  const std::string text = SceneYaml(scene);
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::symlink_status(path, ec);
  if (std::filesystem::is_directory(status)) {
    FailPath(path, "cannot write scene file: it is a directory");
  }
  if (!overwrite && std::filesystem::exists(status)) {
    FailPath(path, "refusing to overwrite an existing file");
  }
  base::OutputDirectory dir = base::OutputDirectory::Of(path);
  const std::string name = path.filename().string();
  const std::string tmp = dir.WriteTemporary(name, text);
  if (overwrite) {
    dir.Commit(tmp, name);
    return;
  }
  // Without overwrite, the file is published only if the name is still free (a rename would
  // replace a file created since the check above).
  if (!dir.CommitIfAbsent(tmp, name)) FailPath(path, "refusing to overwrite an existing file");
}

}  // namespace regrasp::formats
