// Tests for regrasp/bus/wire_check.h: real encodings pass; every truncation, a hostile length
// field (INT32_MIN, or more than the buffer holds), a NUL inside a string, invalid UTF-8 in any
// string field, a wrong fingerprint and a trailing byte fail. The byte layouts are written here by
// hand from lcmtypes/regrasp/*.lcm (big-endian: fingerprint int64, utime int64, string = int32
// length with its NUL, then bytes).
#include "regrasp/bus/wire_check.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/bus/lcm_codec.h"
#include "regrasp/cancel_t.hpp"
#include "regrasp/evo_progress_t.hpp"
#include "regrasp/heartbeat_t.hpp"
#include "regrasp/plan_node_t.hpp"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/trajectory_t.hpp"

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

::regrasp::plan_node_t Node() {
  ::regrasp::plan_node_t n{};
  n.request_id = "r";
  n.cf = "P0:ee(e1)";
  n.move = "root";
  n.num_joints = 2;
  n.joints_rad = {0.5, -0.25};
  return n;
}

::regrasp::trajectory_t Trajectory() {
  ::regrasp::trajectory_t t{};
  t.request_id = "r";
  t.scene = "s";
  t.num_path = 2;
  t.path.resize(2);
  t.path[0].cf = "P0:ee(e1)";
  t.path[1].cf = "P0:ee(e2)";
  t.num_samples = 0;
  return t;
}

::regrasp::evo_progress_t Progress() {
  ::regrasp::evo_progress_t p{};
  p.run_id = "tiny-seed-1";
  p.experiment = "tiny";
  p.variant = "ucu";
  p.method = "microbial";
  p.seed = -1;
  p.epoch = 3;
  p.best = 0.5;
  return p;
}

::regrasp::heartbeat_t Heartbeat() {
  ::regrasp::heartbeat_t h{};
  h.engine_id = "regrasp";
  h.jobs_running = 1;
  h.messages_undecodable = 2;
  return h;
}

// Byte sequences that are not UTF-8 (RFC 3629), each placed between two ASCII letters or at a
// string's end: a lone continuation byte, overlong forms of '/' (2 and 3 bytes), a UTF-16
// surrogate (U+D800), a 3-byte character cut off by the end of the string and one cut off by an
// ASCII byte, a byte that starts nothing (0xff), and a code point past U+10FFFF.
const std::vector<std::pair<const char*, std::string>> kInvalidUtf8 = {
    {"lone continuation",
     "a\x80"
     "b"},
    {"overlong 2-byte",
     "a\xc0\xaf"
     "b"},
    {"overlong 3-byte",
     "a\xe0\x80\xaf"
     "b"},
    {"surrogate",
     "a\xed\xa0\x80"
     "b"},
    {"truncated at the end", "ab\xe2\x82"},
    {"truncated by ASCII",
     "a\xe2\x82"
     "b"},
    {"bad lead byte",
     "a\xff"
     "b"},
    {"beyond U+10FFFF",
     "a\xf4\x90\x80\x80"
     "b"},
};
// Valid UTF-8 in the same positions: 2, 3 and 4-byte characters, U+2028 among them.
const std::vector<std::string> kValidUtf8 = {"caf\xc3\xa9", "\xe2\x82\xac\xe2\x80\xa8",
                                             "\xf0\x9d\x84\x9e"};

// For one message type: with every string field in turn set to each invalid sequence, the
// walk and DecodeChecked refuse the bytes; with valid multi-byte text they accept them and
// DecodeChecked gives the text back.
template <class T>
void ExpectStringsChecked(const T& good, bool (*well_formed)(const std::vector<std::uint8_t>&),
                          const std::vector<std::pair<const char*, std::string& (*)(T&)>>& fields) {
  ASSERT_TRUE(well_formed(EncodeLcm(good)));
  for (const auto& [field, get] : fields) {
    for (const auto& [what, text] : kInvalidUtf8) {
      T m = good;
      get(m) = text;
      const Bytes bytes = EncodeLcm(m);  // the generated encoder copies any non-NUL bytes
      EXPECT_FALSE(well_formed(bytes)) << field << ": " << what;
      T out;
      EXPECT_FALSE(DecodeChecked(bytes, &out)) << field << ": " << what;
    }
    for (const std::string& text : kValidUtf8) {
      T m = good;
      get(m) = text;
      const Bytes bytes = EncodeLcm(m);
      EXPECT_TRUE(well_formed(bytes)) << field;
      T out;
      ASSERT_TRUE(DecodeChecked(bytes, &out)) << field;
      EXPECT_EQ(get(out), text) << field;
    }
  }
}

