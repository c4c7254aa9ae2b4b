#include "regrasp/mechanics/contact_forces.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "regrasp/base/check.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

std::optional<BalancingForces> MinNormBalancingForces(const Eigen::Matrix3Xd& W,
                                                      const geometry::Vec2& g_ext_W) {
  const int n = static_cast<int>(W.cols());
  REGRASP_DEMAND_MSG(n <= kMaxForceContacts, "too many contacts: " + std::to_string(n));
  const Eigen::Vector3d b = -ExternalWrench(g_ext_W);
  const double b_norm = b.norm();
  REGRASP_DEMAND(b_norm > 0.0);
  constexpr double kRelTol = 1e-9;
  double best_norm = std::numeric_limits<double>::infinity();
  std::optional<BalancingForces> best;
  // Every support S; the optimum is the least-norm solution of W_S c_S = b on its own support.
  for (unsigned mask = 1; mask < (1u << n); ++mask) {
    std::vector<int> support;
    for (int i = 0; i < n; ++i)
      if (mask & (1u << i)) support.push_back(i);
    Eigen::Matrix3Xd Ws(3, static_cast<Eigen::Index>(support.size()));
    for (std::size_t k = 0; k < support.size(); ++k)
      Ws.col(static_cast<Eigen::Index>(k)) = W.col(support[k]);
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Ws);
    const Eigen::VectorXd cs = cod.solve(b);
    if ((Ws * cs - b).norm() > kRelTol * b_norm) continue;  // b not in the span of S
    if (cs.minCoeff() < -kRelTol * (1.0 + cs.cwiseAbs().maxCoeff())) continue;
    const double norm = cs.norm();
    if (norm < best_norm * (1.0 - 1e-12)) {
      best_norm = norm;
      BalancingForces f;
      f.c = Eigen::VectorXd::Zero(n);
      for (std::size_t k = 0; k < support.size(); ++k)
        f.c(support[k]) = std::max(0.0, cs(static_cast<Eigen::Index>(k)));
      f.relative_residual = (W * f.c - b).norm() / b_norm;
      best = f;
    }
  }
  return best;
}

}  // namespace regrasp::mechanics
