#include "regrasp/bus/bus.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <regex>
#include <string>
#include <type_traits>

#include "regrasp/base/check.h"

namespace regrasp::bus {
namespace {

// Channel names are the documented ones, with the optional suffix.
TEST(BusTest, ChannelNames) {
  const Channels plain;
  EXPECT_EQ(plain.PlanRequest(), "REGRASP_PLAN_REQUEST");
  EXPECT_EQ(plain.PlanNode(), "REGRASP_PLAN_NODE");
  EXPECT_EQ(plain.PlanTrajectory(), "REGRASP_PLAN_TRAJECTORY");
  EXPECT_EQ(plain.PlanStatus(), "REGRASP_PLAN_STATUS");
  EXPECT_EQ(plain.PlanCancel(), "REGRASP_PLAN_CANCEL");
  EXPECT_EQ(plain.Heartbeat(), "REGRASP_HEARTBEAT");
  EXPECT_EQ(Channels{"lab2"}.PlanNode(), "REGRASP_PLAN_NODE_lab2");
}

// The in-memory bus keeps every message in order and calls only the channel's subscribers,
// before Publish returns.
TEST(BusTest, InMemoryDeliversInOrder) {
  InMemoryBus bus;
  std::vector<std::string> seen;
  bus.Subscribe("A", [&seen](const InMemoryBus::Message& m) {
    seen.push_back("A:" + std::to_string(m.bytes.size()));
  });
  bus.Subscribe("A", [&seen](const InMemoryBus::Message& m) {
    seen.push_back("A2:" + std::to_string(m.utime));
  });
  bus.Publish("A", {1, 2, 3}, 10);
  bus.Publish("B", {4}, 11);
  bus.Publish("A", {}, 12);
  ASSERT_EQ(bus.messages().size(), 3u);
  EXPECT_EQ(bus.messages()[1].channel, "B");
  EXPECT_EQ(bus.messages()[1].bytes, std::vector<std::uint8_t>{4});
  EXPECT_EQ(seen, (std::vector<std::string>{"A:3", "A2:10", "A:0", "A2:12"}));
}

// Delivery::kInHandle: Publish only records and queues; each Handle delivers the oldest queued
// message (1), and with none queued returns 0 after its timeout (0 ms here: at once).
TEST(BusTest, InMemoryCanDeliverInHandle) {
  InMemoryBus bus(InMemoryBus::Delivery::kInHandle);
  std::vector<std::int64_t> seen;
  bus.Subscribe("A", [&seen](const InMemoryBus::Message& m) { seen.push_back(m.utime); });
  bus.Publish("A", {1}, 10);
  bus.Publish("B", {2}, 11);
  bus.Publish("A", {3}, 12);
  EXPECT_TRUE(seen.empty());
  EXPECT_EQ(bus.messages().size(), 3u);
  EXPECT_EQ(bus.Handle(0), 1);
  EXPECT_EQ(seen, std::vector<std::int64_t>{10});
  EXPECT_EQ(bus.Handle(0), 1);  // B: no subscriber, handled all the same
  EXPECT_EQ(bus.Handle(0), 1);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{10, 12}));
  EXPECT_EQ(bus.Handle(0), 0);
  EXPECT_EQ(InMemoryBus().Handle(0), 0);  // kInPublish: nothing ever waits
}

// The log file bus writes a standard LCM log that lcm::LogFile reads back: channels, bytes and
// the engine's own timestamps, in order.
TEST(BusTest, LogFileRoundTrip) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("regrasp_bus_test_" + std::to_string(::getpid()) + ".lcmlog");
  {
    const auto bus = OpenLogFileBus(path);
    bus->Publish("REGRASP_PLAN_NODE", {9, 8, 7}, 1234567);
    bus->Publish("REGRASP_PLAN_STATUS", {1}, 1234999);
  }
  lcm::LogFile log(path.string(), "r");
  ASSERT_TRUE(log.good());
  const lcm::LogEvent* e = log.readNextEvent();
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->channel, "REGRASP_PLAN_NODE");
  EXPECT_EQ(e->timestamp, 1234567);
  ASSERT_EQ(e->datalen, 3);
  EXPECT_EQ(static_cast<const std::uint8_t*>(e->data)[2], 7);
  e = log.readNextEvent();
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->channel, "REGRASP_PLAN_STATUS");
  EXPECT_EQ(e->timestamp, 1234999);
  EXPECT_EQ(log.readNextEvent(), nullptr);
  std::filesystem::remove(path);
}

