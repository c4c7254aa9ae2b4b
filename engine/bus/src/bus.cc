#include "regrasp/bus/bus.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <lcm/lcm-cpp.hpp>
#include <string>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"

namespace regrasp::bus {

void InMemoryBus::Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
                          std::int64_t utime) {
  Message message{channel, bytes, utime};
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(message);
    if (delivery_ == Delivery::kInHandle) {
      pending_.push_back(std::move(message));
      queued_.notify_all();
      return;
    }
  }
  Deliver(message);
}

void InMemoryBus::Deliver(const Message& message) {
  std::vector<Handler> to_call;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto range = handlers_.equal_range(message.channel);
    for (auto it = range.first; it != range.second; ++it) to_call.push_back(it->second);
  }
  for (const Handler& h : to_call) h(message);  // outside the lock: a handler may publish
}

int InMemoryBus::Handle(int timeout_ms) {
  if (delivery_ == Delivery::kInPublish) return 0;
  Message message;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!queued_.wait_for(lock, std::chrono::milliseconds(std::max(0, timeout_ms)),
                          [this] { return !pending_.empty(); }))
      return 0;
    message = std::move(pending_.front());
    pending_.pop_front();
  }
  Deliver(message);
  return 1;
}

void InMemoryBus::Subscribe(const std::string& channel, Handler handler, int) {
  const std::lock_guard<std::mutex> lock(mutex_);
  handlers_.emplace(channel, std::move(handler));
}

namespace {

// LCM prints its own complaint for an unknown provider; refuse those before it is asked, so
// the user sees one line.
const std::string& CheckedUrl(const std::string& url) {
  if (url.empty()) return url;  // LCM_DEFAULT_URL, or LCM's default
  for (const char* scheme : {"udpm://", "file://", "memq://", "tcpq://"})
    if (url.rfind(scheme, 0) == 0) return url;
  throw base::InputError("--lcm-url " + url +
                         ": LCM could not be initialised on this URL (providers: udpm://, "
                         "file://, memq://, tcpq://)");
}

class LcmBus : public MessageBus {
 public:
  explicit LcmBus(const std::string& url)
      : lcm_(CheckedUrl(url)), url_(url.empty() ? std::string("(LCM_DEFAULT_URL)") : url) {
    if (!lcm_.good())
      throw base::InputError("--lcm-url " + url_ + ": LCM could not be initialised on this URL");
  }
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t) override {
    const std::lock_guard<std::mutex> lock(publish_mutex_);
    if (lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size())) != 0)
      throw BusError("--lcm-url " + url_ + ": LCM could not publish on " + channel);
  }
  void Subscribe(const std::string& channel, Handler handler, int queue_capacity) override {
    handlers_.push_back(std::make_unique<Handler>(std::move(handler)));
    // The channel is a regular expression to LCM: match this name exactly.
    std::string pattern;
    for (char c : channel) {
      if (std::string("\\^$.|?*+()[]{}").find(c) != std::string::npos) pattern += '\\';
      pattern += c;
    }
    lcm::Subscription* sub =
        lcm_.subscribeFunction(pattern, &LcmBus::Dispatch, handlers_.back().get());
    REGRASP_DEMAND(sub != nullptr);
    sub->setQueueCapacity(queue_capacity);
  }
  int Handle(int timeout_ms) override {
    const int status = lcm_.handleTimeout(timeout_ms);
    return status > 0 ? 1 : status == 0 ? 0 : kBusEnded;
  }

 private:
  static void Dispatch(const lcm::ReceiveBuffer* rbuf, const std::string& channel,
                       Handler* handler) {
    const auto* data = static_cast<const std::uint8_t*>(rbuf->data);
    (*handler)(BusMessage{channel, std::vector<std::uint8_t>(data, data + rbuf->data_size),
                          rbuf->recv_utime});
  }
  lcm::LCM lcm_;
  std::string url_;  // for messages
  std::mutex publish_mutex_;
  std::vector<std::unique_ptr<Handler>> handlers_;
};

class LogFileBus : public MessagePublisher {
 public:
  explicit LogFileBus(const std::filesystem::path& path)
      : log_(SafePath(path), "w"), path_(path.string()) {
    if (fd_ >= 0) ::close(fd_);  // LCM holds its own descriptor of the same file now
    fd_ = -1;
    if (!log_.good())
      throw base::InputError(path.string() + ": cannot open the LCM log for writing");
  }
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t utime) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    lcm::LogEvent event;
    event.eventnum = next_++;
    event.timestamp = utime;
    event.channel = channel;
    event.datalen = static_cast<std::int32_t>(bytes.size());
    event.data = const_cast<std::uint8_t*>(bytes.data());
    if (log_.writeEvent(&event) != 0)
      throw BusError(path_ + ": cannot write to the LCM log (" + channel + ")");
  }

 private:
  // LCM opens the log by name (fopen, which follows symlinks): the file is opened here first,
  // never through a symlink (base::OutputDirectory::OpenFile), and LCM is given the name of
  // that open file, /proc/self/fd/N, which is the file itself whatever its name becomes.
  std::string SafePath(const std::filesystem::path& path) {
    fd_ = base::OutputDirectory::Of(path).OpenFile(path.filename().string());
    return "/proc/self/fd/" + std::to_string(fd_);
  }

  int fd_ = -1;  // declared before log_: SafePath sets it while log_ is made
  std::mutex mutex_;
  lcm::LogFile log_;
  std::string path_;
  std::int64_t next_ = 0;
};

}  // namespace

std::unique_ptr<MessageBus> OpenLcmBus(const std::string& url) {
  return std::make_unique<LcmBus>(url);
}

std::unique_ptr<MessagePublisher> OpenLogFileBus(const std::filesystem::path& path) {
  return std::make_unique<LogFileBus>(path);
}

}  // namespace regrasp::bus
