// Tests for regrasp/planner/random_scene.h: generated objects have the stated properties (checked
// here with independent formulas), every generated scene is a valid scene file, and a scene is a
// function of (seed, index, options) only.
#include "regrasp/planner/random_scene.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/random.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/formats/scene_writer.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/planner/inspect.h"

namespace regrasp::planner {
namespace {

using geometry::Vec2;

// Area centroid by a fan of triangles from the first vertex, each weighted by its area, summed in
// long double: a different formula from the generator's shoelace sum.
Vec2 FanCentroid(const std::vector<Vec2>& p) {
  long double area = 0, cx = 0, cy = 0;
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const long double ax = p[0].x, ay = p[0].y, bx = p[i].x, by = p[i].y, qx = p[i + 1].x,
                      qy = p[i + 1].y;
    const long double a = ((bx - ax) * (qy - ay) - (qx - ax) * (by - ay)) / 2;
    area += a;
    cx += a * (ax + bx + qx) / 3;
    cy += a * (ay + by + qy) / 3;
  }
  return {static_cast<double>(cx / area), static_cast<double>(cy / area)};
}

// Strictly convex and counter-clockwise: every turn is to the left (positive cross product, in
// long double) and the edge directions turn once around in total (so the polygon is simple).
::testing::AssertionResult IsStrictlyConvexCcw(const std::vector<Vec2>& p) {
  const std::size_t n = p.size();
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = p[i], b = p[(i + 1) % n], c = p[(i + 2) % n];
    const long double cross = static_cast<long double>(b.x - a.x) * (c.y - b.y) -
                              static_cast<long double>(b.y - a.y) * (c.x - b.x);
    if (!(cross > 0)) {
      return ::testing::AssertionFailure() << "turn at vertex " << (i + 1) % n << " is not left";
    }
    const double dot = (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y);
    turning += std::atan2(static_cast<double>(cross), dot);
  }
  if (std::fabs(turning - 2.0 * geometry::kPi) > 1e-9) {
    return ::testing::AssertionFailure() << "total turning " << turning << " rad, not 2 pi";
  }
  return ::testing::AssertionSuccess();
}

RandomSceneOptions Sides(int lo, int hi) {
  RandomSceneOptions options;
  options.min_sides = lo;
  options.max_sides = hi;
  return options;
}

// ---------------------------------------------------------------------------------------
// The object model

// Over 200 seeds and every vertex count 3..16: the object has that many vertices, is strictly
// convex and CCW, has its area centroid at the origin (1e-9 of its size), its circumradius is the
// drawn one (1e-12 relative) and in the stated range, its aspect ratio in [1, 2], and it passes
// the scene file's polygon check.
TEST(RandomObjectTest, PropertiesHoldForEveryDraw) {
  const RandomSceneOptions options;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    for (int sides = 3; sides <= 16; ++sides) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " sides " + std::to_string(sides));
      base::Rng rng = base::Rng(seed).Fork(static_cast<std::uint64_t>(sides));
      const RandomObject object = DrawRandomObject(rng, sides, options);
      ASSERT_EQ(object.polygon.size(), static_cast<std::size_t>(sides));
      EXPECT_EQ(object.problem, "");
      EXPECT_TRUE(IsStrictlyConvexCcw(object.polygon));
      const Vec2 c = FanCentroid(object.polygon);
      EXPECT_LE(geometry::Norm(c), 1e-9 * object.circumradius);
      double radius = 0.0;
      for (const Vec2& v : object.polygon) radius = std::max(radius, geometry::Norm(v));
      EXPECT_NEAR(radius, object.circumradius, 1e-12 * object.circumradius);
      EXPECT_GE(object.circumradius, kRandomSceneMinCircumradius);
      EXPECT_LE(object.circumradius, kRandomSceneMaxCircumradius);
      EXPECT_GE(object.aspect_ratio, 1.0);
      EXPECT_LE(object.aspect_ratio, 2.0);
    }
  }
}

