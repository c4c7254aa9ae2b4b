// Tests for regrasp/contact/contact_finder.h.
//
// 1. Hand-worked cases, one configuration each, enumerated the way Box2D enumerates its collision
//    tests: flush edges, vertex on vertex, touching-not-overlapping, just inside / just outside
//    epsilon, beyond an edge's end, separated, far away, more vertices than Box2D's 8.
// 2. Randomised agreement with an exact brute-force reference of the definition in the header
//    (reference_contacts.h, CGAL Epeck), per object class (7) and per configuration (epsilon
//    0.05 or 2, scale 1, 1e3 or 1e-3, scene near or far from the origin), over five pose
//    families that concentrate samples where contacts are decided. Fixed seeds.
//
// Tolerances: positions and gaps are compared to 1e-9 times the scene scale (1, 1e3 or 1e-3),
// normals to 1e-9 (unit length to 1e-12). Samples the double-precision finder cannot be held to
// (the exact answer changes within 1e-9 * scale, see reference_contacts.h) are skipped and
// counted; fewer than 1 % may be.
#include "regrasp/contact/contact_finder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "reference_contacts.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/geometry/vec2.h"

namespace regrasp::contact {
namespace {

using exact_reference::Ambiguity;
using exact_reference::ReferenceContacts;
using exact_reference::ReferenceResult;
using exact_reference::ReferenceSeparation;
using geometry::ConvexPolygon;
using geometry::kPi;
using geometry::Pose2;
using geometry::Rotation2;
using geometry::Vec2;

constexpr double kPosTol = 1e-9;     // times the scene scale
constexpr double kNormalTol = 1e-9;  // dimensionless
constexpr double kUnitTol = 1e-12;   // | |n| - 1 |

using Key = std::tuple<int, int, int, int>;  // (hand_polygon, kind, object_feature, hand_feature)
Key KeyOf(const Contact& c) {
  return {c.hand_polygon, static_cast<int>(c.kind), c.object_feature, c.hand_feature};
}
Key KeyOf(const exact_reference::ReferenceContact& c) {
  return {c.hand_polygon, static_cast<int>(c.kind), c.object_feature, c.hand_feature};
}
Key VE(int hand_polygon, int object_vertex, int hand_edge) {
  return {hand_polygon, static_cast<int>(ContactKind::kVertexEdge), object_vertex, hand_edge};
}
Key EV(int hand_polygon, int object_edge, int hand_vertex) {
  return {hand_polygon, static_cast<int>(ContactKind::kEdgeVertex), object_edge, hand_vertex};
}
std::vector<Key> Keys(const std::vector<Contact>& contacts) {
  std::vector<Key> k;
  for (const Contact& c : contacts) k.push_back(KeyOf(c));
  return k;
}

std::string KeyString(const Key& k) {
  std::ostringstream os;
  os << "{P" << std::get<0>(k) << " " << (std::get<1>(k) == 0 ? "vertex_edge" : "edge_vertex")
     << " obj " << std::get<2>(k) << " hand " << std::get<3>(k) << "}";
  return os.str();
}
template <class Range>
std::string KeysString(const Range& keys) {
  std::string s = "[";
  for (const Key& k : keys) {
    if (s.size() > 1) s += ", ";
    s += KeyString(k);
  }
  return s + "]";
}

std::vector<Vec2> Regular(int sides, double circumradius) {
  std::vector<Vec2> v;
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * kPi * k / sides;
    v.emplace_back(circumradius * std::cos(a), circumradius * std::sin(a));
  }
  return v;
}

std::vector<Vec2> Scaled(std::vector<Vec2> v, double s) {
  for (Vec2& p : v) p = p * s;
  return v;
}

const std::vector<Vec2> kPalm = {{-50, -10}, {50, -10}, {50, 0}, {-50, 0}};  // thesis palm, P
const std::vector<Vec2> kLink = {{0, -3}, {60, -3}, {60, 3}, {0, 3}};        // thesis link, L
const std::vector<Vec2> kSquare = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};

// A 10-vertex convex hand polygon: points of an ellipse (semi-axes 20 and 12) at uneven angles.
std::vector<Vec2> TenGon() {
  const double jitter_deg[10] = {0, 5, -4, 7, -6, 3, -2, 6, -5, 4};
  std::vector<Vec2> v;
  for (int k = 0; k < 10; ++k) {
    const double a = geometry::DegToRad(36.0 * k + jitter_deg[k]);
    v.emplace_back(20.0 * std::cos(a), 12.0 * std::sin(a));
  }
  return v;
}

struct ObjectClass {
  const char* name;
  std::vector<Vec2> vertices;  // O frame, CCW
};

// Every edge of every polygon here is longer than 4 = 2 * the large epsilon, so no candidate
// can belong to two vertex-vertex groups (a case the definition does not cover).
const std::vector<ObjectClass>& ObjectClasses() {
  static const std::vector<ObjectClass> classes = {
      {"triangle", {{-12, -8}, {14, -6}, {1, 13}}},
      {"square", kSquare},
      {"heptagon", Regular(7, 22.0)},
      {"hexagon", {{-15, -10}, {5, -14}, {18, -3}, {14, 10}, {-2, 15}, {-17, 4}}},
      {"sliver", {{-35, -0.3}, {2, -2.4}, {35, 0.4}, {-1, 2.3}}},  // 8-degree tips
      {"dodecagon", Regular(12, 22.0)},
      {"gon32", Regular(32, 22.0)},
  };
  return classes;
}

