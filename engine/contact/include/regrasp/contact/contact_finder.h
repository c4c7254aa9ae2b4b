// Contact detection between the object and every hand polygon (thesis §3.3).
//
// Definition (what Find() returns; tests/contact/contact_finder_test.cc holds it to an exact
// brute-force reference):
//  1. Candidates: every object vertex V and hand edge E with dist(V, segment E) < epsilon
//     (case one, kVertexEdge), and every hand vertex V and object edge E with
//     dist(V, segment E) < epsilon (case two, kEdgeVertex).
//  2. Point-to-point disambiguation (§3.3, Fig. 3.5): wherever an object vertex v and a hand
//     vertex h are closer than epsilon, the four candidates that pair v with h's two edges or h
//     with v's two edges are replaced by exactly one: the candidate whose edge has the largest
//     separating-axis value (geometry::EdgeSeparation of the whole other polygon from that
//     edge's line). This is the thesis' region rule (it picks the object line the hand vertex
//     is most outside of) made symmetric in object and hand. Ties go to kVertexEdge, then to
//     the lower edge index. When groups overlap (an edge shorter than 2 epsilon), every member
//     of every group is removed first and then every group's choice is added back, so the
//     result does not depend on the order the groups are visited.
//  Distances are measured on the true polygons (Box2D's skin radius plays no part).
//
// Box2D (b2Distance, GJK) prunes polygon pairs farther apart than epsilon; the feature tests
// then run in double precision on the pairs that remain. Polygons with more than Box2D's
// 8 vertices are split into convex pieces for the pruning. No Box2D type leaves this layer.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::contact {

struct ContactOptions {
  /// Distance under which two features are in contact (scene length unit). > 0.
  double epsilon = 0.05;
};

/// Finds contacts for one object and a fixed set of hand polygons at any poses. Build it once
/// per scene; Find() is const and may be called from several threads at once.
class ContactFinder {
 public:
  ContactFinder(geometry::ConvexPolygon object, std::vector<geometry::ConvexPolygon> hand_polygons,
                ContactOptions options = {});
  ~ContactFinder();
  ContactFinder(ContactFinder&&) noexcept;
  ContactFinder& operator=(ContactFinder&&) noexcept;
  ContactFinder(const ContactFinder&) = delete;
  ContactFinder& operator=(const ContactFinder&) = delete;

  /// Every contact at object pose X_WO and hand polygon poses X_WH (one per hand polygon, index
  /// = hand polygon number). Sorted by (hand_polygon, kind, object_feature, hand_feature).
  std::vector<Contact> Find(const geometry::Pose2& X_WO,
                            std::span<const geometry::Pose2> X_WH) const;

  const ContactOptions& options() const;
  const geometry::ConvexPolygon& object() const;
  const std::vector<geometry::ConvexPolygon>& hand_polygons() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Deepest penetration between the object and any hand polygon at these poses (>= 0; 0 when
/// nothing overlaps), from the separating-axis value of each pair.
double MaxPenetration(const geometry::ConvexPolygon& object, const geometry::Pose2& X_WO,
                      std::span<const geometry::ConvexPolygon> hand_polygons,
                      std::span<const geometry::Pose2> X_WH);

}  // namespace regrasp::contact
