// Tests for regrasp/formats/scene_file.h: the scene file contract of docs/formats.md §1.
//
// Error tests parse a mutated copy of kThesisScene (line numbers below are that text's) and
// check the exact "<file>:<line>:<column>: <key.path>: " prefix, then the rest by pattern.
#include "regrasp/formats/scene_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <string_view>

#include "regrasp/base/check.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::formats {
namespace {

using geometry::DegToRad;
using geometry::Vec2;

// Line numbers, for reading the error tests:
//  1 format            10 finger right      22 object
//  2 name              11   base            23   regular
//  4 gravity           12   limits_deg      24 start
//  5 hand              14   links[0].length 25 goal
//  6   palm            15   links[0].polygon 26 planner
//  7     pose          16 finger left       27 spokes ... 33 joint_speed_deg_s
//  8     polygon       21   links[0].polygon
constexpr std::string_view kThesisScene = R"(format: regrasp.scene/1
name: thesis-heptagon
description: the thesis hand regrasping a heptagon
gravity: [0, -1]
hand:
  palm:
    pose: {x: 0, y: 0, theta_deg: 0}
    polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]
  fingers:
    - name: right
      base: [35, 0]
      limits_deg: [20, 170]
      links:
        - length: 60
          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]
    - name: left
      base: [-35, 0]
      limits_deg: [10, 160]
      links:
        - length: 60
          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]
object:
  regular: {sides: 7, circumradius: 22, rotation_deg: 0}
start: {palm_edge: 1, x: 0}
goal: {palm_edge: 2, x: 0}
planner:
  spokes: 12
  contact_epsilon: 0.05
  step_deg: 1.5
  min_step_deg: 0.005
  max_nodes: 20000
  time_limit_s: 30
  joint_speed_deg_s: 10
)";

constexpr std::string_view kLinkPolygonLine =
    "          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]\n";

// `text` with occurrence `nth` (0-based) of `from` replaced by `to`.
std::string Replace(std::string text, std::string_view from, std::string_view to, int nth = 0) {
  std::size_t at = text.find(from);
  for (int i = 0; i < nth && at != std::string::npos; ++i) at = text.find(from, at + 1);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test bug: '" << from << "' not in the scene";
    return text;
  }
  text.replace(at, from.size(), to);
  return text;
}

// kThesisScene with occurrence `nth` of `from` replaced by `to`.
std::string Mutated(std::string_view from, std::string_view to, int nth = 0) {
  return Replace(std::string(kThesisScene), from, to, nth);
}

// The InputError message ParseScene gives, or a marker when it gives none or another type.
std::string ErrorOf(std::string_view yaml) {
  try {
    (void)ParseScene(yaml, "scene.yaml");
  } catch (const base::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<not an InputError> ") + e.what();
  }
  return "<no error>";
}

std::string LoadError(const std::filesystem::path& path) {
  try {
    (void)LoadSceneFile(path);
  } catch (const base::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<not an InputError> ") + e.what();
  }
  return "<no error>";
}

// `message` is one line, starts with exactly `prefix`, and the rest contains `pattern`.
::testing::AssertionResult Matches(const std::string& message, std::string_view prefix,
                                   const std::string& pattern) {
  if (message.find('\n') != std::string::npos) {
    return ::testing::AssertionFailure() << "message is not one line: " << message;
  }
  if (message.compare(0, prefix.size(), prefix) != 0) {
    return ::testing::AssertionFailure()
           << "message: " << message << "\n  does not start with: " << prefix;
  }
  if (!std::regex_search(message.substr(prefix.size()), std::regex(pattern))) {
    return ::testing::AssertionFailure()
           << "message: " << message << "\n  rest does not match /" << pattern << "/";
  }
  return ::testing::AssertionSuccess();
}

std::filesystem::path TestData(std::string_view name) {
  return std::filesystem::path(REGRASP_SOURCE_DIR) / "tests/testdata/scenes" / name;
}

// ---------------------------------------------------------------------------------------
// Happy paths

// The thesis scene: every field read as written, degrees converted to radians.
TEST(SceneFileTest, ParsesThesisScene) {
  const planner::Scene scene = ParseScene(kThesisScene, "scene.yaml");
  EXPECT_EQ(scene.name, "thesis-heptagon");
  EXPECT_EQ(scene.description, "the thesis hand regrasping a heptagon");
  EXPECT_EQ(scene.g_ext_W, (Vec2{0, -1}));
  EXPECT_EQ(scene.hand.palm.X_WP.translation(), (Vec2{0, 0}));
  EXPECT_EQ(scene.hand.palm.X_WP.angle_rad(), 0.0);
  EXPECT_EQ(scene.hand.palm.polygon, (std::vector<Vec2>{{-50, -10}, {50, -10}, {50, 0}, {-50, 0}}));
  ASSERT_EQ(scene.hand.fingers.size(), 2u);
  const geometry::FingerDef& right = scene.hand.fingers[0];
  EXPECT_EQ(right.name, "right");
  EXPECT_EQ(right.p_PoJ_P, (Vec2{35, 0}));
  EXPECT_DOUBLE_EQ(right.lower_rad, 20.0 * geometry::kPi / 180.0);
  EXPECT_DOUBLE_EQ(right.upper_rad, 170.0 * geometry::kPi / 180.0);
  ASSERT_EQ(right.links.size(), 1u);
  EXPECT_EQ(right.links[0].length, 60.0);
  EXPECT_EQ(right.links[0].polygon, (std::vector<Vec2>{{0, -3}, {60, -3}, {60, 3}, {0, 3}}));
  const geometry::FingerDef& left = scene.hand.fingers[1];
  EXPECT_EQ(left.name, "left");
  EXPECT_EQ(left.p_PoJ_P, (Vec2{-35, 0}));
  EXPECT_DOUBLE_EQ(left.lower_rad, 10.0 * geometry::kPi / 180.0);
  EXPECT_DOUBLE_EQ(left.upper_rad, 160.0 * geometry::kPi / 180.0);
  // Heptagon, circumradius 22, vertex k at k * 360/7 degrees.
  ASSERT_EQ(scene.object.size(), 7u);
  for (int k = 0; k < 7; ++k) {
    const double a = 2.0 * geometry::kPi * k / 7.0;
    EXPECT_NEAR(scene.object[k].x, 22.0 * std::cos(a), 1e-12) << "vertex " << k;
    EXPECT_NEAR(scene.object[k].y, 22.0 * std::sin(a), 1e-12) << "vertex " << k;
  }
  EXPECT_EQ(scene.object[0], (Vec2{22, 0}));
  EXPECT_EQ(scene.start.palm_edge, 1);
  EXPECT_EQ(scene.start.x, 0.0);
  EXPECT_EQ(scene.goal.palm_edge, 2);
  EXPECT_EQ(scene.goal.x, 0.0);
  EXPECT_EQ(scene.planner.spokes, 12);
  EXPECT_EQ(scene.planner.contact_epsilon, 0.05);
  EXPECT_DOUBLE_EQ(scene.planner.step_rad, 1.5 * geometry::kPi / 180.0);
  EXPECT_DOUBLE_EQ(scene.planner.min_step_rad, 0.005 * geometry::kPi / 180.0);
  EXPECT_EQ(scene.planner.max_nodes, 20000);
  EXPECT_EQ(scene.planner.time_limit_s, 30.0);
  EXPECT_DOUBLE_EQ(scene.planner.joint_speed_rad_s, 10.0 * geometry::kPi / 180.0);
}

