// Contact forces that balance g_ext (thesis §5.1): the minimum-norm non-negative solution of
//     W c = -g_ext,   c >= 0,   minimise |c|_2.
// The problem is a strictly convex QP; its optimum is supported on some set S of contacts and
// there equals the least-norm solution of W_S c_S = -g_ext. BalancingForces enumerates the
// supports (at most kMaxForceContacts contacts) and keeps the least-norm non-negative one, so
// the answer is exact up to the linear solves and does not depend on a solver's tolerances.
//
// The thesis' formulas are special cases: with 3 independent contacts c = -W^-1 g_ext (unique,
// the same answer); with 4 contacts of rank 3 it took c = -W^+ g_ext + N k with the smallest |k|
// making c >= 0, which is the same answer again (W^+ g_ext is orthogonal to the null vector N,
// so |c|^2 = |W^+ g|^2 + k^2 |N|^2); with 5 contacts it chose two null-space coefficients by an
// LP, which gives a vertex of the feasible set: a non-negative balance, but in general not the
// minimum-norm one reported here (tests/mechanics/contact_forces_test.cc shows one).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "regrasp/geometry/vec2.h"

namespace regrasp::mechanics {

inline constexpr int kMaxForceContacts = 16;

struct BalancingForces {
  /// Force magnitudes, one per column of W (units of |g_ext|).
  Eigen::VectorXd c;
  /// |W c + g|_2 / |g|_2.
  double relative_residual = 0.0;
};

/// The minimum-norm non-negative balance, or nullopt when none exists (within 1e-9 relative).
std::optional<BalancingForces> MinNormBalancingForces(const Eigen::Matrix3Xd& W,
                                                      const geometry::Vec2& g_ext_W);

}  // namespace regrasp::mechanics
