// Tests for regrasp/bus/wire_check.h: real encodings pass; every truncation, a hostile length
// field (INT32_MIN, or more than the buffer holds), a NUL inside a string, a wrong fingerprint
// and a trailing byte fail. The byte layouts are written here by hand from lcmtypes/regrasp/*.lcm
// (big-endian: fingerprint int64, utime int64, string = int32 length with its NUL, then bytes).
#include "regrasp/bus/wire_check.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "regrasp/bus/lcm_codec.h"
#include "regrasp/cancel_t.hpp"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"

namespace regrasp::bus {
namespace {

using Bytes = std::vector<std::uint8_t>;

void PutBig(Bytes& b, std::uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

::regrasp::plan_request_t Request() {
  ::regrasp::plan_request_t r{};
  r.utime = 7;
  r.request_id = "abc";
  r.scene_yaml = "format: regrasp.scene/1\n";
  r.max_nodes = 5;
  r.time_limit_s = 0.5;
  return r;
}

// The layout by hand: an encoded request is exactly fingerprint, utime, the two strings and
// the two numbers, so the check's walk and the generated code agree.
TEST(WireCheckTest, AcceptsRealEncodingsOfTheHandLayout) {
  const Bytes real = EncodeLcm(Request());
  Bytes hand;
  PutBig(hand, static_cast<std::uint64_t>(::regrasp::plan_request_t::getHash()), 8);
  PutBig(hand, 7, 8);
  PutBig(hand, 4, 4);
  for (char c : std::string("abc")) hand.push_back(static_cast<std::uint8_t>(c));
  hand.push_back(0);
  const std::string yaml = "format: regrasp.scene/1\n";
  PutBig(hand, yaml.size() + 1, 4);
  for (char c : yaml) hand.push_back(static_cast<std::uint8_t>(c));
  hand.push_back(0);
  PutBig(hand, 5, 4);
  const double t = 0.5;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &t, sizeof bits);
  PutBig(hand, bits, 8);
  EXPECT_EQ(real, hand);
  EXPECT_TRUE(WellFormedPlanRequest(real));

  ::regrasp::cancel_t c{};
  c.utime = 1;
  c.request_id = "abc";
  EXPECT_TRUE(WellFormedCancel(EncodeLcm(c)));
  ::regrasp::plan_status_t s{};
  s.request_id = "abc";
  s.message = "queued";
  EXPECT_TRUE(WellFormedPlanStatus(EncodeLcm(s)));
  // Each check knows its own type only (the fingerprint).
  EXPECT_FALSE(WellFormedPlanStatus(real));
  EXPECT_FALSE(WellFormedCancel(real));
}

// Every proper prefix and one byte too many are refused.
TEST(WireCheckTest, RefusesEveryTruncationAndATrailingByte) {
  const Bytes real = EncodeLcm(Request());
  for (std::size_t n = 0; n < real.size(); ++n)
    EXPECT_FALSE(WellFormedPlanRequest(Bytes(real.begin(), real.begin() + n))) << n;
  Bytes longer = real;
  longer.push_back(0);
  EXPECT_FALSE(WellFormedPlanRequest(longer));
}

// The 24-byte request whose request_id length is INT32_MIN (the generated decoder computes
// len - 1 and copies 2 GiB), a length past the buffer, a zero length (no room for the NUL), and
// the same for cancel_t and plan_status_t.
TEST(WireCheckTest, RefusesHostileLengths) {
  for (const std::uint32_t length :
       {static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::min()), 0x7fffffffu, 0u,
        1000u}) {
    Bytes request;
    PutBig(request, static_cast<std::uint64_t>(::regrasp::plan_request_t::getHash()), 8);
    PutBig(request, 0, 8);
    PutBig(request, length, 4);
    PutBig(request, 0, 4);
    ASSERT_EQ(request.size(), 24u);
    EXPECT_FALSE(WellFormedPlanRequest(request)) << length;
    Bytes cancel;
    PutBig(cancel, static_cast<std::uint64_t>(::regrasp::cancel_t::getHash()), 8);
    PutBig(cancel, 0, 8);
    PutBig(cancel, length, 4);
    cancel.push_back(0);
    EXPECT_FALSE(WellFormedCancel(cancel)) << length;
  }
  Bytes status = EncodeLcm(::regrasp::plan_status_t{});
  // request_id's length field follows the fingerprint and utime.
  for (int i = 0; i < 4; ++i) status[16 + i] = i == 0 ? 0x80 : 0;
  EXPECT_FALSE(WellFormedPlanStatus(status));
}

// A NUL inside a string does not round-trip (the encoder measures with strlen): refused.
TEST(WireCheckTest, RefusesANulInsideAString) {
  Bytes b = EncodeLcm(Request());
  // "abc\0" starts after fingerprint (8), utime (8) and the length (4).
  ASSERT_EQ(b[20], 'a');
  b[21] = 0;
  EXPECT_FALSE(WellFormedPlanRequest(b));
}

}  // namespace
}  // namespace regrasp::bus