// Optional keys left out take the documented defaults (planner::PlannerOptions, g = [0, -1],
// palm pose identity, grasp x = 0, empty description).
TEST(SceneFileTest, DefaultsWhenOptionalKeysAbsent) {
  const std::string yaml = R"(format: regrasp.scene/1
name: defaults
hand:
  palm:
    polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]
  fingers:
    - name: right
      base: [35, 0]
      limits_deg: [20, 170]
      links:
        - {length: 60, polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]}
    - name: left
      base: [-35, 0]
      limits_deg: [10, 160]
      links:
        - {length: 60, polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]}
object:
  regular: {sides: 7, circumradius: 22}
start: {palm_edge: 1}
goal: {palm_edge: 2}
)";
  const planner::Scene scene = ParseScene(yaml, "scene.yaml");
  const planner::PlannerOptions defaults;
  EXPECT_EQ(scene.planner.method, defaults.method);
  EXPECT_EQ(scene.planner.method, planner::PlannerMethod::kContact);
  EXPECT_EQ(scene.planner.spokes, defaults.spokes);
  EXPECT_EQ(scene.planner.contact_epsilon, defaults.contact_epsilon);
  EXPECT_EQ(scene.planner.step_rad, defaults.step_rad);
  EXPECT_EQ(scene.planner.min_step_rad, defaults.min_step_rad);
  EXPECT_EQ(scene.planner.max_nodes, defaults.max_nodes);
  EXPECT_EQ(scene.planner.time_limit_s, defaults.time_limit_s);
  EXPECT_EQ(scene.planner.joint_speed_rad_s, defaults.joint_speed_rad_s);
  EXPECT_EQ(scene.g_ext_W, (Vec2{0, -1}));
  EXPECT_EQ(scene.description, "");
  EXPECT_EQ(scene.hand.palm.X_WP.translation(), (Vec2{0, 0}));
  EXPECT_EQ(scene.hand.palm.X_WP.angle_rad(), 0.0);
  EXPECT_EQ(scene.start.x, 0.0);
  EXPECT_EQ(scene.goal.x, 0.0);
  EXPECT_EQ(scene.object[0], (Vec2{22, 0}));  // rotation_deg defaults to 0
}

// A planner block with only some keys keeps the defaults for the rest.
TEST(SceneFileTest, PartialPlannerBlockKeepsOtherDefaults) {
  const std::string yaml = Mutated(
      "  spokes: 12\n  contact_epsilon: 0.05\n  step_deg: 1.5\n  min_step_deg: 0.005\n"
      "  max_nodes: 20000\n  time_limit_s: 30\n  joint_speed_deg_s: 10\n",
      "  max_nodes: 1e3\n");
  const planner::Scene scene = ParseScene(yaml, "scene.yaml");
  const planner::PlannerOptions defaults;
  EXPECT_EQ(scene.planner.max_nodes, 1000);  // 1e3 is an integral number
  EXPECT_EQ(scene.planner.spokes, defaults.spokes);
  EXPECT_EQ(scene.planner.step_rad, defaults.step_rad);
  EXPECT_EQ(scene.planner.time_limit_s, defaults.time_limit_s);
}

// Non-default values everywhere: palm pose, a three-link finger with per-link limits and rest
// angle (and the [-180, 180] / 0 defaults on a link without them), an explicit object polygon,
// planner values converted to radians.
TEST(SceneFileTest, ParsesMultiLinkFingerAndExplicitValues) {
  const std::string yaml = R"(format: regrasp.scene/1
name: two-link.v2_test
description: "a three-link finger: ünïcode is fine"
gravity: [0.5, -2]
hand:
  palm:
    pose: {x: 1, y: 2, theta_deg: 30}
    polygon: [[-60, -10], [60, -10], [60, 0], [-60, 0]]
  fingers:
    - name: right
      base: [40, 0]
      limits_deg: [15, 175]
      links:
        - length: 30
          polygon: [[0, -3], [30, -3], [30, 3], [0, 3]]
        - length: 25
          polygon: [[0, -2], [25, -2], [25, 2], [0, 2]]
          limits_deg: [-90, 45]
          rest_deg: -30
        - length: 20
          polygon: [[0, -2], [20, -2], [20, 2], [0, 2]]
    - name: left
      base: [-40, 0]
      limits_deg: [5, 165]
      links:
        - length: 60
          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]
object:
  polygon: [[-10, -10], [10, -10], [10, 10], [-10, 10]]
