#include "regrasp/bus/tee_publisher.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace regrasp::bus {
namespace {

// Counts the messages handed to it and keeps the last one's channel, bytes and utime.
class Recorder : public MessagePublisher {
 public:
  explicit Recorder(std::vector<std::string>* log, std::string name)
      : log_(log), name_(std::move(name)) {}
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t utime) override {
    log_->push_back(name_ + " " + channel + " " + std::to_string(bytes.size()) + " " +
                    std::to_string(utime));
  }

 private:
  std::vector<std::string>* log_;
  std::string name_;
};

// Every message reaches every publisher, owned or borrowed, in the order they were added, with
// the same channel, bytes and utime.
TEST(TeePublisherTest, PublishesToEveryTargetInOrder) {
  std::vector<std::string> log;
  InMemoryBus borrowed;
  TeePublisher tee;
  tee.Add(std::make_unique<Recorder>(&log, "first"));
  tee.AddBorrowed(borrowed);
  tee.Add(std::make_unique<Recorder>(&log, "third"));
  EXPECT_EQ(tee.size(), 3);
  tee.Publish("A", {1, 2, 3}, 10);
  tee.Publish("B", {4}, 11);
  EXPECT_EQ(log, (std::vector<std::string>{"first A 3 10", "third A 3 10", "first B 1 11",
                                           "third B 1 11"}));
  ASSERT_EQ(borrowed.messages().size(), 2u);
  EXPECT_EQ(borrowed.messages()[0].channel, "A");
  EXPECT_EQ(borrowed.messages()[0].bytes, (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_EQ(borrowed.messages()[1].utime, 11);
}

// An empty tee publishes nowhere and does not fail.
TEST(TeePublisherTest, EmptyTeeDropsMessages) {
  TeePublisher tee;
  EXPECT_EQ(tee.size(), 0);
  tee.Publish("A", {1}, 1);
}

}  // namespace
}  // namespace regrasp::bus