// ---------------------------------------------------------------------------------------------
// Hand-worked cases.

ContactFinder PalmFinder(const std::vector<Vec2>& object, double epsilon = 0.05) {
  return ContactFinder(ConvexPolygon(object), {ConvexPolygon(kPalm)}, ContactOptions{epsilon});
}

// Runs the finder and the exact reference on one configuration and expects both to give `want`
// (so each hand-worked case checks the reference as well). Returns the finder's contacts, or
// nothing when the count is wrong (callers index into the result).
std::vector<Contact> FindChecked(const ContactFinder& finder, const Pose2& X_WO,
                                 const std::vector<Pose2>& X_WH, const std::vector<Key>& want) {
  const std::vector<Vec2> object_W = finder.object().Transformed(X_WO);
  std::vector<std::vector<Vec2>> hands_W;
  for (size_t k = 0; k < X_WH.size(); ++k) {
    hands_W.push_back(finder.hand_polygons()[k].Transformed(X_WH[k]));
  }
  const auto ref = ReferenceContacts(object_W, hands_W, finder.options().epsilon, 0.0);
  std::vector<Key> ref_keys;
  for (const auto& c : ref.contacts) ref_keys.push_back(KeyOf(c));
  EXPECT_EQ(KeysString(ref_keys), KeysString(want)) << "exact reference";
  std::vector<Contact> got = finder.Find(X_WO, X_WH);
  EXPECT_EQ(KeysString(Keys(got)), KeysString(want)) << "ContactFinder";
  if (got.size() != want.size()) return {};
  return got;
}

std::vector<Contact> FindOnPalm(const ContactFinder& finder, const Pose2& X_WO,
                                const std::vector<Key>& want) {
  return FindChecked(finder, X_WO, {Pose2()}, want);
}

void ExpectVec(const Vec2& got, const Vec2& want, double tol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
}

// The finder keeps what it was built with.
TEST(ContactFinderTest, KeepsItsDefinition) {
  const ContactFinder finder = PalmFinder(kSquare, 0.125);
  EXPECT_EQ(finder.options().epsilon, 0.125);
  EXPECT_EQ(finder.object(), ConvexPolygon(kSquare));
  ASSERT_EQ(finder.hand_polygons().size(), 1u);
  EXPECT_EQ(finder.hand_polygons()[0], ConvexPolygon(kPalm));
}

// A square resting flush on the palm: exactly the two bottom vertices on the palm's top edge 2.
TEST(ContactFinderTest, SquareFlushOnPalmGivesTwoVertexEdgeContacts) {
  const auto contacts =
      FindOnPalm(PalmFinder(kSquare), Pose2({0, 10}, 0.0), {VE(0, 0, 2), VE(0, 1, 2)});
  ASSERT_EQ(contacts.size(), 2u);
  ExpectVec(contacts[0].p_WC, {-10, 0}, 1e-12);
  ExpectVec(contacts[1].p_WC, {10, 0}, 1e-12);
  for (const Contact& c : contacts) {
    ExpectVec(c.n_C_W, {0, 1}, 1e-12);
    EXPECT_NEAR(c.gap, 0.0, 1e-12);
  }
}

// The same at a 1e3 scale (epsilon 50): still exactly the two bottom vertices.
TEST(ContactFinderTest, SquareFlushOnPalmAtHugeScale) {
  const ContactFinder finder(ConvexPolygon(Scaled(kSquare, 1e3)),
                             {ConvexPolygon(Scaled(kPalm, 1e3))}, ContactOptions{50.0});
  const auto contacts = FindOnPalm(finder, Pose2({0, 1e4}, 0.0), {VE(0, 0, 2), VE(0, 1, 2)});
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_NEAR(contacts[0].gap, 0.0, 1e-9);
}

// The same at a 1e-3 scale (epsilon 5e-5): still exactly the two bottom vertices.
TEST(ContactFinderTest, SquareFlushOnPalmAtTinyScale) {
  const ContactFinder finder(ConvexPolygon(Scaled(kSquare, 1e-3)),
                             {ConvexPolygon(Scaled(kPalm, 1e-3))}, ContactOptions{5e-5});
  const auto contacts = FindOnPalm(finder, Pose2({0, 1e-2}, 0.0), {VE(0, 0, 2), VE(0, 1, 2)});
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_NEAR(contacts[0].gap, 0.0, 1e-15);
}

// A square overhanging the palm's end: its vertex on the palm edge, the palm corner on its edge.
TEST(ContactFinderTest, OverhangingSquareGivesVertexEdgeAndEdgeVertex) {
  const auto contacts =
      FindOnPalm(PalmFinder(kSquare), Pose2({55, 10}, 0.0), {VE(0, 0, 2), EV(0, 0, 2)});
  ASSERT_EQ(contacts.size(), 2u);
  ExpectVec(contacts[0].p_WC, {45, 0}, 1e-12);
  ExpectVec(contacts[1].p_WC, {50, 0}, 1e-12);
  ExpectVec(contacts[0].n_C_W, {0, 1}, 1e-12);  // the palm top edge's outward normal
  ExpectVec(contacts[1].n_C_W, {0, 1}, 1e-12);  // the square bottom edge's inward normal
}