start: {palm_edge: 0, x: 5}
goal: {palm_edge: 3}
planner:
  spokes: 8
  contact_epsilon: 0.1
  step_deg: 2
  min_step_deg: 0.01
  max_nodes: 500
  time_limit_s: 2.5
  joint_speed_deg_s: 20
)";
  const planner::Scene scene = ParseScene(yaml, "scene.yaml");
  EXPECT_EQ(scene.name, "two-link.v2_test");
  EXPECT_EQ(scene.description, "a three-link finger: ünïcode is fine");
  EXPECT_EQ(scene.g_ext_W, (Vec2{0.5, -2}));
  EXPECT_EQ(scene.hand.palm.X_WP.translation(), (Vec2{1, 2}));
  EXPECT_DOUBLE_EQ(scene.hand.palm.X_WP.angle_rad(), geometry::kPi / 6.0);
  ASSERT_EQ(scene.hand.fingers.size(), 2u);
  const geometry::FingerDef& right = scene.hand.fingers[0];
  EXPECT_DOUBLE_EQ(right.lower_rad, DegToRad(15));
  EXPECT_DOUBLE_EQ(right.upper_rad, DegToRad(175));
  ASSERT_EQ(right.links.size(), 3u);
  EXPECT_EQ(right.links[0].length, 30.0);
  EXPECT_EQ(right.links[1].length, 25.0);
  EXPECT_EQ(right.links[1].polygon, (std::vector<Vec2>{{0, -2}, {25, -2}, {25, 2}, {0, 2}}));
  EXPECT_DOUBLE_EQ(right.links[1].lower_rad, -geometry::kPi / 2.0);
  EXPECT_DOUBLE_EQ(right.links[1].upper_rad, geometry::kPi / 4.0);
  EXPECT_DOUBLE_EQ(right.links[1].rest_rad, -geometry::kPi / 6.0);
  EXPECT_DOUBLE_EQ(right.links[2].lower_rad, -geometry::kPi);
  EXPECT_DOUBLE_EQ(right.links[2].upper_rad, geometry::kPi);
  EXPECT_EQ(right.links[2].rest_rad, 0.0);
  EXPECT_EQ(scene.object, (std::vector<Vec2>{{-10, -10}, {10, -10}, {10, 10}, {-10, 10}}));
  EXPECT_EQ(scene.start.palm_edge, 0);
  EXPECT_EQ(scene.start.x, 5.0);
  EXPECT_EQ(scene.goal.palm_edge, 3);
  EXPECT_EQ(scene.planner.spokes, 8);
  EXPECT_EQ(scene.planner.contact_epsilon, 0.1);
  EXPECT_DOUBLE_EQ(scene.planner.step_rad, geometry::kPi / 90.0);
  EXPECT_DOUBLE_EQ(scene.planner.min_step_rad, 0.01 * geometry::kPi / 180.0);
  EXPECT_EQ(scene.planner.max_nodes, 500);
  EXPECT_EQ(scene.planner.time_limit_s, 2.5);
  EXPECT_DOUBLE_EQ(scene.planner.joint_speed_rad_s, geometry::kPi / 9.0);
}

// `regular`: vertex k at rotation + k * 360/sides; a square of circumradius sqrt(2) rotated
// 45 degrees is (1, 1), (-1, 1), (-1, -1), (1, -1). (A small hand, so both grasps close.)
TEST(SceneFileTest, RegularSquareVertices) {
  const std::string yaml = R"(format: regrasp.scene/1
name: unit-square
hand:
  palm:
    polygon: [[-5, -1], [5, -1], [5, 0], [-5, 0]]
  fingers:
    - name: right
      base: [2, 0]
      limits_deg: [0, 180]
      links:
        - {length: 4, polygon: [[0, -0.3], [4, -0.3], [4, 0.3], [0, 0.3]]}
    - name: left
      base: [-2, 0]
      limits_deg: [0, 180]
      links:
        - {length: 4, polygon: [[0, -0.3], [4, -0.3], [4, 0.3], [0, 0.3]]}
object:
  regular: {sides: 4, circumradius: 1.4142135623730951, rotation_deg: 45}
start: {palm_edge: 0}
goal: {palm_edge: 1}
)";
  const planner::Scene scene = ParseScene(yaml, "scene.yaml");
  ASSERT_EQ(scene.object.size(), 4u);
  const Vec2 expected[4] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(scene.object[k].x, expected[k].x, 1e-15) << "vertex " << k;
    EXPECT_NEAR(scene.object[k].y, expected[k].y, 1e-15) << "vertex " << k;
  }
}

