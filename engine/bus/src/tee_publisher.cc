#include "regrasp/bus/tee_publisher.h"

#include <utility>

#include "regrasp/base/check.h"

namespace regrasp::bus {

void TeePublisher::Add(std::unique_ptr<MessagePublisher> publisher) {
  REGRASP_DEMAND(publisher != nullptr);
  targets_.push_back(publisher.get());
  owned_.push_back(std::move(publisher));
}

void TeePublisher::AddBorrowed(MessagePublisher& publisher) { targets_.push_back(&publisher); }

void TeePublisher::Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
                           std::int64_t utime) {
  for (MessagePublisher* target : targets_) target->Publish(channel, bytes, utime);
}

}  // namespace regrasp::bus
