// Tests for regrasp/formats/plan_stats.h: the joint path length derived from a trajectory.
#include "regrasp/formats/plan_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace regrasp::formats {
namespace {

// A trajectory of samples at the given joint angles (radians), nothing else set.
std::vector<planner::TrajectorySample> Samples(const std::vector<std::vector<double>>& joints) {
  std::vector<planner::TrajectorySample> out(joints.size());
  for (std::size_t i = 0; i < joints.size(); ++i) out[i].state.joints_rad = joints[i];
  return out;
}

// Fewer than two samples have no length.
TEST(PlanStatsTest, NoLengthBelowTwoSamples) {
  EXPECT_EQ(JointPathRad({}), 0.0);
  EXPECT_EQ(JointPathRad(Samples({{0.5, 1.0}})), 0.0);
}

// The sum of the Euclidean joint steps, worked by hand: (0,0) -> (3,4) is 5, (3,4) -> (3,5) is 1.
TEST(PlanStatsTest, SumsTheEuclideanSteps) {
  EXPECT_EQ(JointPathRad(Samples({{0.0, 0.0}, {3.0, 4.0}, {3.0, 5.0}})), 6.0);
  // A step back counts as much as a step forward.
  EXPECT_EQ(JointPathRad(Samples({{0.0}, {0.25}, {0.0}})), 0.5);
}

// The same additions in the same order as a hand-written loop: bit for bit, not just close.
TEST(PlanStatsTest, SameDoubleAsTheLoop) {
  const auto t = Samples({{0.1, 0.2}, {0.3, 0.7}, {1.1, -0.4}});
  const double expected = std::sqrt(0.2 * 0.2 + 0.5 * 0.5) + 0.0;
  double sum = 0.0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    double sq = 0.0;
    for (std::size_t k = 0; k < 2; ++k) {
      const double d = t[i].state.joints_rad[k] - t[i - 1].state.joints_rad[k];
      sq += d * d;
    }
    sum += std::sqrt(sq);
  }
  EXPECT_EQ(JointPathRad(t), sum);
  EXPECT_GT(JointPathRad(t), expected);
}

}  // namespace
}  // namespace regrasp::formats
