#include "regrasp/planner/inspect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

#include "regrasp/base/check.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/formats/scene_file.h"

namespace regrasp::planner {
namespace {

using geometry::Vec2;

Scene RegularScene(int sides, double circumradius, int start_edge, int goal_edge) {
  Scene s;
  s.name = "test";
  for (int k = 0; k < sides; ++k) {
    const double a = 2 * geometry::kPi * k / sides;
    s.object.push_back({circumradius * std::cos(a), circumradius * std::sin(a)});
  }
  s.start = {start_edge, 0.0};
  s.goal = {goal_edge, 0.0};
  return s;
}

// The heptagon scene: the resting edge is an ee contact on the palm, each finger touches once,
// nothing penetrates, and the CF string says so.
TEST(InspectTest, HeptagonGrasps) {
  const InspectReport r = InspectScene(RegularScene(7, 22.0, 1, 2));
  EXPECT_EQ(r.scene, "test");
  for (const GraspReport* g : {&r.start, &r.goal}) {
    EXPECT_LE(g->max_penetration, 1e-9);
    // Two fingers press the heptagon down onto the palm: form closure (as the thesis' start).
    EXPECT_EQ(g->grasp, mechanics::GraspCondition::kFormClosure);
    ASSERT_EQ(g->forces.size(), g->contacts.size());
    // The reported forces balance gravity (0, -1): net force and moment vanish.
    double fx = 0, fy = -1, m = 0;
    for (std::size_t i = 0; i < g->contacts.size(); ++i) {
      const Vec2 f = g->forces[i] * g->contacts[i].n_C_W;
      const Vec2 r = g->contacts[i].p_WC - g->state.X_WO.translation();
      fx += f.x;
      fy += f.y;
      m += geometry::Cross(r, f);
      EXPECT_GE(g->forces[i], 0.0);
    }
    EXPECT_NEAR(fx, 0.0, 1e-12);
    EXPECT_NEAR(fy, 0.0, 1e-12);
    EXPECT_NEAR(m, 0.0, 1e-10);
    int per_polygon[3] = {0, 0, 0};
    for (const auto& c : g->contacts) {
      ++per_polygon[c.hand_polygon];
      EXPECT_NEAR(std::hypot(c.n_C_W.x, c.n_C_W.y), 1.0, 1e-12);
      // The normal points into the object: from the contact toward the centre of gravity.
      EXPECT_GT(geometry::Dot(c.n_C_W, g->state.X_WO.translation() - c.p_WC), 0.0);
      EXPECT_LT(std::abs(c.gap), 1e-9);
    }
    EXPECT_EQ(per_polygon[0], 2);
    EXPECT_GE(per_polygon[1], 1);
    EXPECT_GE(per_polygon[2], 1);
  }
  EXPECT_TRUE(
      std::regex_match(r.start.cf.ToString(), std::regex(R"(P0:ee\(e1\) \| P1:.* \| P2:.*)")))
      << r.start.cf.ToString();
  EXPECT_TRUE(
      std::regex_match(r.goal.cf.ToString(), std::regex(R"(P0:ee\(e2\) \| P1:.* \| P2:.*)")))
      << r.goal.cf.ToString();
  // The regular heptagon's resting height is its inradius, 22 cos(pi/7).
  EXPECT_NEAR(r.start.state.X_WO.translation().y, 22.0 * std::cos(geometry::kPi / 7), 1e-12);
}

// Every shipped scene: both grasps have each finger touching (some link within 1e-9 of the
// object), nothing penetrating deeper than 1e-9 (far below epsilon), at least three contacts,
// every contact's gap within epsilon, and the resting edge on the palm.
TEST(InspectTest, EveryShippedSceneGraspsTouchWithoutPenetration) {
  int scenes = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(REGRASP_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() != ".yaml") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // reach-*.yaml are experiment and study files (another format), not scenes.
    if (text.find("format: regrasp.scene/1") == std::string::npos) continue;
    ++scenes;
    const Scene scene = formats::LoadSceneFile(entry.path());
    const geometry::Hand hand(scene.hand);
    const geometry::ConvexPolygon object(scene.object);
    const InspectReport r = InspectScene(scene);
    for (const auto* g : {&r.start, &r.goal}) {
      SCOPED_TRACE(entry.path().filename().string() + (g == &r.start ? " start" : " goal"));
      EXPECT_LE(g->max_penetration, 1e-9);
      EXPECT_GE(g->contacts.size(), 3u);
      const auto X_WH = hand.PolygonPoses(g->state.joints_rad);
      const auto object_W = object.Transformed(g->state.X_WO);
      for (int f = 0; f < hand.num_fingers(); ++f) {
        double d = 1e300;
        for (std::size_t j = 0; j < scene.hand.fingers[f].links.size(); ++j) {
          const int h = hand.PolygonIndex(f, static_cast<int>(j));
          d = std::min(d,
                       geometry::PolygonDistance(object_W, hand.polygon(h).Transformed(X_WH[h])));
        }
        EXPECT_LE(d, 1e-9) << "finger " << scene.hand.fingers[f].name;
      }
      for (const auto& c : g->contacts) EXPECT_LT(std::abs(c.gap), scene.planner.contact_epsilon);
      const int edge = g == &r.start ? scene.start.palm_edge : scene.goal.palm_edge;
      EXPECT_EQ(g->cf.ToString().rfind("P0:ee(e" + std::to_string(edge) + ")", 0), 0u)
          << g->cf.ToString();
      EXPECT_TRUE(hand.WithinLimits(g->state.joints_rad));
    }
  }
  EXPECT_GE(scenes, 6);
}

// A grasp that cannot be built is bad input naming `goal`.
TEST(InspectTest, UnreachableGoalNamesGoal) {
  Scene s = RegularScene(4, 21.0, 0, 1);
  s.goal.x = 48.0;  // pushes the object off the palm's end
  try {
    (void)InspectScene(s);
    FAIL() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_TRUE(
        std::regex_search(e.what(), std::regex(R"(^goal: object edge 1 would span palm x)")))
        << e.what();
  }
}

// TryInspectScene: both grasps built (each resting on its palm edge: the CF begins with that
// edge's ee contact on the palm), and for a grasp that cannot be built the reader-independent
// error text as a value — the start still built, the goal named — with no exception; InspectScene
// throws that same text.
TEST(InspectTest, TryInspectSceneReportsWithoutThrowing) {
  const Scene good = RegularScene(4, 21.0, 0, 1);
  const InspectAttempt ok = TryInspectScene(good);
  ASSERT_TRUE(ok.ok()) << ok.problem;
  EXPECT_EQ(ok.report.start.cf.ToString().rfind("P0:ee(e0)", 0), 0u)
      << ok.report.start.cf.ToString();
  EXPECT_EQ(ok.report.goal.cf.ToString().rfind("P0:ee(e1)", 0), 0u) << ok.report.goal.cf.ToString();

  Scene bad = good;
  bad.goal.x = 48.0;  // pushes the object off the palm's end
  const InspectAttempt attempt = TryInspectScene(bad);
  EXPECT_FALSE(attempt.ok());
  EXPECT_TRUE(
      std::regex_search(attempt.problem, std::regex(R"(^goal: object edge 1 would span palm x)")))
      << attempt.problem;
  EXPECT_EQ(attempt.report.start.cf.ToString().rfind("P0:ee(e0)", 0), 0u)
      << attempt.report.start.cf.ToString();
  try {
    (void)InspectScene(bad);
    FAIL() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), attempt.problem);
  }
}