// A regular triangle rotated 90 degrees: vertex 0 on +y, the others at 210 and 330 degrees.
TEST(SceneFileTest, RegularTriangleRotation) {
  const std::string yaml = Mutated("  regular: {sides: 7, circumradius: 22, rotation_deg: 0}",
                                   "  regular: {sides: 3, circumradius: 30, rotation_deg: 90}");
  const planner::Scene scene = ParseScene(yaml, "scene.yaml");
  ASSERT_EQ(scene.object.size(), 3u);
  EXPECT_NEAR(scene.object[0].x, 0.0, 1e-12);
  EXPECT_NEAR(scene.object[0].y, 30.0, 1e-12);
  EXPECT_NEAR(scene.object[1].x, -15.0 * std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(scene.object[1].y, -15.0, 1e-12);
  EXPECT_NEAR(scene.object[2].x, 15.0 * std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(scene.object[2].y, -15.0, 1e-12);
}

// LoadSceneFile reads a good file to the same scene ParseScene gives for its text.
TEST(SceneFileTest, LoadsGoodFile) {
  const planner::Scene scene = LoadSceneFile(TestData("thesis_heptagon.yaml"));
  EXPECT_EQ(scene.name, "thesis-heptagon");
  EXPECT_EQ(scene.hand.fingers.size(), 2u);
  EXPECT_EQ(scene.object.size(), 7u);
  const planner::Scene inline_scene = ParseScene(kThesisScene, "scene.yaml");
  EXPECT_EQ(scene.object, inline_scene.object);
  EXPECT_EQ(scene.hand.fingers[1].lower_rad, inline_scene.hand.fingers[1].lower_rad);
}

// ---------------------------------------------------------------------------------------
// File-level errors (LoadSceneFile)

// A file that does not exist: "<path>: cannot read scene file: no such file".
TEST(SceneFileTest, MissingFile) {
  const auto path = TestData("does_not_exist.yaml");
  EXPECT_TRUE(
      Matches(LoadError(path), path.string() + ": ", "^cannot read scene file: no such file"));
}

// A directory is not a scene file.
TEST(SceneFileTest, DirectoryIsNotAFile) {
  const auto path = TestData("");
  EXPECT_TRUE(
      Matches(LoadError(path), path.string() + ": ", "^cannot read scene file: .*directory"));
}

// An empty file gets its own message, without a line number.
TEST(SceneFileTest, EmptyFile) {
  const auto path = TestData("empty.yaml");
  EXPECT_TRUE(Matches(LoadError(path), path.string() + ": ", "^empty scene file"));
}

// A file of comments and blank lines is as empty as an empty one.
TEST(SceneFileTest, CommentsOnlyFile) {
  const auto path = TestData("comments_only.yaml");
  EXPECT_TRUE(Matches(LoadError(path), path.string() + ": ", "^empty scene file"));
}

// A YAML syntax error reports yaml-cpp's mark (line 2, column 15: the second ':').
TEST(SceneFileTest, NotYaml) {
  const auto path = TestData("not_yaml.yaml");
  EXPECT_TRUE(Matches(LoadError(path), path.string() + ":2:15: ", "^not valid YAML: .+"));
}

// Binary data is "not a text file", reported at the first bad byte.
TEST(SceneFileTest, BinaryGarbage) {
  const auto path = TestData("binary_garbage.bin");
  EXPECT_TRUE(Matches(LoadError(path), path.string() + ":1:1: ", "^not a text file: "));
}

// Errors inside a loaded file name the file path, line and column.
TEST(SceneFileTest, LoadedFileErrorNamesPath) {
  const auto path = TestData("unknown_key.yaml");
  EXPECT_TRUE(Matches(LoadError(path), path.string() + ":6:3: hand.fingerz: ",
                      R"(^unknown key 'fingerz' \(did you mean 'fingers'\?\))"));
}

// ---------------------------------------------------------------------------------------
// Document-level errors

// Invalid UTF-8 and control bytes in inline text: "not a text file" at their position.
TEST(SceneFileTest, NotText) {
  EXPECT_TRUE(Matches(ErrorOf("format: regrasp.scene/1\nname: a\xff\n"),
                      "scene.yaml:2:8: ", "^not a text file: invalid UTF-8 byte 0xff"));
  EXPECT_TRUE(Matches(ErrorOf(std::string("format: x\0y\n", 12)),
                      "scene.yaml:1:10: ", "^not a text file: control byte 0x00"));
}

// Empty inline text and a lone "---" are empty scenes.
TEST(SceneFileTest, EmptyText) {
  EXPECT_TRUE(Matches(ErrorOf(""), "scene.yaml: ", "^empty scene file"));
  EXPECT_TRUE(Matches(ErrorOf("---\n"), "scene.yaml: ", "^empty scene file"));
}

// An inline YAML syntax error: unclosed flow list, reported at yaml-cpp's mark.
TEST(SceneFileTest, InlineSyntaxError) {
  EXPECT_TRUE(Matches(ErrorOf("format: regrasp.scene/1\nname: [a, b\n"),
                      "scene.yaml:3:1: ", "^not valid YAML: end of sequence flow not found"));
}

// A stray ',' sends yaml-cpp 0.7's LoadAll into an endless loop (yaml-cpp issue #1040): it is
// reported as a syntax error instead, at the ','.
TEST(SceneFileTest, StrayCommaIsSyntaxError) {
  EXPECT_TRUE(Matches(ErrorOf(","), "scene.yaml:1:1: ", "^not valid YAML: unexpected ','$"));
  EXPECT_TRUE(Matches(ErrorOf("," + std::string(kThesisScene)),
                      "scene.yaml:1:1: ", "^not valid YAML: unexpected ','$"));
  EXPECT_TRUE(Matches(ErrorOf(std::string(kThesisScene) + "---\n,\n"),
                      "scene.yaml:35:1: ", "^not valid YAML: unexpected ','$"));
}

// A document that is a list or a scalar is not a regrasp scene.
TEST(SceneFileTest, DocumentNotAMapping) {
  EXPECT_TRUE(Matches(ErrorOf("- 1\n- 2\n"), "scene.yaml:1:1: ",
                      "^not a regrasp scene: the YAML document is a list of 2 items, expected a "
                      "mapping"));
  EXPECT_TRUE(Matches(ErrorOf("hello\n"),
                      "scene.yaml:1:1: ", "^not a regrasp scene: the YAML document is 'hello'"));
}

// A mapping without `format` is some other YAML file, not a regrasp scene.
TEST(SceneFileTest, MissingFormat) {
  EXPECT_TRUE(Matches(ErrorOf("services:\n  web: {image: nginx}\n"), "scene.yaml:1:1: format: ",
                      "^not a regrasp scene: missing required key 'format'"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("format: regrasp.scene/1\n", "")),
                      "scene.yaml:1:1: format: ", "^not a regrasp scene"));
}

// Another format is not a regrasp scene; another version of this one is unsupported.
TEST(SceneFileTest, WrongFormat) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("regrasp.scene/1", "regrasp.plan/1")),
                      "scene.yaml:1:9: format: ",
                      "^not a regrasp scene: expected 'regrasp.scene/1', got 'regrasp.plan/1'"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("regrasp.scene/1", "regrasp.scene/2")),
                      "scene.yaml:1:9: format: ",
                      "^unsupported scene format version: expected 'regrasp.scene/1', got "
                      "'regrasp.scene/2'"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("format: regrasp.scene/1", "format: [1]")),
                      "scene.yaml:1:9: format: ", "^not a regrasp scene: .*got a list of 1 item"));
}

// Two YAML documents in one file are an error at the second one's "---".
TEST(SceneFileTest, MultipleDocuments) {
  EXPECT_TRUE(Matches(ErrorOf(std::string(kThesisScene) + "---\nname: again\n"),
                      "scene.yaml:34:1: ", "^a scene file holds one YAML document, found 2"));
}

// ---------------------------------------------------------------------------------------
// Keys: unknown, duplicate, missing

// An unknown key close to a known one gets a suggestion (edit distance <= 2).
TEST(SceneFileTest, UnknownKeySuggestsCloseKey) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("  contact_epsilon: 0.05", "  contact_epsilom: 0.05")),
                      "scene.yaml:28:3: planner.contact_epsilom: ",
                      R"(^unknown key 'contact_epsilom' \(did you mean 'contact_epsilon'\?\)$)"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("      limits_deg: [20, 170]", "      limit_deg: [20, 170]")),
              "scene.yaml:12:7: hand.fingers[0].limit_deg: ", R"(did you mean 'limits_deg'\?)"));
  // A typo in a required top-level key is reported as the typo, not as the missing key.
  EXPECT_TRUE(Matches(ErrorOf(Mutated("object:", "objct:")), "scene.yaml:22:1: objct: ",
                      R"(^unknown key 'objct' \(did you mean 'object'\?\))"));
}

// An unknown key with nothing close lists the keys allowed there.
TEST(SceneFileTest, UnknownKeyListsKnownKeys) {
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("goal: {palm_edge: 2, x: 0}\n", "goal: {palm_edge: 2, x: 0}\ncolour: red\n")),
      "scene.yaml:26:1: colour: ",
      R"(^unknown key 'colour' \(expected one of: format, name, description, )"
      R"(gravity, hand, object, start, goal, planner\)$)"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("start: {palm_edge: 1, x: 0}", "start: {palm_edge: 1, y: 0}")),
      "scene.yaml:24:23: start.y: ", R"(^unknown key 'y' \(expected one of: palm_edge, x\))"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("{sides: 7,", "{sides: 7, colour: 3,")),
                      "scene.yaml:23:23: object.regular.colour: ", "^unknown key 'colour'"));
}

// A key given twice in one mapping (yaml-cpp keeps both) is an error at the second one.
TEST(SceneFileTest, DuplicateKeys) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("  spokes: 12\n", "  spokes: 12\n  spokes: 13\n")),
                      "scene.yaml:28:3: planner.spokes: ",
                      R"(^duplicate key 'spokes' \(first given at line 27, column 3\))"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("start: {palm_edge: 1, x: 0}", "start: {palm_edge: 1, x: 0, x: 1}")),
              "scene.yaml:24:29: start.x: ", "^duplicate key 'x'"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("name: thesis-heptagon\n", "name: thesis-heptagon\nname: b\n")),
              "scene.yaml:3:1: name: ", "^duplicate key 'name' \\(first given at line 2"));
}