// Invalid UTF-8 in each string field of each type: refused.
TEST(WireCheckTest, RefusesInvalidUtf8InEveryStringField) {
  using Request = ::regrasp::plan_request_t;
  ExpectStringsChecked<Request>(
      Request(), &WellFormedPlanRequest,
      {{"request_id", [](Request& m) -> std::string& { return m.request_id; }},
       {"scene_yaml", [](Request& m) -> std::string& { return m.scene_yaml; }}});
  using Status = ::regrasp::plan_status_t;
  Status status{};
  status.request_id = "r";
  status.message = "queued";
  ExpectStringsChecked<Status>(
      status, &WellFormedPlanStatus,
      {{"request_id", [](Status& m) -> std::string& { return m.request_id; }},
       {"message", [](Status& m) -> std::string& { return m.message; }}});
  using Cancel = ::regrasp::cancel_t;
  Cancel cancel{};
  cancel.request_id = "r";
  ExpectStringsChecked<Cancel>(
      cancel, &WellFormedCancel,
      {{"request_id", [](Cancel& m) -> std::string& { return m.request_id; }}});
  using NodeT = ::regrasp::plan_node_t;
  ExpectStringsChecked<NodeT>(
      Node(), &WellFormedPlanNode,
      {{"request_id", [](NodeT& m) -> std::string& { return m.request_id; }},
       {"cf", [](NodeT& m) -> std::string& { return m.cf; }},
       {"move", [](NodeT& m) -> std::string& { return m.move; }}});
  using Traj = ::regrasp::trajectory_t;
  ExpectStringsChecked<Traj>(
      Trajectory(), &WellFormedTrajectory,
      {{"request_id", [](Traj& m) -> std::string& { return m.request_id; }},
       {"scene", [](Traj& m) -> std::string& { return m.scene; }},
       {"path[0].cf", [](Traj& m) -> std::string& { return m.path[0].cf; }},
       {"path[1].cf", [](Traj& m) -> std::string& { return m.path[1].cf; }}});
  using Evo = ::regrasp::evo_progress_t;
  ExpectStringsChecked<Evo>(Progress(), &WellFormedEvoProgress,
                            {{"run_id", [](Evo& m) -> std::string& { return m.run_id; }},
                             {"experiment", [](Evo& m) -> std::string& { return m.experiment; }},
                             {"variant", [](Evo& m) -> std::string& { return m.variant; }},
                             {"method", [](Evo& m) -> std::string& { return m.method; }}});
  using Beat = ::regrasp::heartbeat_t;
  ExpectStringsChecked<Beat>(Heartbeat(), &WellFormedHeartbeat,
                             {{"engine_id", [](Beat& m) -> std::string& { return m.engine_id; }}});
}

// The evolve progress and heartbeat walks: a real encoding passes and decodes field for field;
// every truncation, a trailing byte and another type's bytes fail.
TEST(WireCheckTest, WalksEvoProgressAndHeartbeat) {
  const Bytes progress = EncodeLcm(Progress());
  const Bytes beat = EncodeLcm(Heartbeat());
  ::regrasp::evo_progress_t p;
  ASSERT_TRUE(DecodeChecked(progress, &p));
  EXPECT_EQ(p.run_id, "tiny-seed-1");
  EXPECT_EQ(p.seed, -1);
  EXPECT_EQ(p.epoch, 3);
  EXPECT_EQ(p.best, 0.5);
  ::regrasp::heartbeat_t h;
  ASSERT_TRUE(DecodeChecked(beat, &h));
  EXPECT_EQ(h.engine_id, "regrasp");
  EXPECT_EQ(h.messages_undecodable, 2);
  for (std::size_t n = 0; n < progress.size(); ++n)
    EXPECT_FALSE(WellFormedEvoProgress(Bytes(progress.begin(), progress.begin() + n))) << n;
  for (std::size_t n = 0; n < beat.size(); ++n)
    EXPECT_FALSE(WellFormedHeartbeat(Bytes(beat.begin(), beat.begin() + n))) << n;
  Bytes longer = beat;
  longer.push_back(0);
  EXPECT_FALSE(WellFormedHeartbeat(longer));
  EXPECT_FALSE(DecodeChecked(beat, &p));
  EXPECT_FALSE(DecodeChecked(progress, &h));
}

}  // namespace
}  // namespace regrasp::bus
