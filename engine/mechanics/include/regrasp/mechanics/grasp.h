// Start and goal grasps (thesis appendix main(), Appendix B): rest one object edge on the palm's
// top face, then close each finger onto the object until it touches.
#pragma once

#include <string>
#include <vector>

#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::mechanics {

/// A grasp as the scene names it (docs/formats.md §1 `start`/`goal`).
struct GraspDef {
  /// Object edge that lies on the palm's top face (0-based).
  int palm_edge = 0;
  /// Palm-frame x of that edge's midpoint (scene length unit).
  double x = 0.0;
};

/// A configuration of hand and object.
struct HandObjectState {
  /// Every joint angle, radians (Hand joint order).
  std::vector<double> joints_rad;
  /// Pose of the object (its centre of gravity) in the world.
  geometry::Pose2 X_WO;
};

enum class PlacementStatus {
  kOk,
  /// The palm polygon has no edge with outward normal +y (P frame) to rest the object on.
  kNoPalmTopFace,
  /// The object edge does not fit on the palm's top face at this x.
  kEdgeOffPalm,
  /// A finger already overlaps the object at the limit it closes from.
  kFingerOverlapsAtOpen,
  /// A finger swept its whole joint-0 range without touching the object.
  kFingerCannotReach,
};

struct PlacementResult {
  PlacementStatus status = PlacementStatus::kOk;
  HandObjectState state;
  /// The finger concerned (kFingerOverlapsAtOpen, kFingerCannotReach), else -1.
  int finger = -1;
  /// One line saying what went wrong (empty when ok).
  std::string message;
  bool ok() const { return status == PlacementStatus::kOk; }
};

/// Places the object and closes the fingers.
///  - The object is rotated so that edge `palm_edge`'s outward normal points along -y of P, and
///    translated so the edge's midpoint is at (x, y_top) in P, where y_top is the top face's y.
///    The whole edge must lie on the top face.
///  - Each finger's links j >= 1 hold their rest angle; joint 0 closes from the limit farther
///    (in angle) from the direction of the object's centre of gravity seen from the finger's
///    base, toward the other limit, and stops where the finger first touches the object. The
///    sweep advances conservatively (each step is the finger-object distance divided by the
///    finger's reach, so no point of the finger can pass through the object; at least 1/100000
///    of the range), then bisects on the separating-axis value to adjacent doubles, keeping the
///    side where finger and object do not overlap.
/// `contact_epsilon` (> 0): the finger must end closer than this to the object (checked).
/// Fingers are placed independently; collisions between hand polygons are not considered (as in
/// the thesis).
[[nodiscard]] PlacementResult PlaceGrasp(const geometry::Hand& hand,
                                         const geometry::ConvexPolygon& object,
                                         const GraspDef& grasp, double contact_epsilon);

enum class CloseStatus { kTouched, kOverlapsAtOpen, kNoTouch };

struct CloseResult {
  CloseStatus status = CloseStatus::kNoTouch;
  /// Joint-0 angle where the finger touches (kTouched), radians.
  double angle_rad = 0.0;
};

/// Closes one finger onto the object at X_WO: joint 0 of `finger` sweeps from `open_rad` toward
/// `closed_rad` (the other joints as in `joints_rad`) and stops where the finger first touches
/// the object, by the conservative advancement and bisection PlaceGrasp uses. Used by grasp
/// placement and by the planner's compliant edge search (placing a finger back on the object).
/// A finger whose separation from the object at `open_rad` is within 1e-9 x (1 + object radius
/// + finger reach) of zero, on either side, already touches: kTouched at `open_rad`. Deeper
/// overlap there is kOverlapsAtOpen.
[[nodiscard]] CloseResult CloseFinger(const geometry::Hand& hand,
                                      const geometry::ConvexPolygon& object,
                                      const geometry::Pose2& X_WO, std::vector<double> joints_rad,
                                      int finger, double open_rad, double closed_rad);

/// Index of the palm's top face: the edge whose outward normal is +y in P (within 1e-9), or -1.
int PalmTopEdge(const geometry::ConvexPolygon& palm);

}  // namespace regrasp::mechanics