// A square sunk 0.03 (< epsilon) into the palm: two contacts with gap -0.03.
TEST(ContactFinderTest, ShallowPenetrationGivesNegativeGaps) {
  const auto contacts =
      FindOnPalm(PalmFinder(kSquare), Pose2({0, 9.97}, 0.0), {VE(0, 0, 2), VE(0, 1, 2)});
  ASSERT_EQ(contacts.size(), 2u);
  for (const Contact& c : contacts) EXPECT_NEAR(c.gap, 9.97 - 10.0, 1e-12);
}

// A square sunk 0.3 (> epsilon) gives no contacts; MaxPenetration reports 0.3 (0 when clear).
TEST(ContactFinderTest, DeepPenetrationGivesNoContactsButMaxPenetration) {
  // Its bottom vertices are 0.3 from every palm edge, farther than epsilon.
  const ConvexPolygon square(kSquare);
  const std::vector<ConvexPolygon> hand = {ConvexPolygon(kPalm)};
  const ContactFinder finder(square, hand, ContactOptions{0.05});
  const Pose2 X_WO({0, 9.7}, 0.0);
  const std::vector<Pose2> X_WH = {Pose2()};
  FindChecked(finder, X_WO, X_WH, {});
  EXPECT_NEAR(MaxPenetration(square, X_WO, hand, X_WH), 0.3, 1e-12);
  EXPECT_EQ(MaxPenetration(square, Pose2({0, 10.5}, 0.0), hand, X_WH), 0.0);
}

// Object vertex exactly on the palm corner gives one contact, chosen by the tie rule.
TEST(ContactFinderTest, VertexExactlyOnPalmCornerGivesOneContactByTieRule) {
  // Axis-aligned: all four separating-axis values are exactly 0, so the tie rule keeps
  // kVertexEdge on the lower hand edge (1, the palm's right side).
  const auto contacts = FindOnPalm(PalmFinder(kSquare), Pose2({60, 10}, 0.0), {VE(0, 0, 1)});
  ASSERT_EQ(contacts.size(), 1u);
  ExpectVec(contacts[0].p_WC, {50, 0}, 1e-12);
  ExpectVec(contacts[0].n_C_W, {1, 0}, 1e-12);
  EXPECT_NEAR(contacts[0].gap, 0.0, 1e-12);
}

// A corner tie at palm vertex 0 goes to hand edge 0, the lower index, not the previous edge 3.
TEST(ContactFinderTest, CornerTieAtVertexZeroGoesToEdgeZero) {
  // Square vertex 2 on the palm's bottom-left corner; all four values are exactly 0.
  const auto contacts = FindOnPalm(PalmFinder(kSquare), Pose2({-60, -20}, 0.0), {VE(0, 2, 0)});
  ASSERT_EQ(contacts.size(), 1u);
  ExpectVec(contacts[0].p_WC, {-50, -10}, 1e-12);
  ExpectVec(contacts[0].n_C_W, {0, -1}, 1e-12);
}

// A vertex 0.02 above the palm corner gives one contact, on the edge that separates most.
TEST(ContactFinderTest, VertexNearPalmCornerGivesOneContactOfLargestSeparation) {
  // Square turned 0.3 rad: the palm top edge separates by 0.02, the square's left edge by
  // 0.0059, the other two lines are negative.
  const Rotation2 R(0.3);
  const Vec2 p_WV{50.0, 0.02};  // where object vertex 0 = (-10, -10) goes
  const auto contacts =
      FindOnPalm(PalmFinder(kSquare), Pose2(p_WV - R * kSquare[0], R), {VE(0, 0, 2)});
  ASSERT_EQ(contacts.size(), 1u);
  ExpectVec(contacts[0].p_WC, p_WV, 1e-12);
  ExpectVec(contacts[0].n_C_W, {0, 1}, 1e-12);
  EXPECT_NEAR(contacts[0].gap, 0.02, 1e-12);
}

// A square standing on one vertex (45 degrees) touching the palm top at gap 0: one contact.
TEST(ContactFinderTest, SquareOnItsVertexTouchingGivesOneContact) {
  const auto contacts =
      FindOnPalm(PalmFinder(kSquare), Pose2({0, 10 * std::sqrt(2.0)}, kPi / 4), {VE(0, 0, 2)});
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_NEAR(contacts[0].gap, 0.0, 1e-12);
  ExpectVec(contacts[0].n_C_W, {0, 1}, 1e-12);
}

const std::vector<Vec2> kDownTriangle = {{0, 0}, {10, 17}, {-10, 17}};  // vertex 0 points down

// A vertex 0.049 above the palm with epsilon 0.05 is a contact, 0.051 is not; the same below.
TEST(ContactFinderTest, EpsilonBoundary) {
  const ContactFinder finder = PalmFinder(kDownTriangle, 0.05);
  const auto above = FindOnPalm(finder, Pose2({0, 0.049}, 0.0), {VE(0, 0, 2)});
  ASSERT_EQ(above.size(), 1u);
  EXPECT_NEAR(above[0].gap, 0.049, 1e-12);
  FindOnPalm(finder, Pose2({0, 0.051}, 0.0), {});
  const auto below = FindOnPalm(finder, Pose2({0, -0.049}, 0.0), {VE(0, 0, 2)});
  ASSERT_EQ(below.size(), 1u);
  EXPECT_NEAR(below[0].gap, -0.049, 1e-12);
  FindOnPalm(finder, Pose2({0, -0.051}, 0.0), {});
}