// The outline is an ellipse's: with no jitter and aspect 1 (a circle) the object is the regular
// polygon of that circumradius — every edge the same length 2 R sin(pi / n).
TEST(RandomObjectTest, NoJitterCircleGivesRegularPolygon) {
  RandomSceneOptions options;
  options.max_aspect_ratio = 1.0;
  options.angle_jitter = 0.0;
  options.min_circumradius = options.max_circumradius = 20.0;
  base::Rng rng(3);
  for (int sides : {3, 5, 8, 13}) {
    const RandomObject object = DrawRandomObject(rng, sides, options);
    const double edge = 2.0 * 20.0 * std::sin(geometry::kPi / sides);
    for (int i = 0; i < sides; ++i) {
      const Vec2 next = object.polygon[(i + 1) % sides];
      EXPECT_NEAR(geometry::Distance(object.polygon[i], next), edge, 1e-9);
      EXPECT_NEAR(geometry::Norm(object.polygon[i]), 20.0, 1e-9);
    }
  }
}

// Up to the command line's limit of 64 vertices (and with the largest aspect ratio) the
// polygons still pass the exact check: no three vertices become collinear.
TEST(RandomObjectTest, SixtyFourVerticesStayValid) {
  RandomSceneOptions options;
  options.max_aspect_ratio = 2.0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    base::Rng rng(seed);
    const RandomObject object = DrawRandomObject(rng, 64, options);
    EXPECT_EQ(object.problem, "") << "seed " << seed;
    EXPECT_TRUE(IsStrictlyConvexCcw(object.polygon)) << "seed " << seed;
  }
}

// ---------------------------------------------------------------------------------------
// Scenes

// A scratch directory per test, removed afterwards.
class RandomSceneFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("regrasp_random_scene_" + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// Every generated scene, written as a file and loaded back with the scene reader, passes its
// validation, and both of its grasps build and hold the object (not "unstable"); start and goal
// are distinct edges of the object. 200 seeds, each vertex count 3..16.
TEST_F(RandomSceneFiles, EveryGeneratedSceneIsValid) {
  for (int sides = 3; sides <= 16; ++sides) {
    const RandomSceneOptions options = Sides(sides, sides);
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      const Scene scene = RandomScene(options, seed, 0);
      const std::filesystem::path path =
          dir_ / (scene.name + "-" + std::to_string(sides) + ".yaml");
      // The text WriteSceneFile writes (formats/scene_writer_test.cc), without its fsync per file.
      std::ofstream(path, std::ios::binary) << formats::SceneYaml(scene);
      const Scene loaded = formats::LoadSceneFile(path);  // throws InputError if invalid
      ASSERT_EQ(loaded.object.size(), static_cast<std::size_t>(sides)) << path;
      EXPECT_NE(loaded.start.palm_edge, loaded.goal.palm_edge) << path;
      const InspectReport report = InspectScene(loaded);
      EXPECT_NE(report.start.grasp, mechanics::GraspCondition::kUnstable) << path;
      EXPECT_NE(report.goal.grasp, mechanics::GraspCondition::kUnstable) << path;
      std::filesystem::remove(path);
    }
  }
}

// Same (seed, index, options): identical text; another seed or index: a different object; and
// scene k of a seed is the same scene whichever other scenes are generated around it.
TEST(RandomSceneTest, DeterministicBySeedAndIndex) {
  const RandomSceneOptions options = Sides(3, 16);
  EXPECT_EQ(formats::SceneYaml(RandomScene(options, 11, 4)),
            formats::SceneYaml(RandomScene(options, 11, 4)));
  std::set<std::string> texts;
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    for (std::uint64_t k = 0; k < 5; ++k) {
      Scene scene = RandomScene(options, seed, k);
      scene.name = "x";  // compare the problems, not their names
      scene.description.clear();
      texts.insert(formats::SceneYaml(scene));
    }
  }
  EXPECT_EQ(texts.size(), 15u);
  // Generating other scenes first (scenes 0..9 of seed 11) does not change scene 4.
  const std::string alone = formats::SceneYaml(RandomScene(options, 11, 4));
  for (std::uint64_t k = 0; k < 10; ++k) (void)RandomScene(options, 11, k);
  EXPECT_EQ(formats::SceneYaml(RandomScene(options, 11, 4)), alone);
}

