#include "regrasp/mechanics/grasp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "regrasp/base/check.h"

namespace regrasp::mechanics {
namespace {

using geometry::ConvexPolygon;
using geometry::Pose2;
using geometry::Vec2;

// At most this many advancement steps per sweep (the step floor is range / kMaxSamples).
constexpr double kMaxSamples = 100000;
// A finger within kTouchTol * (1 + object radius + finger reach) of the object touches it,
// on either side: the pose solves leave a maintained contact's gap at up to 1e-11 absolute
// (PoseProblem::residual_tol), so a finger resting on the object after a solve has a
// separation of that order, of either sign. A decision (touching or not) never rests on the
// sign of such a value.
constexpr double kTouchTol = 1e-9;
// The sweep stops advancing (and bisection takes over) within kSweepTol * (1 + reach).
constexpr double kSweepTol = 1e-13;

std::string Deg(double rad) {
  std::ostringstream out;
  out << geometry::RadToDeg(rad);
  return out.str();
}

// The least of `measure(object_W, link_W)` over the links of one finger at `joints`.
template <class Measure>
double LeastOverLinks(const geometry::Hand& hand, int finger, std::span<const double> joints,
                      std::span<const Vec2> object_W, const Measure& measure) {
  const std::vector<Pose2> poses = hand.PolygonPoses(joints);
  double least = std::numeric_limits<double>::infinity();
  const int links = static_cast<int>(hand.def().fingers[finger].links.size());
  for (int j = 0; j < links; ++j) {
    const int h = hand.PolygonIndex(finger, j);
    least = std::min(least, measure(object_W, hand.polygon(h).Transformed(poses[h])));
  }
  return least;
}

// Smallest separating-axis value between the object and the links of one finger (> 0: apart).
double FingerSeparation(const geometry::Hand& hand, int finger, std::span<const double> joints,
                        std::span<const Vec2> object_W) {
  return LeastOverLinks(hand, finger, joints, object_W, [](std::span<const Vec2> a, const auto& b) {
    return geometry::Separation(a, b);
  });
}

// Smallest distance between the object and the links of one finger (0 when they overlap).
double FingerDistance(const geometry::Hand& hand, int finger, std::span<const double> joints,
                      std::span<const Vec2> object_W) {
  return LeastOverLinks(hand, finger, joints, object_W, [](std::span<const Vec2> a, const auto& b) {
    return geometry::PolygonDistance(a, b);
  });
}

// Farthest any point of the finger can be from its joint 0 (bounds tip speed per radian).
double FingerReach(const geometry::Hand& hand, int finger, std::span<const double> joints) {
  const std::vector<Pose2> poses = hand.PolygonPoses(joints);
  const Vec2 base_W = poses[hand.PolygonIndex(finger, 0)].translation();
  double reach = 0.0;
  const int links = static_cast<int>(hand.def().fingers[finger].links.size());
  for (int j = 0; j < links; ++j) {
    const int h = hand.PolygonIndex(finger, j);
    for (const Vec2& v : hand.polygon(h).Transformed(poses[h]))
      reach = std::max(reach, geometry::Distance(v, base_W));
  }
  return reach;
}

}  // namespace

CloseResult CloseFinger(const geometry::Hand& hand, const ConvexPolygon& object, const Pose2& X_WO,
                        std::vector<double> joints, int f, double open, double closed) {
  REGRASP_DEMAND(0 <= f && f < hand.num_fingers());
  const int j0 = hand.FirstJoint(f);
  const std::vector<Vec2> object_W = object.Transformed(X_WO);
  const double dir = closed >= open ? 1.0 : -1.0;
  auto separation_at = [&](double angle) {
    joints[j0] = angle;
    return FingerSeparation(hand, f, joints, object_W);
  };
  CloseResult result;
  joints[j0] = open;
  const double reach = std::max(FingerReach(hand, f, joints), 1e-300);
  const double touch_tol = kTouchTol * (1.0 + object.BoundingRadius() + reach);
  const double at_open = separation_at(open);
  if (at_open < -touch_tol) {
    result.status = CloseStatus::kOverlapsAtOpen;
    return result;
  }
  if (at_open <= touch_tol) {  // already touching (within the tolerance, either side)
    result.status = CloseStatus::kTouched;
    result.angle_rad = open;
    return result;
  }
  joints[j0] = open;
  // Conservative advancement: no point of the finger moves more than reach * |step|, so a step
  // of distance / reach cannot pass through the object. A floor on the step bounds the work
  // for fingers that pass close by without touching.
  const double floor_step = std::max(std::abs(closed - open) / kMaxSamples, 1e-300);
  double lo = open;
  double hi = open;
  bool touched = false;
  while (dir * (closed - lo) > 0.0) {
    joints[j0] = lo;
    const double d = FingerDistance(hand, f, joints, object_W);
    if (d <= kSweepTol * (1.0 + reach)) {
      hi = lo;
      touched = true;
      break;
    }
    hi = lo + dir * std::max(d / reach, floor_step);
    if (dir * (hi - closed) > 0.0) hi = closed;
    if (separation_at(hi) <= 0.0) {
      touched = true;
      break;
    }
    lo = hi;
  }
  if (!touched) {
    result.status = CloseStatus::kNoTouch;
    return result;
  }
  // Bisection on the separating-axis value down to adjacent doubles; `lo` stays on the side
  // where they are apart.
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    if (separation_at(mid) > 0.0)
      lo = mid;
    else
      hi = mid;
  }
  result.status = CloseStatus::kTouched;
  result.angle_rad = lo;
  return result;
}