// A log whose name is a symlink is refused and the file it points at is not touched; an earlier
// log (a regular file) is replaced by the new one, not appended to.
TEST(BusTest, LogFileNeverWritesThroughASymlink) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("regrasp_bus_symlink_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "precious") << "not a log"; }
  fs::create_symlink("precious", dir / "engine.lcmlog");
  try {
    (void)OpenLogFileBus(dir / "engine.lcmlog");
    ADD_FAILURE() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "engine.lcmlog").string() +
                                         ": is a symbolic link; refusing to write through it");
  }
  {
    std::ifstream in(dir / "precious");
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "not a log");
  }
  fs::remove(dir / "engine.lcmlog");
  { std::ofstream(dir / "engine.lcmlog") << std::string(1000, 'x'); }
  {
    const auto bus = OpenLogFileBus(dir / "engine.lcmlog");
    bus->Publish("A", {1}, 5);
  }
  lcm::LogFile log((dir / "engine.lcmlog").string(), "r");
  ASSERT_TRUE(log.good());
  const lcm::LogEvent* e = log.readNextEvent();
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->channel, "A");
  EXPECT_EQ(log.readNextEvent(), nullptr);
  fs::remove_all(dir);
}

// The log file bus only publishes: OpenLogFileBus hands back a MessagePublisher, which has no
// Subscribe to call; the in-memory and LCM buses are publishers too.
TEST(BusTest, LogFileBusIsAPublisherOnly) {
  static_assert(std::is_same_v<decltype(OpenLogFileBus("")), std::unique_ptr<MessagePublisher>>);
  static_assert(std::is_same_v<decltype(OpenLcmBus("")), std::unique_ptr<MessageBus>>);
  static_assert(std::is_base_of_v<MessagePublisher, MessageBus>);
  static_assert(std::is_base_of_v<MessageBus, InMemoryBus>);
  InMemoryBus bus;
  MessagePublisher& publisher = bus;
  publisher.Publish("A", {1, 2}, 7);
  ASSERT_EQ(bus.messages().size(), 1u);
  EXPECT_EQ(bus.messages()[0].utime, 7);
}

// A log path that cannot be written and an LCM URL LCM does not understand are bad input.
TEST(BusTest, BadTargetsAreInputErrors) {
  try {
    (void)OpenLogFileBus("/nonexistent-dir/x.lcmlog");
    FAIL() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("/nonexistent-dir/x.lcmlog: cannot write")))
        << e.what();
  }
  try {
    (void)OpenLcmBus("bogus://nowhere");
    FAIL() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_TRUE(std::regex_search(
        e.what(), std::regex("--lcm-url bogus://nowhere: LCM could not be initialised")))
        << e.what();
  }
}

// An in-process LCM (memq://): a subscriber gets exactly its channel's messages through
// Handle(), and a channel name with regex characters matches only itself.
TEST(BusTest, LcmMemqSubscribeAndHandle) {
  const auto bus = OpenLcmBus("memq://");
  std::vector<BusMessage> got;
  bus->Subscribe("REGRASP_HEARTBEAT", [&got](const BusMessage& m) { got.push_back(m); });
  bus->Subscribe("A.B", [&got](const BusMessage& m) { got.push_back(m); });
  bus->Publish("REGRASP_HEARTBEAT", {0, 1}, 0);
  bus->Publish("AxB", {7}, 0);
  bus->Publish("A.B", {5}, 0);
  while (bus->Handle(50) > 0) {
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].channel, "REGRASP_HEARTBEAT");
  EXPECT_EQ(got[0].bytes, (std::vector<std::uint8_t>{0, 1}));
  EXPECT_EQ(got[1].channel, "A.B");
}

// A `file://` log read with mode=r delivers its events in order and then ends: Handle returns
// kBusEnded (a reader such as regrasp-logger stops there instead of waiting forever), and keeps
// returning it.
TEST(BusTest, LcmFileLogEndsTheBus) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("regrasp_bus_end_test_" + std::to_string(::getpid()) + ".lcmlog");
  {
    const auto log = OpenLogFileBus(path);
    for (std::uint8_t i = 0; i < 5; ++i) log->Publish("REGRASP_PLAN_NODE", {i}, 1000 + i);
  }
  const auto bus = OpenLcmBus("file://" + path.string() + "?mode=r&speed=0");
  std::vector<std::uint8_t> got;
  bus->Subscribe("REGRASP_PLAN_NODE", [&got](const BusMessage& m) { got.push_back(m.bytes[0]); });
  int status = 0, calls = 0;
  while ((status = bus->Handle(1000)) != kBusEnded && ++calls < 100) {
  }
  EXPECT_EQ(status, kBusEnded);
  EXPECT_EQ(got, (std::vector<std::uint8_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(bus->Handle(10), kBusEnded);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace regrasp::bus
