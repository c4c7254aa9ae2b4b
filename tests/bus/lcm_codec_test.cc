// Tests for regrasp/bus/lcm_codec.h: generated LCM types through EncodeLcm and DecodeLcm.
#include "regrasp/bus/lcm_codec.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/cancel_t.hpp"
#include "regrasp/plan_status_t.hpp"

namespace regrasp::bus {
namespace {

::regrasp::plan_status_t Status() {
  ::regrasp::plan_status_t st{};
  st.utime = 1234567;
  st.request_id = "heptagon";
  st.state = ::regrasp::plan_status_t::STATE_FOUND;
  st.message = "found";
  st.nodes_start_tree = 20;
  st.nodes_goal_tree = 1;
  st.cf_transitions = 3;
  st.steps = 1586;
  st.elapsed_s = 0.125;
  return st;
}

// EncodeLcm gives the generated encoder's bytes, and DecodeLcm reads every field back.
TEST(LcmCodecTest, RoundTrip) {
  const ::regrasp::plan_status_t st = Status();
  const std::vector<std::uint8_t> bytes = EncodeLcm(st);
  ASSERT_EQ(bytes.size(), static_cast<std::size_t>(st.getEncodedSize()));
  std::vector<std::uint8_t> direct(bytes.size());
  ASSERT_EQ(st.encode(direct.data(), 0, static_cast<int>(direct.size())),
            static_cast<int>(direct.size()));
  EXPECT_EQ(bytes, direct);
  ::regrasp::plan_status_t back{};
  ASSERT_TRUE(DecodeLcm(bytes, &back));
  EXPECT_EQ(back.utime, st.utime);
  EXPECT_EQ(back.request_id, st.request_id);
  EXPECT_EQ(back.state, st.state);
  EXPECT_EQ(back.message, st.message);
  EXPECT_EQ(back.nodes_start_tree, 20);
  EXPECT_EQ(back.nodes_goal_tree, 1);
  EXPECT_EQ(back.cf_transitions, 3);
  EXPECT_EQ(back.steps, 1586);
  EXPECT_EQ(back.elapsed_s, 0.125);
}

// Only exactly one message of the type decodes: not one byte short, none left over, not another
// type's bytes (its fingerprint), not nothing.
TEST(LcmCodecTest, RefusesAnythingButOneMessage) {
  const std::vector<std::uint8_t> bytes = EncodeLcm(Status());
  ::regrasp::plan_status_t out{};
  EXPECT_FALSE(DecodeLcm(std::vector<std::uint8_t>(bytes.begin(), bytes.end() - 1), &out));
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_FALSE(DecodeLcm(longer, &out));
  EXPECT_FALSE(DecodeLcm(std::vector<std::uint8_t>{}, &out));
  ::regrasp::cancel_t cancel{};
  cancel.utime = 1;
  cancel.request_id = "heptagon";
  EXPECT_FALSE(DecodeLcm(EncodeLcm(cancel), &out));
  ::regrasp::cancel_t back{};
  EXPECT_TRUE(DecodeLcm(EncodeLcm(cancel), &back));
  EXPECT_EQ(back.request_id, "heptagon");
}

// A hostile string length (the cancel's request_id claims 2^31 - 1 bytes) is a false, never an
// exception.
TEST(LcmCodecTest, HostileLengthIsFalseNotAThrow) {
  ::regrasp::cancel_t cancel{};
  cancel.utime = 1;
  cancel.request_id = "x";
  std::vector<std::uint8_t> bytes = EncodeLcm(cancel);
  // fingerprint (8 bytes), utime (8), then the string's int32 length, big-endian.
  ASSERT_GE(bytes.size(), 20u);
  bytes[16] = 0x7f;
  bytes[17] = 0xff;
  bytes[18] = 0xff;
  bytes[19] = 0xff;
  ::regrasp::cancel_t out{};
  bool ok = true;
  EXPECT_NO_THROW(ok = DecodeLcm(bytes, &out));
  EXPECT_FALSE(ok);
}

}  // namespace
}  // namespace regrasp::bus
