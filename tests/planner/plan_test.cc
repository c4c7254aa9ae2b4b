#include "regrasp/planner/plan.h"

#include <gtest/gtest.h>

namespace regrasp::planner {
namespace {

// Status names are the docs/formats.md §3 strings; a default plan has nothing to show.
TEST(PlanTest, StatusNamesAndDefaults) {
  EXPECT_EQ(ToString(PlanStatus::kFound), "found");
  EXPECT_EQ(ToString(PlanStatus::kExhausted), "exhausted");
  EXPECT_EQ(ToString(PlanStatus::kBudget), "budget");
  EXPECT_EQ(ToString(PlanStatus::kCancelled), "cancelled");
  const Plan plan;
  EXPECT_TRUE(plan.path.empty());
  EXPECT_TRUE(plan.trajectory.empty());
  EXPECT_EQ(plan.stats.cf_transitions, 0);
}

// ParsePlanStatus reads back exactly the four names.
TEST(PlanTest, ParseStatusIsTheInverseOfToString) {
  for (PlanStatus s :
       {PlanStatus::kFound, PlanStatus::kExhausted, PlanStatus::kBudget, PlanStatus::kCancelled}) {
    EXPECT_EQ(ParsePlanStatus(ToString(s)), s);
  }
  EXPECT_EQ(ParsePlanStatus("Found"), std::nullopt);
  EXPECT_EQ(ParsePlanStatus("exhaust"), std::nullopt);
  EXPECT_EQ(ParsePlanStatus(""), std::nullopt);
}

}  // namespace
}  // namespace regrasp::planner