// A missing required key is reported at its parent mapping's mark with its full path.
TEST(SceneFileTest, MissingRequiredKeys) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("start: {palm_edge: 1, x: 0}\n", "")),
                      "scene.yaml:1:1: start: ", "^missing required key 'start'$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("      base: [-35, 0]\n", "")),
                      "scene.yaml:16:7: hand.fingers[1].base: ", "^missing required key 'base'$"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated(kLinkPolygonLine, "", 1)),
      "scene.yaml:20:11: hand.fingers[1].links[0].polygon: ", "^missing required key 'polygon'$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("start: {palm_edge: 1, x: 0}", "start: {x: 0}")),
                      "scene.yaml:24:8: start.palm_edge: ", "^missing required key 'palm_edge'$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("name: thesis-heptagon\n", "")),
                      "scene.yaml:1:1: name: ", "^missing required key 'name'$"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("{sides: 7, ", "{")),
              "scene.yaml:23:12: object.regular.sides: ", "^missing required key 'sides'$"));
}

// A mapping-valued key given something else, and a non-scalar key.
TEST(SceneFileTest, WrongContainerTypes) {
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("    pose: {x: 0, y: 0, theta_deg: 0}", "    pose: [0, 0, 0]")),
              "scene.yaml:7:11: hand.palm.pose: ",
              R"(^expected a mapping \(key: value pairs\), got a list of 3 items)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("start: {palm_edge: 1, x: 0}", "start: 1")),
                      "scene.yaml:24:8: start: ", "^expected a mapping .*got '1'"));
  std::string yaml(kThesisScene);
  const std::size_t begin = yaml.find("  fingers:\n");
  yaml.replace(begin, yaml.find("object:") - begin, "  fingers: {right: 1}\n");
  EXPECT_TRUE(Matches(ErrorOf(yaml), "scene.yaml:9:12: hand.fingers: ",
                      "^expected a list of fingers, got a mapping$"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("start: {palm_edge: 1, x: 0}", "start: {[1]: 2, palm_edge: 1}")),
              "scene.yaml:24:9: start: ", "^keys must be plain words, got a list"));
}

// ---------------------------------------------------------------------------------------
// Numbers

// A number given as a word, a list, a quoted string, a boolean or nothing is a wrong type.
TEST(SceneFileTest, NumberWrongType) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("  spokes: 12", "  spokes: abc")),
                      "scene.yaml:27:11: planner.spokes: ", "^expected a number, got 'abc'$"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("  step_deg: 1.5", "  step_deg: [1.5]")),
              "scene.yaml:29:13: planner.step_deg: ", "^expected a number, got a list of 1 item$"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("goal: {palm_edge: 2, x: 0}", "goal: {palm_edge: 2, x: \"5\"}")),
              "scene.yaml:25:25: goal.x: ", R"(^expected a number, got the quoted string "5")"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("  time_limit_s: 30", "  time_limit_s: true")),
              "scene.yaml:32:17: planner.time_limit_s: ", "^expected a number, got 'true'"));
  // An empty value is reported at its key.
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("  step_deg: 1.5", "  step_deg:")),
              "scene.yaml:29:3: planner.step_deg: ", "^expected a number, got an empty value$"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("      base: [35, 0]", "      base: [35, 1x]")),
              "scene.yaml:11:18: hand.fingers[0].base[1]: ", "^expected a number, got '1x'"));
}

// .nan and .inf are rejected wherever a number is read.
TEST(SceneFileTest, NonFiniteNumbers) {
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("  contact_epsilon: 0.05", "  contact_epsilon: .nan")),
      "scene.yaml:28:20: planner.contact_epsilon: ", "^must be a finite number, got .nan$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("gravity: [0, -1]", "gravity: [0, -.inf]")),
                      "scene.yaml:4:14: gravity[1]: ", "^must be a finite number, got -.inf$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("    pose: {x: 0,", "    pose: {x: .Inf,")),
                      "scene.yaml:7:15: hand.palm.pose.x: ", "^must be a finite number"));
}

// |value| > 1e6 is absurdly large (and so is a number that overflows a double).
TEST(SceneFileTest, AbsurdlyLargeNumbers) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("      base: [35, 0]", "      base: [35e7, 0]")),
                      "scene.yaml:11:14: hand.fingers[0].base[0]: ",
                      R"(^absurdly large number \(\|value\| must be <= 1e6\), got 35e7$)"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("goal: {palm_edge: 2, x: 0}", "goal: {palm_edge: 2, x: -1e999}")),
              "scene.yaml:25:25: goal.x: ", "^absurdly large number"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("circumradius: 22", "circumradius: 2000000")),
      "scene.yaml:23:37: object.regular.circumradius: ", "^absurdly large number.*got 2000000$"));
}

// Integer keys reject fractions.
TEST(SceneFileTest, IntegersMustBeIntegral) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("  spokes: 12", "  spokes: 1.5")),
                      "scene.yaml:27:11: planner.spokes: ", "^must be an integer, got 1.5$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("{palm_edge: 1,", "{palm_edge: 1.5,")),
                      "scene.yaml:24:20: start.palm_edge: ", "^must be an integer .*got 1.5$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("sides: 7", "sides: 7.5")),
                      "scene.yaml:23:20: object.regular.sides: ", "^must be an integer, got 7.5$"));
}

