#include "regrasp/base/check.h"

#include <gtest/gtest.h>

#include <regex>

namespace regrasp::base {
namespace {

// A failed REGRASP_DEMAND throws InternalError naming the condition and the detail.
TEST(CheckTest, DemandFailureNamesCondition) {
  try {
    const int answer = 41;
    REGRASP_DEMAND_MSG(answer == 42, "the answer");
    FAIL() << "REGRASP_DEMAND did not throw";
  } catch (const InternalError& e) {
    EXPECT_TRUE(std::regex_search(
        e.what(), std::regex(R"(REGRASP_DEMAND\(answer == 42\) failed: the answer)")))
        << e.what();
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(R"(check_test\.cc:\d+)"))) << e.what();
  }
}

// A holding condition does nothing.
TEST(CheckTest, DemandSuccessIsSilent) { EXPECT_NO_THROW(REGRASP_DEMAND(1 + 1 == 2)); }

// InputError is not an InternalError (the two tiers are told apart at the program edge).
TEST(CheckTest, InputErrorIsSeparateTier) {
  const InputError e("scene.yaml:1:1: name: bad");
  EXPECT_EQ(dynamic_cast<const std::logic_error*>(static_cast<const std::exception*>(&e)), nullptr);
  EXPECT_STREQ(e.what(), "scene.yaml:1:1: name: bad");
}

}  // namespace
}  // namespace regrasp::base
