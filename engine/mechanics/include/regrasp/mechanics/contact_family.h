// Contact-constrained motion families (thesis §3.5's contact geometric equations, used as a
// motion generator rather than a pose solve): the configurations (object pose and every joint)
// that keep a chosen set of contacts touching and a few chosen coordinates fixed. With one free
// direction left the family is a curve through the configuration space — a roll about a palm
// vertex with a finger flat on an object edge, a slide along the palm — and a planner follows
// it by predictor-corrector continuation, handing each point's joint angles to the quasi-static
// step (quasi_static.h), which decides whether the object really moves along the curve.
//
// Coordinates: z = (x / R, y / R, theta, q_0 .. q_{n-1}) with (x, y, theta) the object pose
// X_WO, q the joint angles in radians and R = max(1, object bounding radius): every component is
// an angle or a length in object radii, so Euclidean norms on z are unit-free ("scaled length").
// Residuals: a kept contact's gap / R (contact geometric equation, pose_solve.h EvaluateGap);
// a joint pin q_j - value (rad); an angle pin theta - value (rad); a palm-x pin
// (x of object vertex v in the palm frame P - value) / R.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/mechanics/grasp.h"

namespace regrasp::mechanics {

/// A coordinate a family holds fixed besides its contacts.
enum class PinKind {
  /// Joint `index` stays at `value` (radians).
  kJoint,
  /// The object angle stays at `value` (radians): the object translates (a slide).
  kObjectAngle,
  /// Object vertex `index` keeps its palm-frame x at `value` (scene length unit): with that
  /// vertex on the palm, the object rolls about it.
  kVertexPalmX,
};

struct Pin {
  PinKind kind = PinKind::kJoint;
  int index = 0;
  double value = 0.0;
};

/// Which contacts to keep touching (their features; point, normal and gap are recomputed) and
/// which coordinates to pin.
struct FamilyDef {
  std::vector<contact::Contact> kept;
  std::vector<Pin> pins;
};

/// Singular values of the family's Jacobian below this fraction of the largest count as zero
/// (free directions) in Dimension() and Tangent().
inline constexpr double kFamilyRankRatio = 1e-7;
/// The corrector converges when every residual is at most this (scaled length: times R it is
/// 1e-12 R, well inside contact::kTouchingTolerance).
inline constexpr double kFamilyResidualTol = 1e-12;

class ContactFamily {
 public:
  /// `hand` and `object` are not owned and must outlive the family.
  ContactFamily(const geometry::Hand& hand, const geometry::ConvexPolygon& object, FamilyDef def);

  const FamilyDef& def() const { return def_; }
  /// Number of unknowns, 3 + joints.
  int size() const { return 3 + hand_->num_joints(); }

  /// z of a state and back (see the header comment).
  Eigen::VectorXd ToZ(const HandObjectState& s) const;
  HandObjectState FromZ(const Eigen::VectorXd& z) const;

  /// Residuals at z, one per kept contact then one per pin.
  Eigen::VectorXd Residual(const Eigen::VectorXd& z) const;
  /// d Residual / d z, analytic: W_i^T and -J_n for a kept contact (wrench.h), unit rows for
  /// joint and angle pins, the rotated palm x axis for a vertex pin.
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& z) const;
  /// The same by central differences of Residual (step 1e-7 in scaled length): the reference
  /// the analytic one is tested against.
  Eigen::MatrixXd NumericJacobian(const Eigen::VectorXd& z) const;

  /// Free directions at z: unknowns minus the Jacobian's rank (kFamilyRankRatio).
  int Dimension(const Eigen::VectorXd& z) const;

  /// The unit tangent at z when the family is a curve there (Dimension 1), else nullopt.
  /// Oriented along `previous` when given (continuation); otherwise canonically — the sign that
  /// makes the first of (theta, x / R, q_0, ...) with magnitude at least 1e-3 positive — times
  /// `sign` (+1 or -1).
  std::optional<Eigen::VectorXd> Tangent(const Eigen::VectorXd& z, const Eigen::VectorXd* previous,
                                         double sign = 1.0) const;

  /// A predictor-corrector step: from z (on the family) along the tangent t by scaled length h,
  /// then Newton (least squares) back onto the family within the hyperplane through the
  /// prediction normal to t. nullopt when Newton does not converge in 30 iterations.
  std::optional<Eigen::VectorXd> Step(const Eigen::VectorXd& z, const Eigen::VectorXd& t,
                                      double h) const;

  /// Newton from `guess` onto the family with one more equation, `extra`'s gap = 0, instead of
  /// the hyperplane: the point of the curve where that contact touches. nullopt when Newton does
  /// not converge.
  std::optional<Eigen::VectorXd> Land(const Eigen::VectorXd& guess,
                                      const contact::Contact& extra) const;

  /// Signed gap of any contact's features at z (scene length unit).
  double Gap(const Eigen::VectorXd& z, const contact::Contact& c) const;

 private:
  std::optional<Eigen::VectorXd> Correct(Eigen::VectorXd z, const Eigen::VectorXd* plane_normal,
                                         const Eigen::VectorXd* plane_point,
                                         const contact::Contact* extra) const;

  const geometry::Hand* hand_;
  const geometry::ConvexPolygon* object_;
  FamilyDef def_;
  double scale_ = 1.0;
};

}  // namespace regrasp::mechanics
