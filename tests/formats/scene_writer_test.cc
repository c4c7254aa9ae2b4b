// Tests for regrasp/formats/scene_writer.h: SceneYaml is the exact inverse of formats::ParseScene
// (field by field, bit for bit) and idempotent; WriteSceneFile refuses to overwrite and writes
// atomically.
#include "regrasp/formats/scene_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/random.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/planner/random_scene.h"

namespace regrasp::formats {
namespace {

using geometry::DegToRad;
using geometry::Vec2;

// The bits of a double, so that equality below means the identical double (and tells -0 from 0).
std::uint64_t Bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

#define EXPECT_SAME_DOUBLE(a, b) \
  EXPECT_EQ(Bits(a), Bits(b)) << #a " = " << (a) << ", " #b " = " << (b)

void ExpectSamePolygon(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_SAME_DOUBLE(a[i].x, b[i].x);
    EXPECT_SAME_DOUBLE(a[i].y, b[i].y);
  }
}

// Every field of two scenes is the identical value, except links[0]'s own limits and rest angle,
// which the format does not hold (checked separately where it matters).
void ExpectSameScene(const planner::Scene& a, const planner::Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_SAME_DOUBLE(a.g_ext_W.x, b.g_ext_W.x);
  EXPECT_SAME_DOUBLE(a.g_ext_W.y, b.g_ext_W.y);
  const geometry::Pose2& pa = a.hand.palm.X_WP;
  const geometry::Pose2& pb = b.hand.palm.X_WP;
  EXPECT_SAME_DOUBLE(pa.translation().x, pb.translation().x);
  EXPECT_SAME_DOUBLE(pa.translation().y, pb.translation().y);
  EXPECT_SAME_DOUBLE(pa.angle_rad(), pb.angle_rad());
  EXPECT_SAME_DOUBLE(pa.rotation().cos(), pb.rotation().cos());
  EXPECT_SAME_DOUBLE(pa.rotation().sin(), pb.rotation().sin());
  ExpectSamePolygon(a.hand.palm.polygon, b.hand.palm.polygon);
  ASSERT_EQ(a.hand.fingers.size(), b.hand.fingers.size());
  for (std::size_t f = 0; f < a.hand.fingers.size(); ++f) {
    const geometry::FingerDef& fa = a.hand.fingers[f];
    const geometry::FingerDef& fb = b.hand.fingers[f];
    EXPECT_EQ(fa.name, fb.name);
    EXPECT_SAME_DOUBLE(fa.p_PoJ_P.x, fb.p_PoJ_P.x);
    EXPECT_SAME_DOUBLE(fa.p_PoJ_P.y, fb.p_PoJ_P.y);
    EXPECT_SAME_DOUBLE(fa.lower_rad, fb.lower_rad);
    EXPECT_SAME_DOUBLE(fa.upper_rad, fb.upper_rad);
    ASSERT_EQ(fa.links.size(), fb.links.size());
    for (std::size_t j = 0; j < fa.links.size(); ++j) {
      EXPECT_SAME_DOUBLE(fa.links[j].length, fb.links[j].length);
      ExpectSamePolygon(fa.links[j].polygon, fb.links[j].polygon);
      if (j > 0) {
        EXPECT_SAME_DOUBLE(fa.links[j].lower_rad, fb.links[j].lower_rad);
        EXPECT_SAME_DOUBLE(fa.links[j].upper_rad, fb.links[j].upper_rad);
        EXPECT_SAME_DOUBLE(fa.links[j].rest_rad, fb.links[j].rest_rad);
      }
    }
  }
  ExpectSamePolygon(a.object, b.object);
  EXPECT_EQ(a.start.palm_edge, b.start.palm_edge);
  EXPECT_SAME_DOUBLE(a.start.x, b.start.x);
  EXPECT_EQ(a.goal.palm_edge, b.goal.palm_edge);
  EXPECT_SAME_DOUBLE(a.goal.x, b.goal.x);
  EXPECT_EQ(a.planner.method, b.planner.method);
  EXPECT_EQ(a.planner.spokes, b.planner.spokes);
  EXPECT_SAME_DOUBLE(a.planner.contact_epsilon, b.planner.contact_epsilon);
  EXPECT_SAME_DOUBLE(a.planner.step_rad, b.planner.step_rad);
  EXPECT_SAME_DOUBLE(a.planner.min_step_rad, b.planner.min_step_rad);
  EXPECT_EQ(a.planner.max_nodes, b.planner.max_nodes);
  EXPECT_SAME_DOUBLE(a.planner.time_limit_s, b.planner.time_limit_s);
  EXPECT_SAME_DOUBLE(a.planner.joint_speed_rad_s, b.planner.joint_speed_rad_s);
}

// Writes, reads back, compares, and writes the read-back scene again.
void ExpectRoundTrip(const planner::Scene& scene) {
  const std::string text = SceneYaml(scene);
  const planner::Scene back = ParseScene(text, "written.yaml");
  ExpectSameScene(scene, back);
  EXPECT_EQ(SceneYaml(back), text);
}

std::filesystem::path ScenesDir() { return std::filesystem::path(REGRASP_SOURCE_DIR) / "scenes"; }

std::vector<std::filesystem::path> ShippedScenes() {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(ScenesDir())) {
    const std::string name = entry.path().filename().string();
    // reach-* files are reaching experiments (reach.md), another format.
    if (entry.path().extension() == ".yaml" && name.rfind("reach-", 0) != 0) {
      paths.push_back(entry.path());
    }
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

std::string ErrorOf(const planner::Scene& scene) {
  try {
    (void)SceneYaml(scene);
  } catch (const base::InputError& e) {
    return e.what();
  }
  return "<no error>";
}

// A scratch directory of its own per test, removed afterwards.
class SceneFileDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("regrasp_scene_writer_" + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  static std::string Read(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir_)) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  std::filesystem::path dir_;
};

// ---------------------------------------------------------------------------------------
// Round trips

// Every shipped scene reads back from its written text equal field by field, and the text is a
// fixed point (writing the read-back scene gives the same bytes).
TEST(SceneWriterTest, ShippedScenesRoundTrip) {
  const std::vector<std::filesystem::path> paths = ShippedScenes();
  // heptagon, triangle, square, pentagon, irregular, dodecagon, two-link
  ASSERT_GE(paths.size(), 7u);
  for (const auto& path : paths) {
    SCOPED_TRACE(path.string());
    ExpectRoundTrip(LoadSceneFile(path));
  }
}

// The thesis scene written out is exactly this text (hand-written from docs/formats.md §1): the
// layout, the key order and the short degree texts (20, not 20.000000000000004).
TEST(SceneWriterTest, ThesisSceneText) {
  planner::Scene scene;
  scene.name = "thesis";
  scene.description = "the thesis set-up";
  scene.object = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  scene.start = {0, 0.0};
  scene.goal = {1, 2.5};
  const std::string expected = R"(format: regrasp.scene/1
name: thesis
description: "the thesis set-up"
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
  polygon: [[-10, -10], [10, -10], [10, 10], [-10, 10]]
start: {palm_edge: 0, x: 0}
goal: {palm_edge: 1, x: 2.5}
planner:
  method: contact
  spokes: 12
  contact_epsilon: 0.05
  step_deg: 1.5
  min_step_deg: 0.005
  max_nodes: 20000
  time_limit_s: 30
  joint_speed_deg_s: 10
)";
  EXPECT_EQ(SceneYaml(scene), expected);
  ExpectRoundTrip(scene);
}

