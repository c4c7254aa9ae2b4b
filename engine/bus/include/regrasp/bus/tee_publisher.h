// A publisher that hands every message to several others, in the order they were added: a run
// that writes its broadcast into a log file and, when asked, onto a live LCM network too.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "regrasp/bus/bus.h"

namespace regrasp::bus {

class TeePublisher : public MessagePublisher {
 public:
  /// Adds a publisher the tee owns (e.g. OpenLogFileBus's).
  void Add(std::unique_ptr<MessagePublisher> publisher);
  /// Adds a publisher owned elsewhere; it must outlive the tee.
  void AddBorrowed(MessagePublisher& publisher);
  /// Publishes to every added publisher in order, with the same bytes and utime. Thread-safe
  /// when they are; Add must not run concurrently with Publish.
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t utime) override;
  /// How many publishers receive each message.
  int size() const { return static_cast<int>(targets_.size()); }

 private:
  std::vector<std::unique_ptr<MessagePublisher>> owned_;
  std::vector<MessagePublisher*> targets_;  // owned_ and borrowed ones, in the order added
};

}  // namespace regrasp::bus
