#include "regrasp/io/bus.h"

#include <lcm/lcm-cpp.hpp>

#include "regrasp/geometry/check.h"

namespace regrasp::io {

void InMemoryBus::Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes, std::int64_t utime) {
  messages_.push_back({channel, bytes, utime});
  const auto range = handlers_.equal_range(channel);
  for (auto it = range.first; it != range.second; ++it) it->second(messages_.back());
}

void InMemoryBus::Subscribe(const std::string& channel, Handler handler) {
  handlers_.emplace(channel, std::move(handler));
}

namespace {

// LCM prints its own complaint for an unknown provider; refuse those before it is asked, so
// the user sees one line.
const std::string& CheckedUrl(const std::string& url) {
  if (url.empty()) return url;  // LCM_DEFAULT_URL, or LCM's default
  for (const char* scheme : {"udpm://", "file://", "memq://", "tcpq://"})
    if (url.rfind(scheme, 0) == 0) return url;
  throw InputError("--lcm-url " + url + ": LCM could not be initialised on this URL (providers: udpm://, "
                   "file://, memq://, tcpq://)");
}

class LcmBus : public MessageBus {
 public:
  explicit LcmBus(const std::string& url) : lcm_(CheckedUrl(url)) {
    if (!lcm_.good())
      throw InputError("--lcm-url " + (url.empty() ? std::string("(LCM_DEFAULT_URL)") : url) +
                       ": LCM could not be initialised on this URL");
  }
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes, std::int64_t) override {
    REGRASP_DEMAND_MSG(lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size())) == 0,
                       "lcm publish failed on " + channel);
  }

 private:
  lcm::LCM lcm_;
};

class LogFileBus : public MessageBus {
 public:
  explicit LogFileBus(const std::filesystem::path& path) : log_(path.string(), "w") {
    if (!log_.good()) throw InputError(path.string() + ": cannot open the LCM log for writing");
  }
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes, std::int64_t utime) override {
    lcm::LogEvent event;
    event.eventnum = next_++;
    event.timestamp = utime;
    event.channel = channel;
    event.datalen = static_cast<std::int32_t>(bytes.size());
    event.data = const_cast<std::uint8_t*>(bytes.data());
    REGRASP_DEMAND_MSG(log_.writeEvent(&event) == 0, "cannot write to the LCM log");
  }

 private:
  lcm::LogFile log_;
  std::int64_t next_ = 0;
};

}  // namespace

std::unique_ptr<MessageBus> OpenLcmBus(const std::string& url) { return std::make_unique<LcmBus>(url); }

std::unique_ptr<MessageBus> OpenLogFileBus(const std::filesystem::path& path) {
  return std::make_unique<LogFileBus>(path);
}

}  // namespace regrasp::io