// A vertex exactly epsilon (the same double) above the palm is not a contact: the test is strict.
TEST(ContactFinderTest, DistanceExactlyEpsilonIsNotAContact) {
  FindOnPalm(PalmFinder(kDownTriangle, 0.05), Pose2({0, 0.05}, 0.0), {});
  FindOnPalm(PalmFinder(kDownTriangle, 0.05), Pose2({0, std::nextafter(0.05, 0.0)}, 0.0),
             {VE(0, 0, 2)});
}

// A vertex 0.01 from the top edge's line but 0.08 beyond its end is not a contact.
TEST(ContactFinderTest, VertexBeyondEdgeEndIsNotAContact) {
  // 0.0806 from the segment; the palm corner is 0.074 and more from the triangle's edges.
  FindOnPalm(PalmFinder(kDownTriangle), Pose2({50.08, 0.01}, 0.0), {});
}

// A vertex 0.03 beyond the edge end (0.032 from the corner) gives one edge_vertex contact.
TEST(ContactFinderTest, VertexJustBeyondEdgeEndIsAnEdgeVertexContact) {
  // A vertex-vertex group: the largest separating-axis value (0.031) is the triangle's edge 2
  // against the palm corner, more than the palm top edge's 0.01.
  const auto contacts =
      FindOnPalm(PalmFinder(kDownTriangle), Pose2({50.03, 0.01}, 0.0), {EV(0, 2, 2)});
  ASSERT_EQ(contacts.size(), 1u);
  ExpectVec(contacts[0].p_WC, {50, 0}, 1e-12);
  ExpectVec(contacts[0].n_C_W, Vec2(17, 10) / std::hypot(17.0, 10.0), 1e-12);
}

// A polygon 1.0 above the palm, and one far away (the pruning path), give no contacts.
TEST(ContactFinderTest, SeparatedGivesNone) {
  const ContactFinder heptagon = PalmFinder(Regular(7, 22.0));
  // Edge 0's outward normal is at pi/7; turning by -pi/2 - pi/7 points it down.
  FindOnPalm(heptagon, Pose2({0, 22.0 * std::cos(kPi / 7) + 1.0}, -kPi / 2 - kPi / 7), {});
  FindOnPalm(PalmFinder(kSquare), Pose2({0, 11.0}, 0.0), {});
  FindOnPalm(heptagon, Pose2({1e4, -3e4}, 1.0), {});
}

// A 12-gon (more than Box2D's 8 vertices) touching a finger reports vertex 9 on link edge 2.
TEST(ContactFinderTest, DodecagonTouchingFingerReportsItsVertex) {
  // Vertex 9 at gap 0.01 from the vertical finger's left face; hand polygon 1.
  const ContactFinder finder(ConvexPolygon(Regular(12, 22.0)),
                             {ConvexPolygon(kPalm), ConvexPolygon(kLink)}, ContactOptions{0.05});
  const std::vector<Pose2> X_WH = {Pose2(), Pose2({35, 0}, kPi / 2)};  // left face at x = 32
  // Turning by +90 degrees takes vertex 9 (at 270 degrees) to angle 0: (22, 0) from the centre.
  const Pose2 X_WO({32.0 - 0.01 - 22.0, 30.0}, kPi / 2);
  const auto contacts = FindChecked(finder, X_WO, X_WH, {VE(1, 9, 2)});
  ASSERT_EQ(contacts.size(), 1u);
  ExpectVec(contacts[0].p_WC, {31.99, 30.0}, 1e-12);
  ExpectVec(contacts[0].n_C_W, {-1, 0}, 1e-12);
  EXPECT_NEAR(contacts[0].gap, 0.01, 1e-12);
}

// The same for a 32-gon: vertex 20 at gap 0.02 from the finger's left face.
TEST(ContactFinderTest, Gon32TouchingFingerReportsItsVertex) {
  const ContactFinder finder(ConvexPolygon(Regular(32, 22.0)),
                             {ConvexPolygon(kPalm), ConvexPolygon(kLink)}, ContactOptions{0.05});
  const std::vector<Pose2> X_WH = {Pose2(), Pose2({35, 0}, kPi / 2)};
  const Pose2 X_WO({32.0 - 0.02 - 22.0, 30.0}, -2.0 * kPi * 20 / 32);  // vertex 20 -> angle 0
  const auto contacts = FindChecked(finder, X_WO, X_WH, {VE(1, 20, 2)});
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_NEAR(contacts[0].gap, 0.02, 1e-12);
}

