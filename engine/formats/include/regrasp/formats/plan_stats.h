// Plan statistics derived where a source does not carry them: a plan.json written before
// stats.joint_path_rad existed (plan_file.h), a plan assembled from LCM messages (the bus).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "regrasp/planner/plan.h"

namespace regrasp::formats {

/// PlanStats::joint_path_rad of a trajectory: the sum over consecutive samples of the Euclidean
/// norm of the joint change, radians; 0 for fewer than two samples. The same sums in the same
/// order as the planner's, so the result is the planner's double, bit for bit.
inline double JointPathRad(const std::vector<planner::TrajectorySample>& trajectory) {
  double length = 0.0;
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    const std::vector<double>& q = trajectory[i].state.joints_rad;
    const std::vector<double>& q_prev = trajectory[i - 1].state.joints_rad;
    double sq = 0.0;
    for (std::size_t k = 0; k < q.size() && k < q_prev.size(); ++k) {
      const double d = q[k] - q_prev[k];
      sq += d * d;
    }
    length += std::sqrt(sq);
  }
  return length;
}

}  // namespace regrasp::formats
