// Tests for regrasp/formats/grasp_svg.h: the picture of a shipped scene's grasps read back element
// by element and checked against the InspectReport it draws and the scene's own geometry.
#include "regrasp/formats/grasp_svg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/mechanics/grasp_condition.h"

namespace regrasp::formats {
namespace {

using geometry::Vec2;

planner::Scene Shipped(const std::string& name) {
  return LoadSceneFile(std::filesystem::path(REGRASP_SOURCE_DIR) / "scenes" / name);
}

// One element of the document: its tag, attributes and text (up to the next '<').
struct Element {
  std::string tag;
  std::map<std::string, std::string> attributes;
  std::string text;
  double Number(const std::string& name) const { return std::stod(attributes.at(name)); }
};

std::vector<Element> Elements(const std::string& doc) {
  static const std::regex tag(R"(<([a-z]+)((?:\s+[a-zA-Z0-9:_-]+="[^"]*")*)\s*/?>([^<]*))");
  static const std::regex attribute(R"re(([a-zA-Z0-9:_-]+)="([^"]*)")re");
  std::vector<Element> out;
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), tag); it != std::sregex_iterator();
       ++it) {
    Element e{(*it)[1], {}, (*it)[3]};
    const std::string attrs = (*it)[2];
    for (auto a = std::sregex_iterator(attrs.begin(), attrs.end(), attribute);
         a != std::sregex_iterator(); ++a)
      e.attributes[(*a)[1]] = (*a)[2];
    out.push_back(e);
  }
  return out;
}

std::vector<Element> OfClass(const std::vector<Element>& all, const std::string& cls) {
  std::vector<Element> out;
  for (const Element& e : all)
    if (e.attributes.count("class") && e.attributes.at("class") == cls) out.push_back(e);
  return out;
}

// The picture's map from W, from its root attributes.
Vec2 ToSvg(const Element& root, const Vec2& p) {
  const double s = root.Number("data-scale");
  return {root.Number("data-left") + (p.x - root.Number("data-x-min")) * s,
          root.Number("data-top") + (root.Number("data-y-max") - p.y) * s};
}

// SVG numbers have 3 decimals: positions agree to a thousandth of a pixel, plus round-off.
constexpr double kPixelTolerance = 2e-3;

