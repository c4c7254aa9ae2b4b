#include "regrasp/base/version.h"

#include <gtest/gtest.h>

#include <regex>
#include <string>

namespace regrasp::base {
namespace {

// The version names the project version and a commit (12 hex digits, maybe -dirty) or "unknown".
TEST(VersionTest, NamesProjectVersionAndCommit) {
  const std::string v(EngineVersion());
  EXPECT_TRUE(std::regex_match(v, std::regex(R"(\d+\.\d+\.\d+\+([0-9a-f]{12}(-dirty)?|unknown))")))
      << v;
}

}  // namespace
}  // namespace regrasp::base
