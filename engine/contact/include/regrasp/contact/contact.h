// A contact between the object and one hand polygon (thesis §3.3-3.4, the contact information
// vector). Frictionless, so a contact is a point and a unit normal.
#pragma once

#include <cmath>
#include <string_view>
#include <tuple>

#include "regrasp/geometry/vec2.h"

namespace regrasp::contact {

enum class ContactKind {
  /// Case one: an object vertex on a hand edge.
  kVertexEdge,
  /// Case two: a hand vertex on an object edge.
  kEdgeVertex,
};

/// "vertex_edge" or "edge_vertex" (docs/formats.md §2).
std::string_view ToString(ContactKind kind);

struct Contact {
  /// Hand polygon number (palm = 0, links from 1).
  int hand_polygon = 0;
  ContactKind kind = ContactKind::kVertexEdge;
  /// Object vertex index (kVertexEdge) or object edge index (kEdgeVertex).
  int object_feature = 0;
  /// Hand edge index (kVertexEdge) or hand vertex index (kEdgeVertex), in that hand polygon's
  /// own vertex list.
  int hand_feature = 0;
  /// The contacting vertex (object vertex or hand vertex), world frame.
  geometry::Vec2 p_WC;
  /// Unit normal, world frame: the direction of the force the hand applies to the object,
  /// pointing into the object (the hand edge's outward normal for kVertexEdge, the object
  /// edge's inward normal for kEdgeVertex).
  geometry::Vec2 n_C_W;
  /// Signed distance of the contacting vertex from the edge's line, positive outside the edge's
  /// polygon (a gap), negative inside it (a penetration). |gap| < contact epsilon.
  double gap = 0.0;

  bool operator==(const Contact&) const = default;
};

/// A contact found within the contact epsilon is *touching* when |gap| <= kTouchingTolerance x
/// max(1, R), R the object's bounding radius (scene length unit): the pose solves close a kept
/// contact's gap to 1e-11 and a finger closed onto the object stops within a few ulps, so every
/// contact the mechanics made is touching, while one merely inside the epsilon band (apart by up
/// to epsilon) is not. Only touching contacts carry force (grasp condition, reported forces).
inline constexpr double kTouchingTolerance = 1e-9;
inline bool Touching(const Contact& c, double object_radius) {
  return std::abs(c.gap) <= kTouchingTolerance * (object_radius > 1.0 ? object_radius : 1.0);
}

/// Which features touch: (hand_polygon, kind, object_feature, hand_feature). The identity used
/// to compare, sort and index contacts (point, normal and gap left out).
using FeatureKey = std::tuple<int, int, int, int>;
inline FeatureKey Features(const Contact& c) {
  return {c.hand_polygon, static_cast<int>(c.kind), c.object_feature, c.hand_feature};
}

}  // namespace regrasp::contact
