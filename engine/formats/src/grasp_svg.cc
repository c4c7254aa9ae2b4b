// The picture of one grasp (grasp_svg.h).
#include "regrasp/formats/grasp_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/number_text.h"
#include "regrasp/formats/svg.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/mechanics/grasp_condition.h"

namespace regrasp::formats {

namespace {

using geometry::Vec2;

constexpr char kPalmFill[] = "#8c8c8c";
constexpr char kLinkFill[] = "#c4c4c4";
constexpr char kHandStroke[] = "#333333";
constexpr char kObjectFill[] = "#a9cce3";
constexpr char kObjectStroke[] = "#1b4f72";
constexpr char kEdgeLabel[] = "#7d3c98";
constexpr char kContact[] = "#c0392b";
constexpr double kMarginPx = 16.0;
constexpr double kLinePx = 17.0;  // header line height
constexpr int kHeaderLines = 5;
constexpr double kLegendPx = 3 * kLinePx + 10.0;

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// A force scale as short text: "5", "0.2", "20".
std::string ScaleText(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

double ObjectRadius(const planner::Scene& scene) {
  double r = 0.0;
  for (const Vec2& v : scene.object) r = std::max(r, geometry::Norm(v));
  return r;
}

// The largest 1, 2 or 5 x 10^k at most x (x > 0).
double NiceBelow(double x) {
  const double decade = std::pow(10.0, std::floor(std::log10(x)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * decade <= x * (1.0 + 1e-12)) return m * decade;
  return decade;
}

}  // namespace

double ForceArrowScale(const planner::Scene& scene, const planner::InspectReport& report) {
  double f_max = 0.0;
  for (const planner::GraspReport* g : {&report.start, &report.goal})
    for (const double f : g->forces) f_max = std::max(f_max, f);
  const double radius = std::max(ObjectRadius(scene), 1e-12);
  return NiceBelow(0.6 * radius / (f_max > kDrawnForce ? f_max : 1.0));
}

std::string GraspSvg(const planner::Scene& scene, const planner::GraspReport& grasp,
                     std::string_view which, double force_scale, double width_px) {
  REGRASP_DEMAND(force_scale > 0.0 && std::isfinite(force_scale));
  const geometry::Hand hand(scene.hand);
  REGRASP_DEMAND(static_cast<int>(grasp.state.joints_rad.size()) == hand.num_joints());
  REGRASP_DEMAND(grasp.forces.size() == grasp.contacts.size());
  const std::vector<geometry::Pose2> X_WH = hand.PolygonPoses(grasp.state.joints_rad);
  std::vector<std::vector<Vec2>> hand_W;
  for (int h = 0; h < hand.num_polygons(); ++h)
    hand_W.push_back(hand.polygon(h).Transformed(X_WH[h]));
  const geometry::Pose2& X_WO = grasp.state.X_WO;
  std::vector<Vec2> object_W;
  for (const Vec2& v : scene.object) object_W.push_back(X_WO * v);
  const Vec2 c_W = X_WO.translation();
  const double radius = ObjectRadius(scene);

  // The box that holds every polygon and every force arrow.
  Vec2 lo = object_W.front(), hi = object_W.front();
  auto grow = [&](const Vec2& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  };
  for (const auto& poly : hand_W)
    for (const Vec2& p : poly) grow(p);
  for (const Vec2& p : object_W) grow(p);
  for (std::size_t k = 0; k < grasp.contacts.size(); ++k)
    grow(grasp.contacts[k].p_WC + grasp.contacts[k].n_C_W * (force_scale * grasp.forces[k]));
  const double pad = 0.04 * std::max(hi.x - lo.x, hi.y - lo.y);
  lo = lo - Vec2{pad, pad};
  hi = hi + Vec2{pad, pad};
  const double header = kHeaderLines * kLinePx + 4.0;
  const SvgView view = SvgView::Fit(lo, hi, width_px, kMarginPx, header);
  const double height = view.top + view.Length(hi.y - lo.y) + kMarginPx + kLegendPx;

  SvgWriter svg(width_px, height,
                {{"data-scene", scene.name},
                 {"data-grasp", std::string(which)},
                 {"data-scale", base::ShortestDouble(view.scale)},
                 {"data-x-min", base::ShortestDouble(view.x_min)},
                 {"data-y-max", base::ShortestDouble(view.y_max)},
                 {"data-left", base::ShortestDouble(view.left)},
                 {"data-top", base::ShortestDouble(view.top)},
                 {"data-force-scale", base::ShortestDouble(force_scale)},
                 {"font-family", "DejaVu Sans, Helvetica, Arial, sans-serif"}});
  svg.Rect({0, 0}, width_px, height, {{"fill", "white"}});

  // The header: what `regrasp inspect` says of this grasp.
  std::string joints = "joints_deg: ";
  for (std::size_t k = 0; k < grasp.state.joints_rad.size(); ++k)
    joints += (k ? ", " : "") + Fixed(geometry::RadToDeg(grasp.state.joints_rad[k]), 4);
  const std::string pose = "object: x " + Fixed(c_W.x, 4) + "  y " + Fixed(c_W.y, 4) +
                           "  theta_deg " +
                           Fixed(geometry::RadToDeg(geometry::WrapAngle(X_WO.angle_rad())), 4);
  const std::string lines[kHeaderLines][2] = {
      {"title", "scene " + scene.name + ": " + std::string(which) + " grasp"},
      {"cf", "cf: " + grasp.cf.ToString()},
      {"grasp", "grasp: " + std::string(mechanics::ToString(grasp.grasp))},
      {"joints", joints},
      {"pose", pose}};
  for (int i = 0; i < kHeaderLines; ++i)
    svg.Text({kMarginPx, kMarginPx + kLinePx * i + 4.0}, lines[i][1],
             {{"class", lines[i][0]},
              {"font-size", i == 0 ? "15" : "12.5"},
              {"font-weight", i == 0 || i == 2 ? "bold" : "normal"}});

  const double stroke = 1.0;
  svg.Open("g", {{"id", "hand"}, {"stroke", kHandStroke}, {"stroke-width", SvgNumber(stroke)}});
  for (int h = 0; h < hand.num_polygons(); ++h) {
    std::vector<Vec2> pts;
    for (const Vec2& p : hand_W[h]) pts.push_back(view.ToSvg(p));
    svg.Polygon(pts, {{"class", h == 0 ? "palm" : "link"},
                      {"data-hand-polygon", std::to_string(h)},
                      {"fill", h == 0 ? kPalmFill : kLinkFill}});
  }
  svg.Close();

  svg.Open("g", {{"id", "object"}});
  {
    std::vector<Vec2> pts;
    for (const Vec2& p : object_W) pts.push_back(view.ToSvg(p));
    svg.Polygon(pts, {{"class", "object"},
                      {"fill", kObjectFill},
                      {"stroke", kObjectStroke},
                      {"stroke-width", "1.5"}});
    svg.Circle(view.ToSvg(c_W), 2.5, {{"class", "cog"}, {"fill", kObjectStroke}});
  }
  svg.Close();

  const double label_px = std::clamp(view.Length(0.13 * radius), 9.0, 15.0);
  const int n = static_cast<int>(object_W.size());
  svg.Open("g", {{"id", "vertex-labels"},
                 {"font-size", SvgNumber(label_px)},
                 {"fill", kObjectStroke},
                 {"text-anchor", "middle"},
                 {"dominant-baseline", "central"}});
  for (int i = 0; i < n; ++i)
    svg.Text(view.ToSvg(c_W + (object_W[i] - c_W) * kVertexLabelInset), "v" + std::to_string(i),
             {{"class", "vertex-label"}, {"data-vertex", std::to_string(i)}});
  svg.Close();
  svg.Open("g", {{"id", "edge-labels"},
                 {"font-size", SvgNumber(label_px * 0.9)},
                 {"font-style", "italic"},
                 {"fill", kEdgeLabel},
                 {"text-anchor", "middle"},
                 {"dominant-baseline", "central"}});
  for (int i = 0; i < n; ++i) {
    const Vec2 a = object_W[i], b = object_W[(i + 1) % n];
    const Vec2 along = geometry::Normalized(b - a);
    const Vec2 inward{-along.y, along.x};  // counter-clockwise outline: the interior is on the left
    svg.Text(view.ToSvg((a + b) * 0.5 + inward * (kEdgeLabelInset * radius)),
             "e" + std::to_string(i), {{"class", "edge-label"}, {"data-edge", std::to_string(i)}});
  }
  svg.Close();

  const double head = std::clamp(view.Length(0.08 * radius), 5.0, 10.0);
  svg.Open("g",
           {{"id", "forces"}, {"stroke", kContact}, {"fill", kContact}, {"stroke-width", "2"}});
  for (std::size_t k = 0; k < grasp.contacts.size(); ++k) {
    if (!(grasp.forces[k] > kDrawnForce)) continue;
    const contact::Contact& c = grasp.contacts[k];
    svg.Arrow(view.ToSvg(c.p_WC), view.ToSvg(c.p_WC + c.n_C_W * (force_scale * grasp.forces[k])),
              head, head * 0.7,
              {{"class", "force"},
               {"data-contact", std::to_string(k)},
               {"data-force", base::ShortestDouble(grasp.forces[k])}});
  }
  svg.Close();
  svg.Open("g",
           {{"id", "contacts"}, {"fill", kContact}, {"stroke", "white"}, {"stroke-width", "0.8"}});
  for (std::size_t k = 0; k < grasp.contacts.size(); ++k) {
    const contact::Contact& c = grasp.contacts[k];
    svg.Circle(view.ToSvg(c.p_WC), 3.5,
               {{"class", "contact"},
                {"data-contact", std::to_string(k)},
                {"data-hand-polygon", std::to_string(c.hand_polygon)},
                {"data-kind", std::string(contact::ToString(c.kind))},
                {"data-object-feature", std::to_string(c.object_feature)},
                {"data-hand-feature", std::to_string(c.hand_feature)}});
  }
  svg.Close();

  // The legend: the arrow scale with a reference arrow, and the colours.
  const double y0 = view.top + view.Length(hi.y - lo.y) + kMarginPx;
  svg.Open("g", {{"id", "legend"}, {"font-size", "12"}});
  const double reference = NiceBelow(std::max(1e-300, 120.0 / view.Length(force_scale)));
  const double ref_px = view.Length(force_scale * reference);
  svg.Text({kMarginPx, y0 + 12.0},
           "force arrows: " + ScaleText(force_scale) + " length units per |g_ext|",
           {{"class", "legend-scale"}});
  svg.Arrow({kMarginPx, y0 + kLinePx + 12.0}, {kMarginPx + ref_px, y0 + kLinePx + 12.0}, head,
            head * 0.7,
            {{"class", "legend-arrow"},
             {"data-force", base::ShortestDouble(reference)},
             {"stroke", kContact},
             {"fill", kContact},
             {"stroke-width", "2"}});
  svg.Text({kMarginPx + ref_px + 8.0, y0 + kLinePx + 16.0}, ScaleText(reference) + " |g_ext|",
           {{"class", "legend-reference"}});
  const double key_y = y0 + 2 * kLinePx + 14.0;
  double x = kMarginPx;
  const std::pair<const char*, const char*> keys[] = {{kPalmFill, "palm"},
                                                      {kLinkFill, "finger links"},
                                                      {kObjectFill, "object (vN vertex, eN edge)"},
                                                      {kContact, "contact point"}};
  for (const auto& [fill, text] : keys) {
    svg.Rect({x, key_y - 10.0}, 12.0, 12.0, {{"fill", fill}, {"stroke", kHandStroke}});
    svg.Text({x + 16.0, key_y}, text, {{"class", "legend-key"}});
    x += 30.0 + 6.6 * std::string_view(text).size();
  }
  svg.Close();
  return svg.Finish();
}

}  // namespace regrasp::formats
