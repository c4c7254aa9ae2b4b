// The object motion problem, force formulation (Trinkle & Paul; thesis §4.4): for a candidate
// joint velocity qdot,
//     maximise  sum_i (J_n qdot)_i c_i   subject to   W c + g_ext = 0,   c >= 0.
// Its dual is the quasi-static object motion: minimise the potential energy rate -g_ext . v
// subject to non-penetration W^T nu >= J_n qdot. Hence
//   infeasible -> no non-negative forces balance g_ext: the motion loses stability;
//   unbounded  -> no object motion avoids penetration (form closure squeezed): the joint
//                 velocity is kinematically inadmissible;
//   optimal    -> stable and admissible; the basic contacts are maintained, the others break.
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
  /// Contacts (indices into W's columns) in the optimal basis: maintained during the motion.
  std::vector<int> maintained;
  /// The other contacts: they break.
  std::vector<int> broken;
  /// The LP as solved (backend, status, message).
  LpResult lp;
};

/// `normal_velocity` = J_n qdot (one entry per column of W).
[[nodiscard]] ObjectMotion SolveObjectMotion(const Eigen::Matrix3Xd& W, const geometry::Vec2& g_ext_W,
                                             const Eigen::VectorXd& normal_velocity,
                                             LpBackend backend = LpBackend::kClp);

}  // namespace regrasp::mechanics