// Every planner key's range, with the offending value in the message.
TEST(SceneFileTest, PlannerRanges) {
  struct Case {
    std::string_view from, to, prefix, pattern;
  };
  const Case cases[] = {
      {"  spokes: 12", "  spokes: 0",
       "scene.yaml:27:11: planner.spokes: ", R"(^must be an integer in \[1, 360\], got 0$)"},
      {"  spokes: 12", "  spokes: 361",
       "scene.yaml:27:11: planner.spokes: ", R"(^must be an integer in \[1, 360\], got 361$)"},
      {"  contact_epsilon: 0.05", "  contact_epsilon: -3",
       "scene.yaml:28:20: planner.contact_epsilon: ", "^must be > 0, got -3$"},
      {"  contact_epsilon: 0.05", "  contact_epsilon: 0",
       "scene.yaml:28:20: planner.contact_epsilon: ", "^must be > 0, got 0$"},
      {"  contact_epsilon: 0.05", "  contact_epsilon: 10.5",
       "scene.yaml:28:20: planner.contact_epsilon: ", "^must be <= 10, got 10.5$"},
      {"  step_deg: 1.5", "  step_deg: 46",
       "scene.yaml:29:13: planner.step_deg: ", "^must be <= 45, got 46$"},
      {"  step_deg: 1.5", "  step_deg: -1",
       "scene.yaml:29:13: planner.step_deg: ", "^must be > 0, got -1$"},
      {"  min_step_deg: 0.005", "  min_step_deg: 0",
       "scene.yaml:30:17: planner.min_step_deg: ", "^must be > 0, got 0$"},
      // Finer than a finger can be placed (a placement check failed as an internal error).
      {"  contact_epsilon: 0.05", "  contact_epsilon: 4.9e-324",
       "scene.yaml:28:20: planner.contact_epsilon: ",
       R"(^must be >= \S+ \(1e-8 of the scene's size, the object's radius plus a finger's reach\), got 4\.9e-324$)"},
      // Positive but 0 once converted to radians (a zero minimum step was accepted).
      {"  min_step_deg: 0.005", "  min_step_deg: 4.9e-324",
       "scene.yaml:30:17: planner.min_step_deg: ",
       R"(^must be > 0, got 4\.9e-324 \(0 in radians\)$)"},
      {"  step_deg: 1.5", "  step_deg: 1e-323",
       "scene.yaml:29:13: planner.step_deg: ", R"(^must be > 0, got 1e-323 \(0 in radians\)$)"},
      {"  joint_speed_deg_s: 10", "  joint_speed_deg_s: 5e-324",
       "scene.yaml:33:22: planner.joint_speed_deg_s: ",
       R"(^must be > 0, got 5e-324 \(0 in radians\)$)"},
      {"  max_nodes: 20000", "  max_nodes: 0", "scene.yaml:31:14: planner.max_nodes: ",
       R"(^must be an integer in \[1, 10000000\], got 0$)"},
      {"  max_nodes: 20000", "  max_nodes: 10000001", "scene.yaml:31:14: planner.max_nodes: ",
       R"(^must be an integer in \[1, 10000000\], got 10000001$)"},
      {"  time_limit_s: 30", "  time_limit_s: 0",
       "scene.yaml:32:17: planner.time_limit_s: ", "^must be > 0, got 0$"},
      {"  time_limit_s: 30", "  time_limit_s: 1000001",
       "scene.yaml:32:17: planner.time_limit_s: ", "^absurdly large number"},
      {"  spokes: 12", "  spokes: 1e300",
       "scene.yaml:27:11: planner.spokes: ", R"(^must be an integer in \[1, 360\], got 1e300$)"},
      {"  joint_speed_deg_s: 10", "  joint_speed_deg_s: -10",
       "scene.yaml:33:22: planner.joint_speed_deg_s: ", "^must be > 0, got -10$"},
  };
  for (const Case& c : cases) {
    EXPECT_TRUE(Matches(ErrorOf(Mutated(c.from, c.to)), c.prefix, std::string(c.pattern)))
        << "case: " << c.to;
  }
  // max_nodes may exceed 1e6 (the coordinate limit): its own range is up to 1e7.
  EXPECT_EQ(
      ParseScene(Mutated("  max_nodes: 20000", "  max_nodes: 10000000"), "s").planner.max_nodes,
      10000000);
}

// planner.method: both words, read as written; without the key the scene has the default, the
// contact method.
TEST(SceneFileTest, PlannerMethod) {
  EXPECT_EQ(ParseScene(kThesisScene, "s").planner.method, planner::PlannerMethod::kContact);
  EXPECT_EQ(ParseScene(Mutated("planner:\n", "planner:\n  method: thesis\n"), "s").planner.method,
            planner::PlannerMethod::kThesis);
  EXPECT_EQ(ParseScene(Mutated("planner:\n", "planner:\n  method: contact\n"), "s").planner.method,
            planner::PlannerMethod::kContact);
  // The words are planner::ToString's, and ParsePlannerMethod is its inverse.
  for (const planner::PlannerMethod method :
       {planner::PlannerMethod::kThesis, planner::PlannerMethod::kContact}) {
    EXPECT_EQ(ParsePlannerMethod(planner::ToString(method)), method);
  }
  EXPECT_EQ(ParsePlannerMethod("Thesis"), std::nullopt);
  EXPECT_EQ(ParsePlannerMethod(""), std::nullopt);
  EXPECT_EQ(ParsePlannerMethod("default "), std::nullopt);
}

// An unknown planner.method names the file, line:column, the key and the value (with a
// suggestion when one is close, else the list); a non-word is a wrong type.
TEST(SceneFileTest, PlannerMethodErrors) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("planner:\n", "planner:\n  method: thesys\n")),
                      "scene.yaml:27:11: planner.method: ",
                      R"(^unknown value 'thesys' \(did you mean 'thesis'\?\)$)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("planner:\n", "planner:\n  method: rrt-connect\n")),
                      "scene.yaml:27:11: planner.method: ",
                      R"(^unknown value 'rrt-connect' \(expected one of: thesis, contact\)$)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("planner:\n", "planner:\n  method: [thesis]\n")),
                      "scene.yaml:27:11: planner.method: ", "^expected a word, got a list"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("planner:\n", "planner:\n  method:\n")),
                      "scene.yaml:", "planner.method: expected a word, got an empty value$"));
}

// min_step_deg above step_deg is a reversed range, also against step_deg's default.
TEST(SceneFileTest, ReversedStepRange) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("  min_step_deg: 0.005", "  min_step_deg: 2")),
                      "scene.yaml:30:17: planner.min_step_deg: ",
                      "^reversed range: min_step_deg 2 must be <= step_deg 1.5$"));
  // With only step_deg given, below the default min_step_deg 0.005: reported at step_deg.
  EXPECT_TRUE(
      Matches(ErrorOf(Replace(Mutated("  min_step_deg: 0.005\n", ""), "  step_deg: 1.5",
                              "  step_deg: 0.001")),
              "scene.yaml:29:13: planner.step_deg: ",
              "^reversed range: min_step_deg the default 0.005 must be <= step_deg 0.001$"));
  // Equal is allowed, also against the default.
  EXPECT_NO_THROW((void)ParseScene(
      Replace(Mutated("  min_step_deg: 0.005\n", ""), "  step_deg: 1.5", "  step_deg: 0.005"),
      "s"));
  EXPECT_NO_THROW((void)ParseScene(Mutated("  min_step_deg: 0.005", "  min_step_deg: 1.5"), "s"));
}

