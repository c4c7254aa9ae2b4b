// Tests for regrasp/bus/evolve_messages.h: one evo_progress_t per epoch on the in-memory bus.
#include "regrasp/bus/evolve_messages.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/evo_progress_t.hpp"

namespace regrasp::bus {
namespace {

EvolveRunInfo Info() {
  EvolveRunInfo info;
  info.experiment = "reach-fsb";
  info.variant = reach::Variant::kFsb;
  info.method = reach::SearchMethod::kCmaEs;
  info.seed = 18446744073709551615ull;  // above 2^63: travels bit for bit in the int64
  info.tournaments_total = 4000;
  return info;
}

// Every field of the message, decoded with the generated type directly (not our decoder).
TEST(EvolveMessagesTest, FieldsOnTheChannel) {
  InMemoryBus bus;
  EvolveProgressPublisher pub(bus, Channels{}, Info());
  pub.Epoch({3, 160, 320, 0.75, 0.5, 0.125}, 1234567);
  ASSERT_EQ(bus.messages().size(), 1u);
  const InMemoryBus::Message& m = bus.messages()[0];
  EXPECT_EQ(m.channel, "REGRASP_EVO_PROGRESS");
  EXPECT_EQ(m.utime, 1234567);
  ::regrasp::evo_progress_t d;
  ASSERT_EQ(d.decode(m.bytes.data(), 0, static_cast<int>(m.bytes.size())),
            static_cast<int>(m.bytes.size()));
  EXPECT_EQ(d.utime, 1234567);
  EXPECT_EQ(d.run_id, "reach-fsb-seed-18446744073709551615");
  EXPECT_EQ(d.experiment, "reach-fsb");
  EXPECT_EQ(d.variant, "fsb");
  EXPECT_EQ(d.method, "cma-es");
  EXPECT_EQ(d.seed, -1);  // 2^64 - 1 as a two's-complement int64
  EXPECT_EQ(d.epoch, 3);
  EXPECT_EQ(d.tournaments, 160);
  EXPECT_EQ(d.tournaments_total, 4000);
  EXPECT_EQ(d.evaluations, 320);
  EXPECT_EQ(d.best, 0.75);
  EXPECT_EQ(d.mean, 0.5);
  EXPECT_EQ(d.worst, 0.125);
}

// One message per epoch, in order, on the suffixed channel; DecodeEvolveProgress inverts Epoch.
TEST(EvolveMessagesTest, OnePerEpochAndRoundTrip) {
  InMemoryBus bus;
  EvolveProgressPublisher pub(bus, Channels{"lab"}, Info());
  for (int e = 0; e < 5; ++e) pub.Epoch({e, 40 * (e + 1), 80 * (e + 1), 0.1 * e, 0.05 * e, 0.0});
  EXPECT_EQ(pub.published(), 5);
  EXPECT_EQ(pub.channel(), "REGRASP_EVO_PROGRESS_lab");
  ASSERT_EQ(bus.messages().size(), 5u);
  for (int e = 0; e < 5; ++e) {
    EXPECT_EQ(bus.messages()[e].channel, "REGRASP_EVO_PROGRESS_lab");
    const std::optional<EvolveProgress> p = DecodeEvolveProgress(bus.messages()[e].bytes);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->stats.epoch, e);
    EXPECT_EQ(p->stats.tournaments, 40 * (e + 1));
    EXPECT_EQ(p->stats.best, 0.1 * e);
    EXPECT_EQ(p->info.seed, 18446744073709551615ull);
    EXPECT_EQ(p->info.variant, reach::Variant::kFsb);
    EXPECT_EQ(p->run_id, "reach-fsb-seed-18446744073709551615");
  }
}

// Truncated, padded or foreign bytes decode to nothing, never an exception.
TEST(EvolveMessagesTest, BadBytes) {
  InMemoryBus bus;
  EvolveProgressPublisher pub(bus, Channels{}, Info());
  pub.Epoch({0, 1, 2, 0.0, 0.0, 0.0});
  std::vector<std::uint8_t> bytes = bus.messages()[0].bytes;
  EXPECT_TRUE(DecodeEvolveProgress(bytes).has_value());
  std::vector<std::uint8_t> cut(bytes.begin(), bytes.end() - 3);
  EXPECT_FALSE(DecodeEvolveProgress(cut).has_value());
  std::vector<std::uint8_t> padded = bytes;
  padded.push_back(0);
  EXPECT_FALSE(DecodeEvolveProgress(padded).has_value());
  EXPECT_FALSE(DecodeEvolveProgress(std::vector<std::uint8_t>(40, 0xff)).has_value());
  EXPECT_FALSE(DecodeEvolveProgress({}).has_value());
}

// A non-finite fitness is a bug of the search, refused before it reaches the wire.
TEST(EvolveMessagesTest, NonFiniteIsInternalError) {
  InMemoryBus bus;
  EvolveProgressPublisher pub(bus, Channels{}, Info());
  EXPECT_THROW(pub.Epoch({0, 1, 2, std::nan(""), 0.0, 0.0}), base::InternalError);
  EXPECT_TRUE(bus.messages().empty());
}

// The log file bus records the same messages (what `evolve` writes to DIR/evolve.lcmlog).
TEST(EvolveMessagesTest, LogFileGetsEveryEpoch) {
  const auto path = std::filesystem::temp_directory_path() / "evolve_messages_test.lcmlog";
  {
    auto log = OpenLogFileBus(path);
    EvolveProgressPublisher pub(*log, Channels{}, Info());
    for (int e = 0; e < 3; ++e) pub.Epoch({e, 1, 2, 0.5, 0.25, 0.0}, 1000 + e);
  }
  // An LCM log event is a 28-byte header (sync, event number, utime, channel and data lengths)
  // plus the channel name and the bytes: count the sync words.
  std::ifstream in(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int events = 0;
  for (std::size_t i = 0; i + 4 <= data.size(); ++i) {
    if (data.compare(i, 4, "\xed\xa1\xda\x01") == 0) ++events;
  }
  EXPECT_EQ(events, 3);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace regrasp::bus
