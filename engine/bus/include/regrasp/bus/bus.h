// The message bus the engine publishes on (issue: the planner broadcasts its nodes and
// trajectories over LCM). Messages are already-encoded LCM bytes on named channels; no LCM type
// appears here, and no lcm::LCM call lives outside this layer's src/.
//
// Two interfaces: MessagePublisher only publishes (what the plan and progress publishers need);
// MessageBus also subscribes and dispatches (what the daemon and the logger need).
//
// Three implementations:
//  - LCM (OpenLcmBus, a MessageBus): a real lcm::LCM on a URL (udpm://..., file://...); the URL
//  comes from
//    --lcm-url or, if empty, LCM_DEFAULT_URL (LCM's own rule). A bus that is not good() is bad
//    input and throws InputError naming the URL.
//  - in-memory (InMemoryBus, a MessageBus): records every message and hands it to subscribers
//    inside Publish, or (Delivery::kInHandle) inside Handle as LCM does; for unit tests (no
//    network).
//  - LCM log file (OpenLogFileBus, a MessagePublisher only): writes a standard LCM event log
//  (lcm-logplayer replays it)
//    with the timestamps the engine gives, not the wall clock at write time.
//
// A publish the bus refuses (LCM's publish fails, e.g. on a read-only `file://...?mode=r` log;
// a log write fails) throws BusError: neither bad input nor a bug in regrasp, but the end of
// the bus for whoever publishes. A program reports it in one line and exits 2.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace regrasp::bus {

/// The bus refused a publish. what() is one line naming the channel (and the URL or file).
class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Channel names, with an optional suffix ("_<suffix>") for several engines on one network.
struct Channels {
  std::string suffix;
  std::string Name(const std::string& base) const {
    return suffix.empty() ? base : base + "_" + suffix;
  }
  std::string PlanRequest() const { return Name("REGRASP_PLAN_REQUEST"); }
  std::string PlanNode() const { return Name("REGRASP_PLAN_NODE"); }
  std::string PlanTrajectory() const { return Name("REGRASP_PLAN_TRAJECTORY"); }
  std::string PlanStatus() const { return Name("REGRASP_PLAN_STATUS"); }
  std::string PlanCancel() const { return Name("REGRASP_PLAN_CANCEL"); }
  std::string Heartbeat() const { return Name("REGRASP_HEARTBEAT"); }
  /// `regrasp evolve`'s progress (bus/evolve_messages.h), named here so that a recorder of
  /// every engine channel (regrasp-logger) needs no part of the reaching experiment.
  std::string EvoProgress() const { return Name("REGRASP_EVO_PROGRESS"); }
};

struct BusMessage {
  std::string channel;
  std::vector<std::uint8_t> bytes;
  /// Microseconds since the Unix epoch: the publisher's stamp (in-memory, log) or the receive
  /// time (LCM).
  std::int64_t utime = 0;
};

/// Where encoded messages go.
class MessagePublisher {
 public:
  virtual ~MessagePublisher() = default;
  /// Publishes encoded bytes; `utime` (microseconds since the Unix epoch) is the message's own
  /// time stamp, used by the log file bus. Safe to call from several threads. Throws BusError
  /// when the bus refuses the message.
  virtual void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
                       std::int64_t utime) = 0;
};

/// MessageBus::Handle's answer when the bus has ended.
inline constexpr int kBusEnded = -1;

/// A publisher that also delivers messages to subscribers.
class MessageBus : public MessagePublisher {
 public:
  using Handler = std::function<void(const BusMessage&)>;
  /// Calls `handler` for every later message on `channel` (an exact channel name). For LCM,
  /// handlers run inside Handle(); `queue_capacity` messages wait there at most (LCM discards
  /// the newest beyond it).
  virtual void Subscribe(const std::string& channel, Handler handler,
                         int queue_capacity = 1000) = 0;
  /// Dispatches waiting messages for up to `timeout_ms`; returns the number handled (0 on a
  /// timeout), or kBusEnded when nothing can arrive any more (LCM: the end of a
  /// `file://...?mode=r` log, or a failed receive). The in-memory bus delivers inside Publish
  /// and returns 0 here.
  virtual int Handle(int timeout_ms) = 0;
};

class InMemoryBus : public MessageBus {
 public:
  using Message = BusMessage;
  /// When subscribers get a message.
  enum class Delivery {
    kInPublish,  // before Publish returns, on the publishing thread; Handle does nothing
    kInHandle,   // as LCM: Publish queues it, Handle delivers it (on the thread calling Handle)
  };

  explicit InMemoryBus(Delivery delivery = Delivery::kInPublish) : delivery_(delivery) {}

  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t utime) override;
  /// Every later message on `channel` goes to `handler` (see Delivery).
  void Subscribe(const std::string& channel, Handler handler, int queue_capacity = 1000) override;
  /// kInHandle: delivers the oldest queued message, waiting up to `timeout_ms` for one; 1 when
  /// one was delivered, 0 on a timeout. kInPublish: 0 at once.
  int Handle(int timeout_ms) override;
  /// Everything published so far, in order. Not to be called while another thread publishes.
  const std::vector<Message>& messages() const { return messages_; }

 private:
  void Deliver(const Message& message);

  const Delivery delivery_;
  std::mutex mutex_;
  std::condition_variable queued_;
  std::vector<Message> messages_;
  std::deque<Message> pending_;  // kInHandle: published, not yet handled
  std::multimap<std::string, Handler> handlers_;
};

/// A real LCM bus. Throws InputError when LCM cannot be initialised on `url`.
std::unique_ptr<MessageBus> OpenLcmBus(const std::string& url);

/// An LCM log file at `path` (created, or a regular file there truncated), never written through
/// a symbolic link (base::OutputDirectory::OpenFile). Throws InputError when it cannot be
/// opened: "<path>: is a symbolic link; refusing to write through it" (`path` or its directory),
/// "<path>: not a regular file", "<path>: cannot write: <reason>".
std::unique_ptr<MessagePublisher> OpenLogFileBus(const std::filesystem::path& path);

}  // namespace regrasp::bus
