// The object motion problem, force formulation (Trinkle & Paul; thesis §4.4): for a candidate
// joint velocity qdot,
//     maximise  sum_i (J_n qdot)_i c_i   subject to   W c + g_ext = 0,   c >= 0.
// Its dual is the quasi-static object motion: minimise the potential energy rate -g_ext . v
// subject to non-penetration W^T nu >= J_n qdot. Hence
//   infeasible -> no non-negative forces balance g_ext: the motion loses stability;
//   unbounded  -> no object motion avoids penetration (form closure squeezed): the joint
//                 velocity is kinematically inadmissible;
//   optimal    -> stable and admissible.
// Which contacts are maintained is decided by the object's motion, not by the LP basis (at a
// degenerate optimum, e.g. a finger retreating from a contact that carries no force, a basis
// can hold a contact that in fact separates). A second, small problem picks the object twist
// nu over the increment: among the motions that attain the optimal potential-energy rate, the
// one of least norm |(dx, dy, length_scale * dtheta)| — the object does not move where nothing
// makes it. It is a projection in R^3, solved exactly by enumerating active sets. A contact is
// maintained where its non-penetration constraint is tight, W_i^T nu = (J_n qdot)_i, or where it
// carries force (c_i > 0, which by complementary slackness makes it tight), and breaks where it is
// slack.
#pragma once

#include <Eigen/Core>
#include <string_view>
#include <vector>

#include "regrasp/geometry/vec2.h"
#include "regrasp/mechanics/lp.h"

namespace regrasp::mechanics {

enum class MotionStatus { kStable, kLosesStability, kInadmissible, kFailed };

std::string_view ToString(MotionStatus status);

struct ObjectMotion {
  MotionStatus status = MotionStatus::kFailed;
  /// Contact force magnitudes (units of |g_ext|) when kStable.
  Eigen::VectorXd c;
  /// The object's first-order motion over the increment when kStable: (dx, dy, dtheta) of its
  /// centre of gravity in W, for the joint increment whose normal velocities were given.
  Eigen::Vector3d nu = Eigen::Vector3d::Zero();
  /// Contacts (indices into W's columns) whose constraint is tight under nu: maintained.
  std::vector<int> maintained;
  /// The other contacts: they break.
  std::vector<int> broken;
  /// The LP as solved (backend, status, message).
  LpResult lp;
};

/// `normal_velocity` = J_n qdot (one entry per column of W) for a joint increment qdot;
/// `length_scale` (> 0, e.g. the object's bounding radius) weights rotation against translation.
[[nodiscard]] ObjectMotion SolveObjectMotion(const Eigen::Matrix3Xd& W,
                                             const geometry::Vec2& g_ext_W,
                                             const Eigen::VectorXd& normal_velocity,
                                             LpBackend backend = LpBackend::kClp,
                                             double length_scale = 1.0);

}  // namespace regrasp::mechanics
