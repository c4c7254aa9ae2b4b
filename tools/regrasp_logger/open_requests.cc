// The logger's open requests (open_requests.h).
#include "open_requests.h"

#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/number_text.h"

namespace regrasp::logger {

OpenRequests::OpenRequests(OpenRequestLimits limits) : limits_(limits) {
  REGRASP_DEMAND_MSG(limits_.max_open >= 1, "OpenRequestLimits::max_open must be >= 1");
  REGRASP_DEMAND_MSG(limits_.max_age_s > 0, "OpenRequestLimits::max_age_s must be > 0 seconds");
}

Eviction OpenRequests::EvictOldest(std::string reason) {
  Eviction e{std::move(order_.front().id), std::move(reason)};
  where_.erase(e.id);
  order_.pop_front();
  ++evicted_;
  return e;
}

std::vector<Eviction> OpenRequests::Heard(const std::string& id, double t_s) {
  if (const auto it = where_.find(id); it != where_.end()) {
    it->second->last_s = t_s;
    order_.splice(order_.end(), order_, it->second);  // now the most recently heard
    return {};
  }
  std::vector<Eviction> out;
  // Room first, so that the new id is never the one evicted.
  while (order_.size() >= limits_.max_open)
    out.push_back(EvictOldest("more than " + std::to_string(limits_.max_open) + " requests open"));
  order_.push_back({id, t_s});
  where_.emplace(id, std::prev(order_.end()));
  return out;
}

std::vector<Eviction> OpenRequests::Expire(double now_s) {
  std::vector<Eviction> out;
  while (!order_.empty() && now_s - order_.front().last_s > limits_.max_age_s)
    out.push_back(
        EvictOldest("no message for more than " + base::ShortestDouble(limits_.max_age_s) + " s"));
  return out;
}

void OpenRequests::Close(const std::string& id) {
  const auto it = where_.find(id);
  if (it == where_.end()) return;
  order_.erase(it->second);
  where_.erase(it);
}

}  // namespace regrasp::logger