// A fingertip flush on a square's top edge gives two edge_vertex contacts, normal (0, -1).
TEST(ContactFinderTest, FingerTipFlushOnObjectEdgeGivesTwoEdgeVertexContacts) {
  // The square rests on the palm (two palm contacts); link vertices 1 and 2 lie on object edge 2.
  const ContactFinder finder(ConvexPolygon(kSquare), {ConvexPolygon(kPalm), ConvexPolygon(kLink)},
                             ContactOptions{0.05});
  const std::vector<Pose2> X_WH = {Pose2(), Pose2({0, 80}, -kPi / 2)};  // tip face at y = 20
  const auto contacts = FindChecked(finder, Pose2({0, 10}, 0.0), X_WH,
                                    {VE(0, 0, 2), VE(0, 1, 2), EV(1, 2, 1), EV(1, 2, 2)});
  ASSERT_EQ(contacts.size(), 4u);
  ExpectVec(contacts[2].p_WC, {-3, 20}, 1e-12);
  ExpectVec(contacts[3].p_WC, {3, 20}, 1e-12);
  for (int i = 2; i < 4; ++i) {
    ExpectVec(contacts[i].n_C_W, {0, -1}, 1e-12);
    EXPECT_NEAR(contacts[i].gap, 0.0, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Randomised agreement with the exact reference.

// Own uniform mapping from mt19937_64 (std::uniform_real_distribution differs between
// standard libraries): 53 random bits to [0, 1).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double U01() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double U(double lo, double hi) { return lo + (hi - lo) * U01(); }
  int Index(int n) { return std::min(n - 1, static_cast<int>(U01() * n)); }
  double Angle() { return U(-kPi, kPi); }

 private:
  std::mt19937_64 g_;
};

double AngleOf(const Vec2& v) { return std::atan2(v.y, v.x); }
Vec2 Unit(const Vec2& v) { return v / std::hypot(v.x, v.y); }
Vec2 OutwardNormal(const std::vector<Vec2>& p, int e) {
  const Vec2 d = p[(e + 1) % p.size()] - p[e];
  return Unit({d.y, -d.x});
}
// Interior angle (radians, in (0, pi)) at vertex i of a CCW convex polygon.
double InteriorAngle(const std::vector<Vec2>& p, int i) {
  const int n = static_cast<int>(p.size());
  const Vec2 a = p[(i + 1) % n] - p[i];
  const Vec2 b = p[(i + n - 1) % n] - p[i];
  return std::atan2(geometry::Cross(a, b), geometry::Dot(a, b));
}
Vec2 Centroid(const std::vector<Vec2>& p) {
  Vec2 c;
  for (const Vec2& v : p) c += v;
  return c / static_cast<double>(p.size());
}
double RadiusAbout(const std::vector<Vec2>& p, const Vec2& c) {
  double r = 0.0;
  for (const Vec2& v : p) r = std::max(r, geometry::Distance(v, c));
  return r;
}

struct Config {
  const char* name;
  double epsilon;
  double scale;
  int samples;
  /// X_WS: the whole scene (hand and object) is built in a frame S and then placed by this pose.
  Pose2 X_WS = Pose2();
};

// Base: the thesis epsilon at scale 1 (10,000 samples); then a large epsilon, the huge and tiny
// scales (the same families, everything scaled, epsilon too) and the base scene moved far from
// the origin and turned (palm no longer at the identity, coordinates ~3e4) on fewer samples.
const Config kConfigs[] = {
    {"base", 0.05, 1.0, 10000},
    {"large_epsilon", 2.0, 1.0, 3000},
    {"huge_scale", 0.05e3, 1e3, 3000},
    {"tiny_scale", 0.05e-3, 1e-3, 3000},
    {"far_from_origin", 0.05, 1.0, 3000, Pose2({3e4, -2e4}, 0.7)},
};

enum Family {
  kUniform,
  kVertexOnVertex,
  kTouching,
  kNearParallel,
  kHandVertexOnEdge,
  kNumFamilies
};
const char* const kFamilyNames[] = {"uniform", "vertex_on_vertex", "touching", "near_parallel",
                                    "hand_vertex_on_edge"};

struct Sample {
  int index = 0;
  Family family = kUniform;
  Pose2 X_WO;
  std::vector<Pose2> X_WH;
};

// Builds samples of one object class in one configuration. Hand polygons (scene frame S): 0 the
// thesis palm at the identity, 1 a finger link at a random pose on the palm, 2 the 10-gon anywhere.
class SampleGenerator {
 public:
  SampleGenerator(const ConvexPolygon& object, const std::vector<ConvexPolygon>& hands,
                  const Config& config, std::uint64_t seed)
      : object_(object), hands_(hands), cfg_(config), rng_(seed) {}

  Sample Next(int index) {
    Sample s;
    s.index = index;
    s.family = static_cast<Family>(index % kNumFamilies);
    for (int attempt = 0;; ++attempt) {
      if (attempt % 50 == 0) NewHand(s);
      if (Place(s)) {
        s.X_WO = cfg_.X_WS * s.X_WO;
        for (Pose2& X : s.X_WH) X = cfg_.X_WS * X;
        return s;
      }
      if (attempt > 5000) {
        ADD_FAILURE() << "could not place sample " << index << " of family "
                      << kFamilyNames[s.family];
        return s;
      }
    }
  }

 private:
  double S() const { return cfg_.scale; }
  double Eps() const { return cfg_.epsilon; }

  void NewHand(Sample& s) {
    s.X_WH = {Pose2(), Pose2({S() * rng_.U(-45, 45), 0.0}, rng_.U(0.15, kPi - 0.15)),
              Pose2({S() * rng_.U(-70, 70), S() * rng_.U(15, 90)}, rng_.Angle())};
    hands_W_.clear();
    for (size_t k = 0; k < hands_.size(); ++k) hands_W_.push_back(hands_[k].Transformed(s.X_WH[k]));
  }

  // The object at X_WO overlaps no hand polygon deeper than `depth`.
  bool Clear(const Pose2& X_WO, double depth) const {
    const auto O = object_.Transformed(X_WO);
    for (const auto& H : hands_W_) {
      if (ReferenceSeparation(O, H) < -depth) return false;
    }
    return true;
  }

  bool Place(Sample& s) {
    const auto& O = object_.vertices();
    const int n = object_.size();
    const int k = rng_.Index(static_cast<int>(hands_W_.size()));
    const auto& H = hands_W_[k];
    const int m = static_cast<int>(H.size());
    switch (s.family) {
      case kUniform: {  // anywhere in a box around polygon k's bounding circle
        const Vec2 c = Centroid(H);
        const double r = RadiusAbout(H, c) + object_.BoundingRadius() + 2.0 * Eps();
        s.X_WO = Pose2(c + Vec2(rng_.U(-r, r), rng_.U(-r, r)), rng_.Angle());
        return true;
      }
      case kVertexOnVertex: {  // object vertex i on hand vertex j, exactly or within epsilon
        const int i = rng_.Index(n), j = rng_.Index(m);
        // Exactly coincident vertices are rare on purpose: when two of the four lines through
        // the common point separate the polygons, their separating-axis values tie at 0 and the
        // double-precision answer is round-off (skipped as near_tie; the exact tie rule is
        // tested by hand above).
        const bool exact = rng_.U01() < 0.03;
        const double r = exact ? 0.0 : Eps() * rng_.U01();
        const double phi = rng_.Angle();
        const Vec2 target = H[j] + Vec2(std::cos(phi), std::sin(phi)) * r;
        const bool want_clear = rng_.U01() < 0.5;
        for (int t = 0; t < 20; ++t) {
          const Rotation2 R(rng_.Angle());
          s.X_WO = Pose2(target - R * O[i], R);
          if (!want_clear || Clear(s.X_WO, 0.5 * Eps())) break;
        }
        return true;
      }
      case kTouching: {  // object vertex i just outside hand edge e, no overlap deeper than eps
        const int i = rng_.Index(n), e = rng_.Index(m);
        const Vec2 a = H[e], d = Unit(H[(e + 1) % m] - a), nh = OutwardNormal(H, e);
        // A uniformly random orientation among those that keep the object's wedge at vertex i
        // (hence the whole object) outside edge e's line.
        const double phi = InteriorAngle(O, i);
        const double edge_dir = AngleOf(nh) - kPi / 2 + rng_.U01() * (kPi - phi);
        const Rotation2 R(edge_dir - AngleOf(O[(i + 1) % n] - O[i]));
        const double len = geometry::Distance(H[(e + 1) % m], a);
        // Gap: uniform in [0, eps) mostly; also just inside eps and (beyond the family's brief,
        // to catch boundary and pruning errors) just outside it, by 1e-7..1e-1 relative.
        const double u = rng_.U01();
        const double rel = std::pow(10.0, rng_.U(-7.0, -1.0));
        const double gap = u < 0.7 ? Eps() * rng_.U01() : Eps() * (u < 0.9 ? 1.0 - rel : 1.0 + rel);
        const Vec2 target = a + d * rng_.U(-2.0 * Eps(), len + 2.0 * Eps()) + nh * gap;
        s.X_WO = Pose2(target - R * O[i], R);
        return Clear(s.X_WO, Eps());
      }
      case kNearParallel: {  // object edge i antiparallel to hand edge e, off by [1e-9, 1e-2] rad
        const int i = rng_.Index(n), e = rng_.Index(m);
        const Vec2 a = H[e], d = Unit(H[(e + 1) % m] - a), nh = OutwardNormal(H, e);
        const Vec2 no = OutwardNormal(O, i);
        const double err = std::pow(10.0, rng_.U(-9.0, -2.0)) * (rng_.U01() < 0.5 ? -1.0 : 1.0);
        const Rotation2 R(AngleOf(-nh) - AngleOf(no) + err);
        const Vec2 mid = (O[i] + O[(i + 1) % n]) * 0.5;
        const double lo = geometry::Distance(O[(i + 1) % n], O[i]);
        const double lh = geometry::Distance(H[(e + 1) % m], a);
        const Vec2 target =
            a + d * rng_.U(-0.5 * lo, lh + 0.5 * lo) + nh * rng_.U(-0.5 * Eps(), Eps());
        s.X_WO = Pose2(target - R * mid, R);
        return true;
      }
      case kHandVertexOnEdge: {  // hand vertex j at gap [-eps/2, eps) from object edge i
        const int j = rng_.Index(m), i = rng_.Index(n);
        const Vec2 no = OutwardNormal(O, i);
        double normal_angle;
        if (rng_.U01() < 0.75) {  // orientations that keep the hand's wedge at j outside edge i
          const double phi = InteriorAngle(H, j);
          normal_angle = AngleOf(H[(j + 1) % m] - H[j]) + phi - kPi / 2 + rng_.U01() * (kPi - phi);
        } else {
          normal_angle = rng_.Angle();
        }
        const Rotation2 R(normal_angle - AngleOf(no));
        const Vec2 d = Unit(O[(i + 1) % n] - O[i]);
        const double lo = geometry::Distance(O[(i + 1) % n], O[i]);
        const Vec2 q_O = O[i] + d * rng_.U(-2.0 * Eps(), lo + 2.0 * Eps());
        const Vec2 n_W = R * no;
        const Vec2 target = H[j] - n_W * rng_.U(-0.5 * Eps(), Eps());
        s.X_WO = Pose2(target - R * q_O, R);
        return true;
      }
      case kNumFamilies:
        break;
    }
    return false;
  }

  const ConvexPolygon& object_;
  const std::vector<ConvexPolygon>& hands_;
  Config cfg_;
  Rng rng_;
  std::vector<std::vector<Vec2>> hands_W_;
};

std::string PoseString(const Pose2& X) {
  std::ostringstream os;
  os.precision(17);
  os << "Pose2({" << X.translation().x << ", " << X.translation().y << "}, " << X.angle_rad()
     << ")";
  return os.str();
}

std::string PolygonString(const ConvexPolygon& p) {
  std::ostringstream os;
  os.precision(17);
  os << "{";
  for (int i = 0; i < p.size(); ++i) {
    os << (i ? ", " : "") << "{" << p.vertex(i).x << ", " << p.vertex(i).y << "}";
  }
  return os.str() + "}";
}

// Everything needed to rebuild a sample by hand.
std::string Repro(const ContactFinder& finder, const Sample& s, const ReferenceResult& ref,
                  const std::vector<Contact>& got) {
  std::ostringstream os;
  os.precision(17);
  os << "  sample " << s.index << " (family " << kFamilyNames[s.family] << "), epsilon "
     << finder.options().epsilon << "\n  object " << PolygonString(finder.object())
     << "\n  X_WO = " << PoseString(s.X_WO) << "\n";
  for (size_t k = 0; k < s.X_WH.size(); ++k) {
    os << "  hand " << k << " " << PolygonString(finder.hand_polygons()[k]) << "\n  X_WH[" << k
       << "] = " << PoseString(s.X_WH[k]) << "\n";
  }
  std::vector<Key> want;
  for (const auto& c : ref.contacts) want.push_back(KeyOf(c));
  os << "  expected " << KeysString(want) << "\n  got      " << KeysString(Keys(got)) << "\n";
  os << "  candidates:";
  for (const auto& c : ref.candidates) os << " " << KeyString(KeyOf(c)) << " gap " << c.gap;
  os << "\n";
  for (const auto& g : ref.groups) {
    os << "  vertex-vertex group P" << g.hand_polygon << " obj v" << g.object_vertex << " hand v"
       << g.hand_vertex << " values (hand edges, object edges) " << g.values[0] << " "
       << g.values[1] << " " << g.values[2] << " " << g.values[3] << " -> keeps member " << g.winner
       << "\n";
  }
  return os.str();
}

struct Stats {
  int samples = 0;
  int compared = 0;
  int skipped[4] = {0, 0, 0, 0};  // by Ambiguity
  int with_contacts = 0;
  int contacts = 0;
  int edge_vertex = 0;
  int groups = 0;
  int mismatched_sets = 0;
  int bad_fields = 0;
  int bad_penetration = 0;
  int per_family_contacts[kNumFamilies] = {0, 0, 0, 0, 0};
  int per_family_skipped[kNumFamilies] = {0, 0, 0, 0, 0};
};

class ReferenceAgreementTest : public ::testing::TestWithParam<std::tuple<int, int>> {};

// Over seeded samples the finder's contacts and MaxPenetration equal the exact reference's.
TEST_P(ReferenceAgreementTest, FinderMatchesExactReference) {
  // Compared as sets of (hand_polygon, kind, object_feature, hand_feature), then point, unit
  // normal and gap per contact; near-ambiguous samples are skipped and counted (< 1 % allowed).
  const auto [class_index, config_index] = GetParam();
  const ObjectClass& oc = ObjectClasses()[class_index];
  const Config& cfg = kConfigs[config_index];
  const double scale = cfg.scale;
  const ConvexPolygon object(Scaled(oc.vertices, scale));
  const std::vector<ConvexPolygon> hands = {ConvexPolygon(Scaled(kPalm, scale)),
                                            ConvexPolygon(Scaled(kLink, scale)),
                                            ConvexPolygon(Scaled(TenGon(), scale))};
  const ContactFinder finder(object, hands, ContactOptions{cfg.epsilon});
  const double tol = kPosTol * scale;
  SampleGenerator gen(object, hands, cfg, 0x5eed0000u + 16u * class_index + config_index);

  Stats st;
  int reported = 0;
  for (int index = 0; index < cfg.samples; ++index) {
    const Sample s = gen.Next(index);
    ++st.samples;
    const std::vector<Contact> got = finder.Find(s.X_WO, s.X_WH);
    const std::vector<Vec2> object_W = object.Transformed(s.X_WO);
    std::vector<std::vector<Vec2>> hands_W;
    for (size_t k = 0; k < hands.size(); ++k) hands_W.push_back(hands[k].Transformed(s.X_WH[k]));

    // MaxPenetration against the double-precision separating-axis value of each pair.
    double want_pen = 0.0;
    for (const auto& H : hands_W) want_pen = std::max(want_pen, -ReferenceSeparation(object_W, H));
    const double got_pen = MaxPenetration(object, s.X_WO, hands, s.X_WH);
    if (!(std::abs(got_pen - want_pen) <= tol)) {
      if (++st.bad_penetration <= 3) {
        ADD_FAILURE() << "MaxPenetration " << got_pen << " expected " << want_pen << "\n"
                      << PoseString(s.X_WO);
      }
    }

    const ReferenceResult ref = ReferenceContacts(object_W, hands_W, cfg.epsilon, tol);
    if (ref.ambiguity != Ambiguity::kNone) {
      ++st.skipped[static_cast<int>(ref.ambiguity)];
      ++st.per_family_skipped[s.family];
      continue;
    }
    ++st.compared;
    st.groups += static_cast<int>(ref.groups.size());
    st.contacts += static_cast<int>(ref.contacts.size());
    if (!ref.contacts.empty()) {
      ++st.with_contacts;
      ++st.per_family_contacts[s.family];
    }

    std::vector<Key> want_keys, got_keys = Keys(got);
    for (const auto& c : ref.contacts) {
      want_keys.push_back(KeyOf(c));
      if (c.kind == ContactKind::kEdgeVertex) ++st.edge_vertex;
    }
    const bool sorted_unique =
        std::adjacent_find(got_keys.begin(), got_keys.end(),
                           [](const Key& x, const Key& y) { return !(x < y); }) == got_keys.end();
    if (!sorted_unique || got_keys != want_keys) {
      ++st.mismatched_sets;
      if (++reported <= 3) {
        ADD_FAILURE() << oc.name << "/" << cfg.name << ": contact sets differ"
                      << (sorted_unique ? "" : " (finder output not sorted/unique)") << "\n"
                      << Repro(finder, s, ref, got);
      }
      continue;
    }
    for (size_t q = 0; q < got.size(); ++q) {
      const Contact& c = got[q];
      const auto& r = ref.contacts[q];
      const double norm = std::hypot(c.n_C_W.x, c.n_C_W.y);
      const bool ok =
          std::abs(c.p_WC.x - r.p_WC.x) <= tol && std::abs(c.p_WC.y - r.p_WC.y) <= tol &&
          std::abs(norm - 1.0) <= kUnitTol && std::abs(c.n_C_W.x - r.n_C_W.x) <= kNormalTol &&
          std::abs(c.n_C_W.y - r.n_C_W.y) <= kNormalTol && std::abs(c.gap - r.gap) <= tol;
      if (!ok) {
        ++st.bad_fields;
        if (++reported <= 3) {
          std::ostringstream os;
          os.precision(17);
          os << oc.name << "/" << cfg.name << ": contact " << KeyString(KeyOf(c)) << " got p "
             << c.p_WC.x << " " << c.p_WC.y << " n " << c.n_C_W.x << " " << c.n_C_W.y << " gap "
             << c.gap << "; expected p " << r.p_WC.x << " " << r.p_WC.y << " n " << r.n_C_W.x << " "
             << r.n_C_W.y << " gap " << r.gap << "\n"
             << Repro(finder, s, ref, got);
          ADD_FAILURE() << os.str();
        }
      }
    }
  }

  const int skipped = st.skipped[1] + st.skipped[2] + st.skipped[3];
  // Family counts are listed in Family order.
  auto per_family = [](const int* v) {
    std::string r;
    for (int f = 0; f < kNumFamilies; ++f) {
      if (f) r += '/';
      r += std::to_string(v[f]);
    }
    return r;
  };
  std::printf(
      "[  stats   ] %s/%s: %d samples, %d compared, skipped %d (near epsilon %d, near tie %d, "
      "shared group %d; by family %s), %d with contacts (by family %s), %d contacts "
      "(%d edge_vertex), %d vertex-vertex groups; mismatched sets %d, bad fields %d, "
      "bad MaxPenetration %d\n",
      oc.name, cfg.name, st.samples, st.compared, skipped, st.skipped[1], st.skipped[2],
      st.skipped[3], per_family(st.per_family_skipped).c_str(), st.with_contacts,
      per_family(st.per_family_contacts).c_str(), st.contacts, st.edge_vertex, st.groups,
      st.mismatched_sets, st.bad_fields, st.bad_penetration);
  EXPECT_EQ(st.mismatched_sets, 0);
  EXPECT_EQ(st.bad_fields, 0);
  EXPECT_EQ(st.bad_penetration, 0);
  EXPECT_LT(skipped, 0.01 * st.samples) << "too many ambiguous samples";
  // The generator must keep exercising the definition: contacts, edge_vertex contacts and
  // vertex-vertex groups in every run, contacts from every family but the uniform one.
  EXPECT_GT(st.with_contacts, st.samples / 4);
  EXPECT_GT(st.edge_vertex, st.samples / 20);
  EXPECT_GT(st.groups, st.samples / 40);
  for (int f = 1; f < kNumFamilies; ++f) {
    EXPECT_GT(st.per_family_contacts[f], st.samples / kNumFamilies / 4) << kFamilyNames[f];
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllClasses, ReferenceAgreementTest,
    ::testing::Combine(::testing::Range(0, static_cast<int>(ObjectClasses().size())),
                       ::testing::Range(0, static_cast<int>(std::size(kConfigs)))),
    [](const ::testing::TestParamInfo<std::tuple<int, int>>& info) {
      return std::string(ObjectClasses()[std::get<0>(info.param)].name) + "_" +
             kConfigs[std::get<1>(info.param)].name;
    });

// Find() is const and thread-safe: two threads calling it on one finder get the serial results.
TEST(ContactFinderTest, ConcurrentFindMatchesSerial) {
  const ConvexPolygon object(Regular(12, 22.0));
  const std::vector<ConvexPolygon> hands = {ConvexPolygon(kPalm), ConvexPolygon(kLink),
                                            ConvexPolygon(TenGon())};
  const ContactFinder finder(object, hands, ContactOptions{0.05});
  SampleGenerator gen(object, hands, kConfigs[0], 42);
  std::vector<Sample> samples;
  for (int i = 0; i < 400; ++i) samples.push_back(gen.Next(i));
  std::vector<std::vector<Contact>> serial;
  for (const Sample& s : samples) serial.push_back(finder.Find(s.X_WO, s.X_WH));
  std::vector<std::vector<Contact>> results[2];
  auto run = [&](int t) {
    for (const Sample& s : samples) results[t].push_back(finder.Find(s.X_WO, s.X_WH));
  };
  std::thread a(run, 0), b(run, 1);
  a.join();
  b.join();
  EXPECT_EQ(results[0], serial);
  EXPECT_EQ(results[1], serial);
}

}  // namespace
}  // namespace regrasp::contact