int PalmTopEdge(const ConvexPolygon& palm) {
  for (int i = 0; i < palm.size(); ++i) {
    const Vec2 n = palm.OutwardNormal(i);
    if (std::abs(n.x) < 1e-9 && n.y > 0.0) return i;
  }
  return -1;
}

namespace {

// The object pose in P with edge `palm_edge` flat on the palm's top face (its outward normal
// along -y), its midpoint at (grasp.x, top); nullopt, with the status and message in `result`,
// when the palm has no top face or the edge would hang over it.
std::optional<Pose2> PoseOnPalm(const ConvexPolygon& palm, const ConvexPolygon& object,
                                const GraspDef& grasp, PlacementResult& result) {
  const int top = PalmTopEdge(palm);
  if (top < 0) {
    result.status = PlacementStatus::kNoPalmTopFace;
    result.message = "the palm polygon has no top face (an edge whose outward normal is +y)";
    return std::nullopt;
  }
  const double y_top = palm.vertex(top).y;
  const double top_lo = std::min(palm.vertex(top).x, palm.vertex(top + 1).x);
  const double top_hi = std::max(palm.vertex(top).x, palm.vertex(top + 1).x);

  const Vec2 n_O = object.OutwardNormal(grasp.palm_edge);
  const double theta = -geometry::kPi / 2.0 - std::atan2(n_O.y, n_O.x);
  const geometry::Rotation2 R_PO(geometry::WrapAngle(theta));
  const Vec2 mid_O = (object.vertex(grasp.palm_edge) + object.vertex(grasp.palm_edge + 1)) / 2.0;
  const Vec2 p_PoOo_P = Vec2{grasp.x, y_top} - R_PO * mid_O;
  const Pose2 X_PO(p_PoOo_P, R_PO);
  const double xa = (X_PO * object.vertex(grasp.palm_edge)).x;
  const double xb = (X_PO * object.vertex(grasp.palm_edge + 1)).x;
  const double slack = 1e-9 * (1.0 + std::abs(top_hi - top_lo));
  if (std::min(xa, xb) < top_lo - slack || std::max(xa, xb) > top_hi + slack) {
    std::ostringstream out;
    out << "object edge " << grasp.palm_edge << " would span palm x " << std::min(xa, xb) << ".."
        << std::max(xa, xb) << ", off the palm's top face " << top_lo << ".." << top_hi;
    result.status = PlacementStatus::kEdgeOffPalm;
    result.message = out.str();
    return std::nullopt;
  }
  return X_PO;
}

// The joints before the fingers close: links j >= 1 at rest, each finger's joint 0 at 0.
std::vector<double> RestJoints(const geometry::Hand& hand) {
  std::vector<double> joints(hand.num_joints(), 0.0);
  for (int f = 0; f < hand.num_fingers(); ++f) {
    const auto& links = hand.def().fingers[f].links;
    for (std::size_t j = 1; j < links.size(); ++j)
      joints[hand.FirstJoint(f) + j] = links[j].rest_rad;
  }
  return joints;
}

// Closes finger f's joint 0 (in result.state.joints_rad) onto the object from the limit its
// base sweeps away from the object; false, with the status and message in `result`, when the
// finger overlaps the object there or never touches it.
bool CloseOnto(const geometry::Hand& hand, const ConvexPolygon& object, const Pose2& X_PO, int f,
               const std::vector<Vec2>& object_W, double contact_epsilon, PlacementResult& result) {
  std::vector<double>& joints = result.state.joints_rad;
  const geometry::FingerDef& finger = hand.def().fingers[f];
  const int j0 = hand.FirstJoint(f);
  const Vec2 d = X_PO.translation() - finger.p_PoJ_P;
  const double phi = std::atan2(d.y, d.x);
  const double to_lower = std::abs(geometry::WrapAngle(phi - finger.lower_rad));
  const double to_upper = std::abs(geometry::WrapAngle(phi - finger.upper_rad));
  const bool from_lower = to_lower >= to_upper;
  const double open = from_lower ? finger.lower_rad : finger.upper_rad;
  const double closed = from_lower ? finger.upper_rad : finger.lower_rad;

  const CloseResult closed_on =
      CloseFinger(hand, object, result.state.X_WO, joints, f, open, closed);
  if (closed_on.status == CloseStatus::kOverlapsAtOpen) {
    result.status = PlacementStatus::kFingerOverlapsAtOpen;
    result.finger = f;
    result.message = "finger '" + finger.name +
                     "' already overlaps the object at the limit it closes from (" + Deg(open) +
                     " deg)";
    return false;
  }
  if (closed_on.status == CloseStatus::kNoTouch) {
    result.status = PlacementStatus::kFingerCannotReach;
    result.finger = f;
    result.message = "finger '" + finger.name + "' cannot reach the object: joint 0 swept " +
                     Deg(open) + " to " + Deg(closed) + " deg without touching it";
    return false;
  }
  joints[j0] = closed_on.angle_rad;
  REGRASP_DEMAND_MSG(FingerDistance(hand, f, joints, object_W) < contact_epsilon,
                     "finger '" + finger.name + "' placed but not within contact epsilon");
  return true;
}

}  // namespace

PlacementResult PlaceGrasp(const geometry::Hand& hand, const ConvexPolygon& object,
                           const GraspDef& grasp, double contact_epsilon) {
  REGRASP_DEMAND(0 <= grasp.palm_edge && grasp.palm_edge < object.size());
  REGRASP_DEMAND(contact_epsilon > 0.0);
  PlacementResult result;
  const std::optional<Pose2> X_PO = PoseOnPalm(hand.polygon(0), object, grasp, result);
  if (!X_PO) return result;
  result.state.X_WO = hand.def().palm.X_WP * *X_PO;
  const std::vector<Vec2> object_W = object.Transformed(result.state.X_WO);
  result.state.joints_rad = RestJoints(hand);
  for (int f = 0; f < hand.num_fingers(); ++f) {
    if (!CloseOnto(hand, object, *X_PO, f, object_W, contact_epsilon, result)) return result;
  }
  return result;
}

}  // namespace regrasp::mechanics