// Finger joint limits: a reversed range and a limit outside [-360, 360] degrees.
TEST(SceneFileTest, FingerLimits) {
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("      limits_deg: [20, 170]", "      limits_deg: [170, 20]")),
              "scene.yaml:12:19: hand.fingers[0].limits_deg: ",
              "^reversed range: lower limit 170 must be < upper limit 20$"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("      limits_deg: [10, 160]", "      limits_deg: [10, 10]")),
                      "scene.yaml:18:19: hand.fingers[1].limits_deg: ", "^reversed range"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("      limits_deg: [20, 170]", "      limits_deg: [20, 400]")),
              "scene.yaml:12:24: hand.fingers[0].limits_deg[1]: ",
              R"(^joint limit must be in \[-360, 360\] degrees, got 400$)"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("      limits_deg: [20, 170]", "      limits_deg: [20]")),
      "scene.yaml:12:19: hand.fingers[0].limits_deg: ",
      R"(^expected \[lower, upper\] in degrees \(a list of 2 numbers\), got a list of 1 item$)"));
}

// Link limits_deg / rest_deg: not on links[0]; on later links, rest must lie in the limits.
TEST(SceneFileTest, LinkLimitsAndRest) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("        - length: 60\n",
                                      "        - length: 60\n          limits_deg: [-10, 10]\n")),
                      "scene.yaml:15:11: hand.fingers[0].links[0].limits_deg: ",
                      "^not allowed on links\\[0\\]: joint 0 uses the finger's limits_deg"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("        - length: 60\n",
                                      "        - length: 60\n          rest_deg: 0\n", 1)),
                      "scene.yaml:21:11: hand.fingers[1].links[0].rest_deg: ",
                      "joint 0 uses the finger's limits_deg"));
  const std::string second_link = std::string(kLinkPolygonLine) +
                                  "        - length: 30\n"
                                  "          polygon: [[0, -3], [30, -3], [30, 3], [0, 3]]\n";
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated(kLinkPolygonLine, second_link + "          limits_deg: [-90, 90]\n"
                                                              "          rest_deg: 100\n")),
              "scene.yaml:19:21: hand.fingers[0].links[1].rest_deg: ",
              R"(^must lie within the joint's limits_deg \[-90, 90\], got 100$)"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated(kLinkPolygonLine, second_link + "          rest_deg: -181\n")),
              "scene.yaml:18:21: hand.fingers[0].links[1].rest_deg: ",
              R"(^must lie within the joint's limits_deg the default \[-180, 180\], got -181$)"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated(kLinkPolygonLine, second_link + "          limits_deg: [30, -30]\n")),
              "scene.yaml:18:23: hand.fingers[0].links[1].limits_deg: ",
              "^reversed range: lower limit 30 must be < upper limit -30$"));
  // Limits that exclude the default rest angle 0 need an explicit rest_deg.
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated(kLinkPolygonLine, second_link + "          limits_deg: [10, 90]\n")),
              "scene.yaml:18:11: hand.fingers[0].links[1].rest_deg: ",
              R"(^the default rest_deg 0 lies outside limits_deg \[10, 90\])"));
}

// A link length must be > 0.
TEST(SceneFileTest, LinkLengthPositive) {
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("        - length: 60", "        - length: 0")),
              "scene.yaml:14:19: hand.fingers[0].links[0].length: ", "^must be > 0, got 0$"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("        - length: 60", "        - length: -60", 1)),
              "scene.yaml:20:19: hand.fingers[1].links[0].length: ", "^must be > 0, got -60$"));
}

// Empty finger and link lists.
TEST(SceneFileTest, EmptyLists) {
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("      links:\n        - length: 60\n" + std::string(kLinkPolygonLine),
                      "      links: []\n", 1)),
      "scene.yaml:19:14: hand.fingers[1].links: ",
      "^a finger needs at least one link, got an empty list$"));
  const std::size_t begin = kThesisScene.find("  fingers:\n");
  const std::size_t end = kThesisScene.find("object:");
  std::string yaml(kThesisScene);
  yaml.replace(begin, end - begin, "  fingers: []\n");
  EXPECT_TRUE(Matches(ErrorOf(yaml), "scene.yaml:9:12: hand.fingers: ",
                      "^a hand needs at least one finger, got an empty list$"));
}

// Gravity: a pair of finite numbers, not both zero.
TEST(SceneFileTest, Gravity) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("gravity: [0, -1]", "gravity: [0, 0]")),
                      "scene.yaml:4:10: gravity: ", R"(^must not be zero, got \[0, 0\]$)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("gravity: [0, -1]", "gravity: [0, -1, 0]")),
                      "scene.yaml:4:10: gravity: ",
                      R"(^expected \[gx, gy\] \(a list of 2 numbers\), got a list of 3 items$)"));
  EXPECT_EQ(ParseScene(Mutated("gravity: [0, -1]", "gravity: [1e-3, 0]"), "s").g_ext_W,
            (Vec2{1e-3, 0}));
}

// ---------------------------------------------------------------------------------------
// Names

// `name` must be a plain file name: [A-Za-z0-9._-]+, not "." or "..", at most 100 characters.
TEST(SceneFileTest, SceneName) {
  const std::string_view bad[] = {"a/b", ".", "..", "\"\"", "\"with space\"", "ünï"};
  for (std::string_view name : bad) {
    EXPECT_TRUE(Matches(ErrorOf(Mutated("name: thesis-heptagon", "name: " + std::string(name))),
                        "scene.yaml:2:7: name: ", "^not a plain name: '"))
        << name;
  }
  EXPECT_TRUE(Matches(ErrorOf(Mutated("name: thesis-heptagon", "name: " + std::string(101, 'a'))),
                      "scene.yaml:2:7: name: ", "^not a plain name"));
  EXPECT_EQ(
      ParseScene(Mutated("name: thesis-heptagon", "name: " + std::string(100, 'a')), "s").name,
      std::string(100, 'a'));
  EXPECT_EQ(ParseScene(Mutated("name: thesis-heptagon", "name: 123"), "s").name, "123");
  EXPECT_TRUE(Matches(ErrorOf(Mutated("name: thesis-heptagon", "name: [a]")),
                      "scene.yaml:2:7: name: ", "^expected a string, got a list of 1 item$"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("description: the thesis hand regrasping a heptagon", "description: {a: 1}")),
      "scene.yaml:3:14: description: ", "^expected a string, got a mapping$"));
}

// Finger names: plain names, unique among the fingers.
TEST(SceneFileTest, FingerNames) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("    - name: left", "    - name: right")),
                      "scene.yaml:16:13: hand.fingers[1].name: ",
                      R"(^duplicate finger name 'right' \(also hand.fingers\[0\].name\)$)"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("    - name: left", "    - name: left hand")),
              "scene.yaml:16:13: hand.fingers[1].name: ", "^not a plain name: 'left hand'"));
}

// ---------------------------------------------------------------------------------------
// Indices and object shape