// StepTargetProblem on the thesis hand (right finger 20..170 deg, left 10..160 deg, one joint
// each): the count, then the first joint outside its limits, in degrees; inside (the ends
// included) and it is empty.
TEST(InspectTest, StepTargetProblemByHand) {
  const geometry::Hand hand(geometry::ThesisHand());
  const double d = geometry::kPi / 180.0;
  EXPECT_EQ(StepTargetProblem(hand, {100 * d, 60 * d}), "");
  EXPECT_EQ(StepTargetProblem(hand, {170 * d, 10 * d}), "");
  EXPECT_EQ(StepTargetProblem(hand, {100 * d}), "expected 2 angles (one per joint), got 1");
  EXPECT_EQ(StepTargetProblem(hand, {100 * d, 300 * d}),
            "joint 1 = 300 deg is outside its limits [10, 160]");
  EXPECT_EQ(StepTargetProblem(hand, {15 * d, 300 * d}),
            "joint 0 = 15 deg is outside its limits [20, 170]");
  EXPECT_EQ(StepTargetProblem(hand, {std::nan(""), 60 * d}).rfind("joint 0 = nan deg", 0), 0u);
}

// StepScene's bad arguments are InputErrors that name its own parameters, not a command line's
// flags (the command line checks its flags itself).
TEST(InspectTest, StepSceneErrorsNameNoFlags) {
  const Scene s = RegularScene(4, 21.0, 0, 1);
  const std::vector<std::vector<double>> bad_targets = {{1.0}, {1.0, 100.0}};
  for (const std::vector<double>& target : bad_targets) {
    try {
      (void)StepScene(s, SceneEnd::kStart, target, 0.01);
      FAIL() << "expected InputError for " << target.size() << " angles";
    } catch (const base::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("StepScene: ", 0), 0u) << e.what();
      EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)StepScene(s, SceneEnd::kStart, {1.0, 1.0}, 0.0), base::InputError);
}

}  // namespace
}  // namespace regrasp::planner