// The square's start grasp: one label per vertex and per edge at the stated places (computed
// here from the scene's outline and the grasp's pose), one marker per contact at its point, one
// arrow per contact with force, F x force long, and the header's CF and grasp condition.
TEST(GraspSvgTest, SquareStartGraspMatchesItsReport) {
  const planner::Scene scene = Shipped("square.yaml");
  const planner::InspectReport report = planner::InspectScene(scene);
  const double scale = ForceArrowScale(scene, report);
  const std::vector<Element> doc = Elements(GraspSvg(scene, report.start, "start", scale));
  ASSERT_FALSE(doc.empty());
  const Element& root = doc.front();
  ASSERT_EQ(root.tag, "svg");
  EXPECT_EQ(root.attributes.at("data-scene"), scene.name);
  EXPECT_EQ(root.attributes.at("data-grasp"), "start");
  EXPECT_DOUBLE_EQ(root.Number("data-force-scale"), scale);

  const geometry::Pose2& X_WO = report.start.state.X_WO;
  const Vec2 c = X_WO.translation();
  double radius = 0;
  for (const Vec2& v : scene.object) radius = std::max(radius, geometry::Norm(v));
  const int n = static_cast<int>(scene.object.size());
  const std::vector<Element> vertices = OfClass(doc, "vertex-label");
  ASSERT_EQ(static_cast<int>(vertices.size()), n);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(vertices[i].attributes.at("data-vertex"), std::to_string(i));
    EXPECT_EQ(vertices[i].text, "v" + std::to_string(i));
    const Vec2 v = X_WO * scene.object[i];
    const Vec2 want = ToSvg(root, c + 0.8 * (v - c));
    EXPECT_NEAR(vertices[i].Number("x"), want.x, kPixelTolerance);
    EXPECT_NEAR(vertices[i].Number("y"), want.y, kPixelTolerance);
  }
  const std::vector<Element> edges = OfClass(doc, "edge-label");
  ASSERT_EQ(static_cast<int>(edges.size()), n);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(edges[i].text, "e" + std::to_string(i));
    const Vec2 a = X_WO * scene.object[i], b = X_WO * scene.object[(i + 1) % n];
    const Vec2 mid = 0.5 * (a + b);
    const Vec2 inward = geometry::Normalized(c - mid);  // a square: the inward normal points at c
    const Vec2 want = ToSvg(root, mid + 0.2 * radius * inward);
    EXPECT_NEAR(edges[i].Number("x"), want.x, kPixelTolerance);
    EXPECT_NEAR(edges[i].Number("y"), want.y, kPixelTolerance);
  }

  const std::vector<Element> contacts = OfClass(doc, "contact");
  ASSERT_EQ(contacts.size(), report.start.contacts.size());
  ASSERT_GE(contacts.size(), 3u);
  int with_force = 0;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Vec2 want = ToSvg(root, report.start.contacts[k].p_WC);
    EXPECT_NEAR(contacts[k].Number("cx"), want.x, kPixelTolerance);
    EXPECT_NEAR(contacts[k].Number("cy"), want.y, kPixelTolerance);
    with_force += report.start.forces[k] > kDrawnForce ? 1 : 0;
  }
  ASSERT_GT(with_force, 0);
  // Each force group is followed by its line: its length is F x force, in pixels.
  int arrows = 0;
  for (std::size_t e = 0; e + 1 < doc.size(); ++e) {
    if (!doc[e].attributes.count("class") || doc[e].attributes.at("class") != "force") continue;
    ++arrows;
    const int k = std::stoi(doc[e].attributes.at("data-contact"));
    const Element& line = doc[e + 1];
    ASSERT_EQ(line.tag, "line");
    const double length =
        std::hypot(line.Number("x2") - line.Number("x1"), line.Number("y2") - line.Number("y1"));
    EXPECT_NEAR(length, root.Number("data-scale") * scale * report.start.forces[k],
                2 * kPixelTolerance);
    const Vec2 from = ToSvg(root, report.start.contacts[k].p_WC);
    EXPECT_NEAR(line.Number("x1"), from.x, kPixelTolerance);
    EXPECT_NEAR(line.Number("y1"), from.y, kPixelTolerance);
  }
  EXPECT_EQ(arrows, with_force);

  const std::vector<Element> cf = OfClass(doc, "cf"), grasp = OfClass(doc, "grasp");
  ASSERT_EQ(cf.size(), 1u);
  ASSERT_EQ(grasp.size(), 1u);
  EXPECT_EQ(cf[0].text, "cf: " + report.start.cf.ToString());
  EXPECT_EQ(grasp[0].text, "grasp: " + std::string(mechanics::ToString(report.start.grasp)));
  const std::vector<Element> legend = OfClass(doc, "legend-scale");
  ASSERT_EQ(legend.size(), 1u);
  EXPECT_NE(legend[0].text.find("force arrows: "), std::string::npos);
  EXPECT_EQ(OfClass(doc, "palm").size(), 1u);
  EXPECT_EQ(OfClass(doc, "link").size(), scene.hand.fingers.size());  // one link per finger
}

// The arrow scale is 1, 2 or 5 x 10^k, at most 0.6 R / the largest force, and the next such
// value up would exceed it.
TEST(GraspSvgTest, ForceArrowScaleIsARoundNumber) {
  for (const char* name : {"square.yaml", "heptagon.yaml", "dodecagon.yaml", "triangle.yaml"}) {
    const planner::Scene scene = Shipped(name);
    const planner::InspectReport report = planner::InspectScene(scene);
    double f = 0, radius = 0;
    for (const auto* g : {&report.start, &report.goal})
      for (double x : g->forces) f = std::max(f, x);
    for (const Vec2& v : scene.object) radius = std::max(radius, geometry::Norm(v));
    const double limit = 0.6 * radius / (f > kDrawnForce ? f : 1.0);
    const double s = ForceArrowScale(scene, report);
    EXPECT_LE(s, limit * (1 + 1e-12)) << name;
    EXPECT_GT(s, limit / 2.5 * (1 - 1e-12)) << name;
    const double mantissa = s / std::pow(10.0, std::floor(std::log10(s) + 1e-12));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << name << ": " << s;
  }
}

// A grasp whose contacts carry no force (all zero) gets markers and no arrows; a bad scale or a
// grasp of another hand is a bug.
TEST(GraspSvgTest, ZeroForcesDrawNoArrowsAndMisuseIsABug) {
  const planner::Scene scene = Shipped("square.yaml");
  planner::InspectReport report = planner::InspectScene(scene);
  for (double& f : report.goal.forces) f = 0.0;
  const std::vector<Element> doc = Elements(GraspSvg(scene, report.goal, "goal", 5.0));
  EXPECT_EQ(OfClass(doc, "force").size(), 0u);
  EXPECT_EQ(OfClass(doc, "contact").size(), report.goal.contacts.size());
  EXPECT_THROW((void)GraspSvg(scene, report.goal, "goal", 0.0), base::InternalError);
  planner::GraspReport other = report.goal;
  other.state.joints_rad.push_back(0.0);
  EXPECT_THROW((void)GraspSvg(scene, other, "goal", 5.0), base::InternalError);
}

}  // namespace
}  // namespace regrasp::formats
