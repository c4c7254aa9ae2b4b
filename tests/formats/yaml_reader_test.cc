// The strict YAML reader's guard (engine/formats/src/yaml_reader.h, private to formats): the
// error tiers survive it — bad input yaml-cpp refuses is one InputError line of the file, a bug
// stays a bug.
#include "yaml_reader.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <regex>
#include <stdexcept>
#include <string>

#include "regrasp/base/check.h"

namespace regrasp::formats::internal {
namespace {

const YamlReader kReader("scenes/x.yaml");

// InputError passes unchanged.
TEST(GuardedTest, InputErrorPassesUnchanged) {
  try {
    Guarded(kReader, "scene", []() -> int { throw base::InputError("scenes/x.yaml: key: bad"); });
    FAIL() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "scenes/x.yaml: key: bad");
  }
}

// A yaml-cpp exception (input it refused) becomes one InputError line naming the file.
TEST(GuardedTest, YamlExceptionBecomesInputError) {
  try {
    Guarded(kReader, "scene", []() -> int { return YAML::Load("a: [1, 2").size(); });
    FAIL() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(R"(^scenes/x\.yaml.*not valid YAML)")))
        << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

// An InternalError (a bug) is never turned into bad input.
TEST(GuardedTest, InternalErrorStaysInternal) {
  EXPECT_THROW(Guarded(kReader, "scene",
                       []() -> int {
                         REGRASP_DEMAND(1 + 1 == 3);
                         return 0;
                       }),
               base::InternalError);
}

// Any other exception is a bug too: an InternalError naming the file, not an InputError.
TEST(GuardedTest, OtherExceptionsAreBugs) {
  try {
    Guarded(kReader, "scene", []() -> int { throw std::out_of_range("vector::at"); });
    FAIL() << "expected InternalError";
  } catch (const base::InputError& e) {
    FAIL() << "a bug reported as bad input: " << e.what();
  } catch (const base::InternalError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(R"(scene file scenes/x\.yaml: vector::at)")))
        << e.what();
  }
}

}  // namespace
}  // namespace regrasp::formats::internal