// palm_edge must be an object edge index: 0 <= palm_edge < vertex count.
TEST(SceneFileTest, PalmEdgeOutOfRange) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("start: {palm_edge: 1,", "start: {palm_edge: 7,")),
                      "scene.yaml:24:20: start.palm_edge: ",
                      R"(^index out of range: the object has 7 edges \(0..6\), got 7$)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("goal: {palm_edge: 2,", "goal: {palm_edge: -1,")),
                      "scene.yaml:25:19: goal.palm_edge: ", "^index out of range: .*got -1$"));
}

// `object` needs exactly one of `polygon` and `regular`.
TEST(SceneFileTest, ObjectShapeChoice) {
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("  regular: {sides: 7, circumradius: 22, rotation_deg: 0}",
                      "  regular: {sides: 7, circumradius: 22}\n"
                      "  polygon: [[0, 0], [1, 0], [0, 1]]")),
      "scene.yaml:23:3: object: ", "^give exactly one of 'polygon' or 'regular', not both$"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated("object:\n  regular: {sides: 7, circumradius: 22, rotation_deg: 0}",
                              "object: {}")),
              "scene.yaml:22:9: object: ",
              "^missing the object's shape: give exactly one of 'polygon' or 'regular'$"));
}

// `regular`: sides in 3..256, circumradius > 0.
TEST(SceneFileTest, RegularPolygonRanges) {
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("sides: 7", "sides: 2")),
      "scene.yaml:23:20: object.regular.sides: ", R"(^must be an integer in \[3, 256\], got 2$)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("sides: 7", "sides: 257")),
                      "scene.yaml:23:20: object.regular.sides: ",
                      R"(^must be an integer in \[3, 256\], got 257$)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("circumradius: 22", "circumradius: -1")),
                      "scene.yaml:23:37: object.regular.circumradius: ", "^must be > 0, got -1$"));
}

// ---------------------------------------------------------------------------------------
// Polygons (geometry::FindPolygonProblem, with the key path)

// A vertex must be a list of exactly two numbers.
TEST(SceneFileTest, VertexShape) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("[[-50, -10], [50, -10],", "[[-50, -10], [50, -10, 1],")),
                      "scene.yaml:8:27: hand.palm.polygon[1]: ",
                      R"(^expected \[x, y\] \(a list of 2 numbers\), got a list of 3 items$)"));
  EXPECT_TRUE(Matches(ErrorOf(Mutated("[[-50, -10], [50, -10],", "[[-50, -10], 5,")),
                      "scene.yaml:8:27: hand.palm.polygon[1]: ",
                      R"(^expected \[x, y\] \(a list of 2 numbers\), got '5'$)"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated("polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]", "polygon: {a: 1}")),
      "scene.yaml:8:14: hand.palm.polygon: ",
      "^expected a list of \\[x, y\\] vertices, got a mapping$"));
}

// Too few, repeated, collinear, clockwise, non-convex and self-crossing polygons.
TEST(SceneFileTest, BadPolygons) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]",
                                      "polygon: [[-50, -10], [50, -10]]")),
                      "scene.yaml:8:14: hand.palm.polygon: ", "^invalid polygon: .*3 vertices"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated(kLinkPolygonLine,
                      "          polygon: [[0, -3], [60, -3], [60, 3], [60, 3]]\n", 1)),
      "scene.yaml:21:20: hand.fingers[1].links[0].polygon: ", "^invalid polygon: .*same point"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated(kLinkPolygonLine,
                      "          polygon: [[0, -3], [30, -3], [60, -3], [60, 3], [0, 3]]\n")),
      "scene.yaml:15:20: hand.fingers[0].links[0].polygon: ", "^invalid polygon: .*collinear"));
  const std::string object_line = "  regular: {sides: 7, circumradius: 22, rotation_deg: 0}";
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated(object_line, "  polygon: [[-10, -10], [-10, 10], [10, 10], [10, -10]]")),
      "scene.yaml:23:12: object.polygon: ", "^invalid polygon: .*clockwise"));
  EXPECT_TRUE(
      Matches(ErrorOf(Mutated(object_line,
                              "  polygon: [[-10, -10], [10, -10], [0, -5], [10, 10], [-10, 10]]")),
              "scene.yaml:23:12: object.polygon: ", "^invalid polygon: .*convex"));
  EXPECT_TRUE(Matches(
      ErrorOf(Mutated(object_line, "  polygon: [[-10, -10], [10, 10], [10, -10], [-10, 10]]")),
      "scene.yaml:23:12: object.polygon: ", "^invalid polygon: .*(cross|simple)"));
}

// ---------------------------------------------------------------------------------------
// Semantic checks: both grasps must be placeable (mechanics::PlaceGrasp).

// A finger too short to reach the object fails the start grasp at the `start` key.
TEST(SceneFileTest, FingerCannotReach) {
  const std::string yaml =
      Mutated("        - length: 60\n" + std::string(kLinkPolygonLine),
              "        - length: 5\n          polygon: [[0, -3], [5, -3], [5, 3], [0, 3]]\n");
  EXPECT_TRUE(Matches(ErrorOf(yaml), "scene.yaml:24:1: start: ", "^finger 'right' .*reach"));
}

// An object edge that does not fit on the palm's top face fails the goal grasp at `goal`.
TEST(SceneFileTest, GoalEdgeOffPalm) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("goal: {palm_edge: 2, x: 0}", "goal: {palm_edge: 2, x: 48}")),
                      "scene.yaml:25:1: goal: ", "palm"));
}

// A palm without a top face (an edge with outward normal +y) cannot hold a grasp.
TEST(SceneFileTest, PalmWithoutTopFace) {
  EXPECT_TRUE(Matches(ErrorOf(Mutated("polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]",
                                      "polygon: [[-50, -10], [50, -10], [0, 0]]")),
                      "scene.yaml:24:1: start: ", "top face"));
}

// Whatever goes wrong, ParseScene throws only InputError with one line (a few hostile inputs).
TEST(SceneFileTest, OnlyInputErrorEscapes) {
  const std::string inputs[] = {
      "{",
      "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[",
      std::string(3000, '['),
      "format: regrasp.scene/1\n*undefined_alias\n",
      "format: regrasp.scene/1\n&a [*a]\n",
      "format: regrasp.scene/1\nname: !!binary abc\n",
      "format: regrasp.scene/1\n? - a\n  - b\n: 1\n",
      "\t\tformat: regrasp.scene/1",
      Mutated("hand:", "hand: &h\n  palm: *h\nx:"),
  };
  for (const std::string& input : inputs) {
    const std::string message = ErrorOf(input);
    EXPECT_EQ(message.rfind("scene.yaml", 0), 0u)
        << "input: " << input.substr(0, 40) << "\n  message: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace regrasp::formats
