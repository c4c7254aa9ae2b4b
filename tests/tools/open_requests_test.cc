// Tests for tools/regrasp_logger/open_requests.h: the logger's bound on open requests.
#include "regrasp_logger/open_requests.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::logger {
namespace {

std::vector<std::string> Ids(const std::vector<Eviction>& evictions) {
  std::vector<std::string> ids;
  for (const Eviction& e : evictions) ids.push_back(e.id);
  return ids;
}

// 200,000 fresh ids, one message each (the flood that took the logger from 9 to 128 MB): the open
// count never exceeds the bound, each new id evicts exactly the oldest one (id k - 1024 when id k
// arrives), and the last 1024 ids are the ones left open.
TEST(OpenRequestsTest, AFloodOfFreshIdsStaysWithinTheBound) {
  OpenRequests open({1024, 3600});
  const int n = 200000;
  long long evicted = 0;
  for (int k = 0; k < n; ++k) {
    const std::vector<Eviction> out = open.Heard("id-" + std::to_string(k), k * 1e-3);
    ASSERT_LE(open.size(), 1024u);
    if (k < 1024) {
      ASSERT_TRUE(out.empty()) << k;
    } else {
      ASSERT_EQ(Ids(out), std::vector<std::string>{"id-" + std::to_string(k - 1024)}) << k;
      ASSERT_EQ(out[0].reason, "more than 1024 requests open");
    }
    evicted += static_cast<long long>(out.size());
  }
  EXPECT_EQ(open.size(), 1024u);
  EXPECT_EQ(evicted, n - 1024);
  EXPECT_EQ(open.evicted(), n - 1024);
  EXPECT_FALSE(open.Contains("id-" + std::to_string(n - 1025)));
  for (int k = n - 1024; k < n; ++k) EXPECT_TRUE(open.Contains("id-" + std::to_string(k)));
}

// "Oldest" is by last message: a request heard from again moves behind the others, and the one
// silent longest goes; the id just heard is never evicted, even with a bound of one.
TEST(OpenRequestsTest, EvictsTheLeastRecentlyHeard) {
  OpenRequests open({3, 3600});
  EXPECT_TRUE(open.Heard("a", 1).empty());
  EXPECT_TRUE(open.Heard("b", 2).empty());
  EXPECT_TRUE(open.Heard("c", 3).empty());
  EXPECT_TRUE(open.Heard("a", 4).empty());  // known: no eviction, a is now the newest
  EXPECT_EQ(Ids(open.Heard("d", 5)), std::vector<std::string>{"b"});
  EXPECT_EQ(Ids(open.Heard("e", 6)), std::vector<std::string>{"c"});
  EXPECT_TRUE(open.Contains("a"));
  OpenRequests one({1, 3600});
  EXPECT_TRUE(one.Heard("x", 0).empty());
  EXPECT_EQ(Ids(one.Heard("y", 1)), std::vector<std::string>{"x"});
  EXPECT_TRUE(one.Contains("y"));
  EXPECT_EQ(one.size(), 1u);
}

// Finished requests are closed and make room; closing an unknown id changes nothing.
TEST(OpenRequestsTest, ClosedRequestsMakeRoom) {
  OpenRequests open({2, 3600});
  (void)open.Heard("a", 0);
  (void)open.Heard("b", 0);
  open.Close("a");
  open.Close("never-seen");
  EXPECT_EQ(open.size(), 1u);
  EXPECT_TRUE(open.Heard("c", 1).empty());
  EXPECT_EQ(open.evicted(), 0);
}

// Expire(now) evicts exactly the requests silent for more than max_age_s, oldest first (the
// times are given, no clock is read): at the bound itself a request stays.
TEST(OpenRequestsTest, ExpiresRequestsSilentTooLong) {
  OpenRequests open({1024, 10});
  (void)open.Heard("a", 0);
  (void)open.Heard("b", 5);
  (void)open.Heard("c", 8);
  (void)open.Heard("a", 9);              // heard again: 9 is its last message
  EXPECT_TRUE(open.Expire(15).empty());  // b is exactly 10 s silent
  const std::vector<Eviction> out = open.Expire(18.5);
  EXPECT_EQ(Ids(out), (std::vector<std::string>{"b", "c"}));
  EXPECT_EQ(out[0].reason, "no message for more than 10 s");
  EXPECT_TRUE(open.Contains("a"));
  EXPECT_EQ(Ids(open.Expire(1e9)), std::vector<std::string>{"a"});
  EXPECT_EQ(open.size(), 0u);
  EXPECT_EQ(open.evicted(), 3);
}

// Limits that bound nothing are a caller's bug (the command line checks its flags).
TEST(OpenRequestsTest, LimitsAreChecked) {
  EXPECT_THROW(OpenRequests({0, 10}), base::InternalError);
  EXPECT_THROW(OpenRequests({1, 0}), base::InternalError);
}

}  // namespace
}  // namespace regrasp::logger
