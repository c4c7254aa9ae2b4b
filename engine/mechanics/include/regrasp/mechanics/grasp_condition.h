// Grasp condition of a configuration (docs/formats.md §2, thesis §3.6).
//   form_closure   the contact wrenches positively span the planar wrench space R^3: the
//                  normals alone immobilise the object to first order, whatever g_ext;
//   force_closure  not form closure, but the contacts constrain all three degrees of freedom
//                  (rank W = 3) and balance g_ext with non-negative forces — the thesis' term
//                  for a grasp that is stable under gravity;
//   unstable       otherwise (including an exact balance with rank W < 3, e.g. on one vertex).
//
// Robustness: both tests are LPs with a measured margin, decided against thresholds far from
// round-off, on a W whose moment rows are divided by a characteristic length (so the margins
// do not depend on the scene's unit):
//   form closure margin  t* = max t s.t. W c = 0, sum c = 1, c_i >= t   (> kFormClosureMargin);
//   rank                 sigma_min / sigma_max of the scaled W          (> kRankTolerance);
//   balance residual     min |W c + g|_1 over c >= 0, relative to |g|   (< kBalanceTolerance);
//   torque margin        W c + g = +-kTorqueMargin |g|_1 R e_theta also solvable with c >= 0:
//                        a balance that exists only on the boundary (gravity exactly through
//                        a pivot, every other contact idle) tips under the smallest torque and
//                        is unstable. A frictionless slide (no force along it) is not affected.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>

#include "regrasp/geometry/vec2.h"
#include "regrasp/mechanics/lp.h"

namespace regrasp::mechanics {

enum class GraspCondition { kFormClosure, kForceClosure, kUnstable };

/// "form_closure", "force_closure", "unstable".
std::string_view ToString(GraspCondition condition);
/// The condition ToString names `name`; nullopt for any other text.
std::optional<GraspCondition> ParseGraspCondition(std::string_view name);

inline constexpr double kFormClosureMargin = 1e-7;
inline constexpr double kRankTolerance = 1e-7;
inline constexpr double kBalanceTolerance = 1e-9;
inline constexpr double kTorqueMargin = 1e-6;

struct GraspClassification {
  GraspCondition condition = GraspCondition::kUnstable;
  /// t* of the form-closure LP (0 when infeasible; not computed — 0 — with fewer than four
  /// contacts, which cannot positively span R^3, or when rank W < 3).
  double form_closure_margin = 0.0;
  /// sigma_min / sigma_max of the scaled wrench matrix (0 for fewer than 3 contacts).
  double rank_ratio = 0.0;
  /// Relative residual of the best non-negative balance of g_ext (1 when rank W < 3: not
  /// computed). Not computed either (0) for form closure.
  double balance_residual = 0.0;
};

/// `length_scale` (> 0, scene length unit, e.g. the object's bounding radius) scales moments.
[[nodiscard]] GraspClassification ClassifyGrasp(const Eigen::Matrix3Xd& W,
                                                const geometry::Vec2& g_ext_W, double length_scale,
                                                LpBackend backend = LpBackend::kClp);

}  // namespace regrasp::mechanics
