// An independent, brute-force reference for the contact definition in
// regrasp/contact/contact_finder.h, evaluated with CGAL's exact arithmetic (Epeck). Test-only.
//
// The reference takes polygon vertices already expressed in the world frame W, in double: the
// caller makes them with geometry::ConvexPolygon::Transformed and the same Pose2 values it hands
// to ContactFinder::Find, so both sides start from bit-identical doubles. From there on every
// decision the definition makes is exact:
//  - "dist(V, segment E) < epsilon" is CGAL::squared_distance(Point_2, Segment_2) < epsilon^2 on
//    exact rationals (a double pre-filter with a 1e-7 relative margin, a million times the
//    round-off of the filter itself, only skips pairs that are certainly farther apart);
//  - "closer than epsilon" for two vertices is squared_distance(Point_2, Point_2) < epsilon^2;
//  - separating-axis values are signed distances c / |e| with c = cross(q - a, b - a) exact.
//    Within one edge the minimum over q is taken on c alone (same |e|); between edges the values
//    c1 / sqrt(L1) and c2 / sqrt(L2) (L = |e|^2) are compared without square roots, by sign first
//    and then by c1^2 * L2 against c2^2 * L1, all exact.
// It calls no engine function: only Vec2 arithmetic and CGAL.
//
// Samples the double-precision finder cannot be held to (the exact answer flips under round-off)
// are flagged instead of compared: a distance within `ambiguity_tolerance` of epsilon, or the two
// largest separating-axis values of a vertex-vertex group within `ambiguity_tolerance` of each
// other. A third flag marks configurations the definition is silent on: one candidate belonging
// to two vertex-vertex groups (possible only when some edge is shorter than 2 * epsilon).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/geometry/vec2.h"

namespace regrasp::contact::exact_reference {

enum class Ambiguity {
  kNone,
  /// Some vertex-segment or vertex-vertex distance is within the tolerance of epsilon.
  kNearEpsilon,
  /// The top two separating-axis values of a vertex-vertex group are within the tolerance.
  kNearTie,
  /// A candidate belongs to two vertex-vertex groups; the definition does not say what happens.
  kSharedGroup,
};

const char* ToString(Ambiguity ambiguity);

struct ReferenceContact {
  int hand_polygon = 0;
  ContactKind kind = ContactKind::kVertexEdge;
  int object_feature = 0;
  int hand_feature = 0;
  /// The contacting vertex, W (exactly the input double).
  geometry::Vec2 p_WC;
  /// Unit normal into the object, W (from the double edge vector, normalised in double).
  geometry::Vec2 n_C_W;
  /// Signed distance of p_WC from the edge's line, positive outside the edge's polygon
  /// (exact numerator and squared length, rounded to double, then one division and sqrt).
  double gap = 0.0;
};

/// One vertex-vertex group (object vertex v within epsilon of hand vertex h), for diagnostics.
struct ReferenceGroup {
  int hand_polygon = 0;
  int object_vertex = 0;
  int hand_vertex = 0;
  /// Separating-axis values (double approximations of the exact ones) of the four members, in
  /// the tie-break order: hand edges (lower index first), then object edges (lower index first).
  double values[4] = {0, 0, 0, 0};
  /// Index (0..3, same order) of the member the exact comparison keeps.
  int winner = 0;
};

struct ReferenceResult {
  /// The contacts of the definition, sorted by (hand_polygon, kind, object_feature,
  /// hand_feature) like ContactFinder::Find.
  std::vector<ReferenceContact> contacts;
  Ambiguity ambiguity = Ambiguity::kNone;
  /// What made the sample ambiguous (empty when it is not).
  std::string ambiguity_detail;
  std::vector<ReferenceGroup> groups;
  /// Every candidate of step 1 (before disambiguation), sorted, for diagnostics.
  std::vector<ReferenceContact> candidates;
};

/// The contacts of the definition for an object and hand polygons whose vertices are given in W
/// (convex, CCW). `ambiguity_tolerance` is absolute (scene length unit).
ReferenceResult ReferenceContacts(std::span<const geometry::Vec2> object_W,
                                  std::span<const std::vector<geometry::Vec2>> hands_W,
                                  double epsilon, double ambiguity_tolerance);

/// Separating-axis value of two convex CCW polygons (same frame) in plain double: the largest,
/// over the edges of both, of the smallest signed distance of the other's vertices. Independent
/// of geometry::Separation; used to build samples and to check MaxPenetration.
double ReferenceSeparation(std::span<const geometry::Vec2> a, std::span<const geometry::Vec2> b);

/// Distance from p to the closed segment [a, b] in plain double (independent of the engine's).
double ReferencePointSegmentDistance(const geometry::Vec2& p, const geometry::Vec2& a,
                                     const geometry::Vec2& b);

}  // namespace regrasp::contact::exact_reference