// Awkward values survive bit for bit: thirds, tiny and huge magnitudes, a rotated and shifted
// palm, two-link fingers with their own limits and rest angles, a description needing escapes.
TEST(SceneWriterTest, AwkwardValuesRoundTrip) {
  planner::Scene scene;
  scene.name = "awkward_1.0-x";
  scene.description =
      "quote \" backslash \\ newline\n tab\t cr\r bell\x07 del\x7f C1 \xc2\x85 "
      "umlaut \xc3\xbc snowman \xe2\x98\x83 emoji \xf0\x9f\x98\x80";
  scene.g_ext_W = {1.0 / 3.0, -2.0 / 3.0};
  scene.hand.palm.X_WP = geometry::Pose2({0.1, -1e-7}, DegToRad(7.3));
  scene.hand.palm.polygon = {{-50.1, -10.0 / 3.0}, {50.2, -10.0 / 3.0}, {50.2, 0}, {-50.1, 0}};
  scene.hand.fingers[0].p_PoJ_P = {35.123456789012345, 0};
  scene.hand.fingers[0].lower_rad = DegToRad(19.999);
  geometry::LinkDef second;
  second.length = 30.0 / 7.0;
  second.polygon = {{0, -2.5}, {30.0 / 7.0, -2.5}, {30.0 / 7.0, 2.5}, {0, 2.5}};
  second.lower_rad = DegToRad(-90.25);
  second.upper_rad = DegToRad(89.0 / 3.0 * 3.0);
  second.rest_rad = DegToRad(1.0 / 3.0);
  scene.hand.fingers[1].links.push_back(second);
  scene.object = {{-18.000000000000004, -12}, {6, -16}, {20, -4}, {16, 12}, {-2, 18}, {-20, 4}};
  scene.start = {3, -1.25e-3};
  scene.goal = {5, 0.1 + 0.2};
  scene.planner.method = planner::PlannerMethod::kThesis;
  scene.planner.spokes = 7;
  scene.planner.contact_epsilon = 1e-5;
  scene.planner.step_rad = DegToRad(0.7);
  scene.planner.min_step_rad = DegToRad(1e-4);
  scene.planner.max_nodes = 123;
  scene.planner.time_limit_s = 999999.5;
  scene.planner.joint_speed_rad_s = DegToRad(12.345);
  ExpectRoundTrip(scene);
  // The degree text is the short one the angle was made from.
  EXPECT_NE(SceneYaml(scene).find("rest_deg: 0.3333333333333333\n"), std::string::npos);
  EXPECT_NE(SceneYaml(scene).find("min_step_deg: 1e-4\n"), std::string::npos);
  EXPECT_NE(SceneYaml(scene).find("planner:\n  method: thesis\n"), std::string::npos);
}