// The vertex count follows --sides: every count in the range occurs over 300 scenes, none outside.
TEST(RandomSceneTest, VertexCountsCoverTheRange) {
  const RandomSceneOptions options = Sides(4, 7);
  std::set<std::size_t> counts;
  for (std::uint64_t k = 0; k < 300; ++k) counts.insert(RandomScene(options, 5, k).object.size());
  EXPECT_EQ(counts, (std::set<std::size_t>{4, 5, 6, 7}));
}

// Name, description and the hand/planner block: gen-<seed>-<k:04d>; the description records the
// generator version, seed and index; the thesis hand, gravity and max_nodes default are used.
TEST(RandomSceneTest, NameDescriptionAndDefaults) {
  const Scene scene = RandomScene(RandomSceneOptions{}, 42, 7);
  EXPECT_EQ(scene.name, "gen-42-0007");
  EXPECT_EQ(RandomSceneName(42, 12345), "gen-42-12345");
  EXPECT_NE(scene.description.find("generator version 1): seed 42, scene 7, draw "),
            std::string::npos)
      << scene.description;
  EXPECT_NE(scene.description.find("the thesis hand"), std::string::npos);
  EXPECT_EQ(scene.planner.max_nodes, kRandomSceneMaxNodes);
  EXPECT_EQ(scene.g_ext_W, (Vec2{0.0, -1.0}));
  ASSERT_EQ(scene.hand.fingers.size(), 2u);
  EXPECT_EQ(scene.hand.fingers[0].p_PoJ_P, (Vec2{35.0, 0.0}));
}

// A rejected draw is replaced by the next one from the same stream: small objects (circumradius
// 10) often give an unstable grasp (40 % of draws measured), so among 30 scenes some were kept at
// a later draw (the description says which), and every kept scene holds the object at both ends.
TEST(RandomSceneTest, RetriesUntilADrawHolds) {
  RandomSceneOptions options = Sides(3, 16);
  options.min_circumradius = options.max_circumradius = 10.0;
  int retried = 0;
  for (std::uint64_t k = 0; k < 30; ++k) {
    const Scene scene = RandomScene(options, 1, k);
    const std::size_t at = scene.description.find(", draw ");
    ASSERT_NE(at, std::string::npos) << scene.description;
    retried += std::stoi(scene.description.substr(at + 7)) > 1 ? 1 : 0;
    const InspectReport report = InspectScene(scene);
    EXPECT_NE(report.start.grasp, mechanics::GraspCondition::kUnstable) << scene.name;
    EXPECT_NE(report.goal.grasp, mechanics::GraspCondition::kUnstable) << scene.name;
  }
  EXPECT_GE(retried, 1);
}

// When no draw can succeed (an object far larger than the hand) the generator gives up after
// max_attempts with one InputError saying why the last draw failed.
TEST(RandomSceneTest, GivesUpWithOneClearError) {
  RandomSceneOptions options = Sides(3, 4);
  options.min_circumradius = options.max_circumradius = 5000.0;
  options.max_attempts = 20;
  try {
    (void)RandomScene(options, 9, 2);
    ADD_FAILURE() << "no error";
  } catch (const base::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos);
    EXPECT_EQ(what.rfind("no valid random scene for seed 9, scene 2 in 20 draws (3 to 4 vertices, "
                         "circumradius 5000 to 5000, the thesis hand); the last draw failed: ",
                         0),
              0u)
        << what;
  }
}

}  // namespace
}  // namespace regrasp::planner