// Both planner methods are written by their word and read back as themselves.
TEST(SceneWriterTest, PlannerMethodRoundTrips) {
  for (const planner::PlannerMethod method :
       {planner::PlannerMethod::kThesis, planner::PlannerMethod::kContact}) {
    planner::Scene scene;
    scene.object = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
    scene.planner.method = method;
    const std::string text = SceneYaml(scene);
    EXPECT_NE(text.find("  method: " + std::string(planner::ToString(method)) + "\n"),
              std::string::npos);
    EXPECT_EQ(ParseScene(text, "w.yaml").planner.method, method);
  }
}

// Angles made by DegToRad from random doubles all come back identical; for arbitrary radian
// doubles the written degree reads back within one double (relative 2.2e-16, the header's bound)
// and exactly for most (77 % measured over a million angles in [-2 pi, 2 pi]; 70 % asserted).
TEST(SceneWriterTest, DegreeTextIsExactForDegreeAnglesAndNearestOtherwise) {
  base::Rng rng(20240611);
  planner::Scene scene;
  scene.object = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  scene.start = {0, 0.0};
  scene.goal = {1, 0.0};
  int exact = 0;
  constexpr int kTrials = 500;
  for (int i = 0; i < kTrials; ++i) {
    // Degree-made: the palm angle as a scene file would give it.
    const double deg = rng.Uniform(-360.0, 360.0);
    scene.hand.palm.X_WP = geometry::Pose2({0, 0}, DegToRad(deg));
    planner::Scene back = ParseScene(SceneYaml(scene), "w.yaml");
    EXPECT_SAME_DOUBLE(back.hand.palm.X_WP.angle_rad(), DegToRad(deg));
    // Arbitrary radians.
    const double rad = rng.Uniform(-2.0 * geometry::kPi, 2.0 * geometry::kPi);
    scene.hand.palm.X_WP = geometry::Pose2({0, 0}, rad);
    back = ParseScene(SceneYaml(scene), "w.yaml");
    const double got = back.hand.palm.X_WP.angle_rad();
    EXPECT_NEAR(got, rad, 2.2e-16 * std::fabs(rad));
    exact += got == rad ? 1 : 0;
  }
  EXPECT_GE(exact, kTrials * 7 / 10);
}

// A thesis-hand scene's links[0] limits (-pi..pi in code) read back as the reader's defaults,
// DegToRad(-180)..DegToRad(180) and rest 0 (the format holds joint 0's range on the finger).
TEST(SceneWriterTest, FirstLinkTakesReaderDefaults) {
  planner::Scene scene;
  scene.object = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  scene.hand.fingers[0].links[0].rest_rad = 0.5;
  const planner::Scene back = ParseScene(SceneYaml(scene), "w.yaml");
  const geometry::LinkDef& link = back.hand.fingers[0].links[0];
  EXPECT_SAME_DOUBLE(link.lower_rad, DegToRad(-180.0));
  EXPECT_SAME_DOUBLE(link.upper_rad, DegToRad(180.0));
  EXPECT_SAME_DOUBLE(link.rest_rad, 0.0);
}

// Generated scenes (planner/random_scene.h) round-trip like hand-written ones, across vertex
// counts 3..16 and several seeds.
TEST(SceneWriterTest, GeneratedScenesRoundTrip) {
  for (int sides = 3; sides <= 16; ++sides) {
    for (std::uint64_t seed : {1u, 7u, 99u}) {
      SCOPED_TRACE("sides " + std::to_string(sides) + " seed " + std::to_string(seed));
      planner::RandomSceneOptions options;
      options.min_sides = sides;
      options.max_sides = sides;
      ExpectRoundTrip(planner::RandomScene(options, seed, 0));
    }
  }
}

// The YAML null words are plain names; quoted, they read back as the name, not as nothing.
TEST(SceneWriterTest, NullWordNamesAreQuoted) {
  for (const char* word : {"null", "Null", "NULL"}) {
    planner::Scene scene;
    scene.name = word;
    scene.object = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
    const planner::Scene back = ParseScene(SceneYaml(scene), "w.yaml");
    EXPECT_EQ(back.name, word);
  }
}

// ---------------------------------------------------------------------------------------
// What no scene file can hold

// A name that is not a plain file name, a finger name likewise, invalid UTF-8, non-finite
// numbers and a planner method outside the enum each give one InputError naming the field.
TEST(SceneWriterTest, UnwritableScenesNameTheField) {
  planner::Scene base;
  base.object = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  planner::Scene s = base;
  s.name = "a/b";
  EXPECT_EQ(ErrorOf(s),
            "cannot write scene: name: not a plain name (1 to 100 of the characters "
            "A-Z a-z 0-9 . _ -, not '.' or '..')");
  s = base;
  s.name = std::string(101, 'a');
  EXPECT_NE(ErrorOf(s).find("cannot write scene: name: not a plain name"), std::string::npos);
  s = base;
  s.hand.fingers[1].name = "";
  EXPECT_NE(ErrorOf(s).find("cannot write scene: hand.fingers[1].name: not a plain name"),
            std::string::npos);
  s = base;
  s.description = "ok \xff";
  EXPECT_EQ(ErrorOf(s), "cannot write scene: description: not valid UTF-8 (byte 3)");
  s = base;
  s.description = "\xc3";
  EXPECT_EQ(ErrorOf(s), "cannot write scene: description: not valid UTF-8 (truncated at the end)");
  s = base;
  s.description = "\xc0\x80";  // an overlong encoding of NUL
  EXPECT_EQ(ErrorOf(s), "cannot write scene: description: not valid UTF-8 (byte 0)");
  s = base;
  s.hand.fingers[0].p_PoJ_P.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorOf(s), "cannot write scene: hand.fingers[0].base: not a finite number");
  s = base;
  s.object[2].x = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorOf(s), "cannot write scene: object.polygon[2]: not a finite number");
  s = base;
  s.planner.step_rad = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorOf(s), "cannot write scene: planner.step_deg: not a finite number");
  s = base;
  s.planner.method = static_cast<planner::PlannerMethod>(7);
  EXPECT_EQ(ErrorOf(s), "cannot write scene: planner.method: not a planner method");
}

// ---------------------------------------------------------------------------------------
// WriteSceneFile

// A new file holds exactly SceneYaml's text and reads back; no temporary is left behind.
TEST_F(SceneFileDir, WritesNewFile) {
  const planner::Scene scene = LoadSceneFile(ScenesDir() / "heptagon.yaml");
  const std::filesystem::path path = dir_ / "h.yaml";
  WriteSceneFile(scene, path);
  EXPECT_EQ(Read(path), SceneYaml(scene));
  ExpectSameScene(LoadSceneFile(path), scene);
  EXPECT_EQ(Names(), std::vector<std::string>{"h.yaml"});
}

// An existing file is refused (and kept as it was) unless overwrite is asked for.
TEST_F(SceneFileDir, RefusesToOverwriteUnlessAsked) {
  planner::Scene scene = LoadSceneFile(ScenesDir() / "square.yaml");
  const std::filesystem::path path = dir_ / "s.yaml";
  { std::ofstream(path) << "previous"; }
  try {
    WriteSceneFile(scene, path);
    ADD_FAILURE() << "no error";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": refusing to overwrite an existing file");
  }
  EXPECT_EQ(Read(path), "previous");
  EXPECT_EQ(Names(), std::vector<std::string>{"s.yaml"});
  WriteSceneFile(scene, path, /*overwrite=*/true);
  EXPECT_EQ(Read(path), SceneYaml(scene));
  EXPECT_EQ(Names(), std::vector<std::string>{"s.yaml"});
}

// A directory in the way, or a missing parent directory, is one clear error naming the path.
TEST_F(SceneFileDir, UnwritablePathsNameThePath) {
  const planner::Scene scene = LoadSceneFile(ScenesDir() / "square.yaml");
  std::filesystem::create_directories(dir_ / "d.yaml");
  try {
    WriteSceneFile(scene, dir_ / "d.yaml", true);
    ADD_FAILURE() << "no error";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir_ / "d.yaml").string() + ": cannot write scene file: it is a directory");
  }
  try {
    WriteSceneFile(scene, dir_ / "missing" / "x.yaml");
    ADD_FAILURE() << "no error";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir_ / "missing" / "x.yaml").string() + ": cannot write: No such file or directory");
  }
  EXPECT_EQ(Names(), std::vector<std::string>{"d.yaml"});
}

}  // namespace
}  // namespace regrasp::formats
