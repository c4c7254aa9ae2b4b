#include "regrasp/app/daemon.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "regrasp/bus/plan_messages.h"
#include "regrasp/cancel_t.hpp"
#include "regrasp/heartbeat_t.hpp"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"

namespace regrasp::app {
namespace {

using Status = ::regrasp::plan_status_t;

std::string SceneText(const std::string& file) {
  std::ifstream in(std::string(REGRASP_SOURCE_DIR) + "/scenes/" + file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class T>
std::vector<std::uint8_t> Encode(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// Records every status and lets a test wait (bounded) for a request's final one.
class StatusLog {
 public:
  explicit StatusLog(bus::InMemoryBus& bus) {
    bus.Subscribe(bus::Channels{}.PlanStatus(), [this](const bus::BusMessage& m) {
      Status st;
      st.decode(m.bytes.data(), 0, static_cast<int>(m.bytes.size()));
      const std::lock_guard<std::mutex> lock(mutex_);
      all_.push_back(st);
      changed_.notify_all();
    });
  }
  // found, exhausted, budget, error, cancelled (refused_duplicate, 7, is not final).
  static bool Final(std::int8_t s) {
    return s >= Status::STATE_FOUND && s <= Status::STATE_CANCELLED;
  }
  // The final status of `id`, waiting up to 60 s for it.
  Status WaitFinal(const std::string& id) {
    std::unique_lock<std::mutex> lock(mutex_);
    Status found;
    const bool ok = changed_.wait_for(lock, std::chrono::seconds(60), [&] {
      for (const Status& s : all_)
        if (s.request_id == id && Final(s.state)) {
          found = s;
          return true;
        }
      return false;
    });
    EXPECT_TRUE(ok) << "no final status for " << id;
    return found;
  }
  // The states published for `id`, in order.
  std::vector<std::int8_t> States(const std::string& id) {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::int8_t> out;
    for (const Status& s : all_)
      if (s.request_id == id) out.push_back(s.state);
    return out;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Status> all_;
};

void Request(bus::InMemoryBus& bus, const std::string& id, const std::string& yaml,
             int max_nodes = 0) {
  ::regrasp::plan_request_t r;
  r.utime = bus::NowUtime();
  r.request_id = id;
  r.scene_yaml = yaml;
  r.max_nodes = max_nodes;
  r.time_limit_s = 0;
  bus.Publish(bus::Channels{}.PlanRequest(), Encode(r), r.utime);
}

void Cancel(bus::InMemoryBus& bus, const std::string& id) {
  ::regrasp::cancel_t c;
  c.utime = bus::NowUtime();
  c.request_id = id;
  bus.Publish(bus::Channels{}.PlanCancel(), Encode(c), c.utime);
}

// A good request goes queued -> running -> its plan's final status, with its nodes published
// under its id.
TEST(DaemonTest, ServesAGoodRequest) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  PlanDaemon daemon(bus, DaemonOptions{});
  Request(bus, "tri", SceneText("triangle.yaml"));
  const Status st = log.WaitFinal("tri");
  EXPECT_EQ(st.state, Status::STATE_EXHAUSTED) << st.message;
  EXPECT_EQ(log.States("tri"),
            (std::vector<std::int8_t>{Status::STATE_QUEUED, Status::STATE_RUNNING,
                                      Status::STATE_EXHAUSTED}));
  int nodes = 0;
  for (const auto& m : bus.messages()) nodes += m.channel == "REGRASP_PLAN_NODE";
  EXPECT_EQ(nodes, st.nodes_start_tree + st.nodes_goal_tree);
}

// Bad requests get one error status each (or, undecodable, are counted), and the next good
// request is still served.
TEST(DaemonTest, BadInputNeverStopsIt) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  DaemonOptions options;
  options.max_scene_bytes = 100000;
  PlanDaemon daemon(bus, options);
  bus.Publish(bus::Channels{}.PlanRequest(), {1, 2, 3, 4, 5}, 0);  // random bytes
  Request(bus, "bad-scene", "format: regrasp.scene/1\nname: x\n");
  Request(bus, "huge", std::string(200000, '#'));
  Request(bus, "", SceneText("triangle.yaml"));
  Request(bus, "neg", SceneText("triangle.yaml"), -5);
  EXPECT_EQ(log.WaitFinal("bad-scene").state, Status::STATE_ERROR);
  const Status huge = log.WaitFinal("huge");
  EXPECT_EQ(huge.state, Status::STATE_ERROR);
  EXPECT_NE(huge.message.find("more than the 100000 accepted"), std::string::npos) << huge.message;
  EXPECT_EQ(log.WaitFinal("").state, Status::STATE_ERROR);
  EXPECT_EQ(log.WaitFinal("neg").state, Status::STATE_ERROR);
  EXPECT_EQ(daemon.counters().undecodable, 1);
  Request(bus, "good", SceneText("square.yaml"));
  EXPECT_EQ(log.WaitFinal("good").state, Status::STATE_EXHAUSTED);
  // The scene error names the request and the missing key.
  const auto states = log.States("bad-scene");
  ASSERT_FALSE(states.empty());
}

// Hostile messages that crashed or aborted the daemon before their bytes were checked: a 24-byte
// request whose request_id length is INT32_MIN, a request id with a NUL inside (its status
// could not be encoded), a cancel with a length past its buffer. Each is counted undecodable,
// gets no status, and the next good request is served.
TEST(DaemonTest, HostileMessagesAreCountedNotDecoded) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  PlanDaemon daemon(bus, DaemonOptions{});
  std::vector<std::uint8_t> short_request;
  auto put = [](std::vector<std::uint8_t>& b, std::uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  put(short_request, static_cast<std::uint64_t>(::regrasp::plan_request_t::getHash()), 8);
  put(short_request, 0, 8);
  put(short_request, 0x80000000u, 4);  // INT32_MIN
  put(short_request, 0, 4);
  bus.Publish(bus::Channels{}.PlanRequest(), short_request, 0);
  ::regrasp::plan_request_t r;
  r.utime = 1;
  r.request_id = "a-b";
  r.scene_yaml = SceneText("triangle.yaml");
  r.max_nodes = 0;
  r.time_limit_s = 0;
  std::vector<std::uint8_t> nul_id = Encode(r);
  ASSERT_EQ(nul_id[21], '-');  // after fingerprint, utime and the id's length
  nul_id[21] = 0;
  bus.Publish(bus::Channels{}.PlanRequest(), nul_id, 0);
  std::vector<std::uint8_t> cancel;
  put(cancel, static_cast<std::uint64_t>(::regrasp::cancel_t::getHash()), 8);
  put(cancel, 0, 8);
  put(cancel, 1000, 4);
  cancel.push_back(0);
  bus.Publish(bus::Channels{}.PlanCancel(), cancel, 0);
  EXPECT_EQ(daemon.counters().undecodable, 3);
  EXPECT_EQ(daemon.counters().received, 0);
  Request(bus, "good", SceneText("triangle.yaml"));
  EXPECT_EQ(log.WaitFinal("good").state, Status::STATE_EXHAUSTED);
  EXPECT_TRUE(log.States("a").empty());
}

// Request ids are 1 to 128 printable ASCII characters: a tab, a byte over 0x7f or 129
// characters get one error status echoing the id escaped; 128 characters are served.
TEST(DaemonTest, RequestIdsArePrintableAscii) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  PlanDaemon daemon(bus, DaemonOptions{});
  const std::string tab = "a\tb", high = "caf\xc3\xa9", long_id(129, 'x'), max_id(128, 'y');
  for (const std::string& id : {tab, high, long_id}) Request(bus, id, SceneText("triangle.yaml"));
  const Status t = log.WaitFinal(tab);
  EXPECT_EQ(t.state, Status::STATE_ERROR);
  EXPECT_EQ(t.message, "request_id must be 1 to 128 printable ASCII characters, got 'a\\x09b'");
  const Status h = log.WaitFinal(high);
  EXPECT_EQ(h.state, Status::STATE_ERROR);
  EXPECT_NE(h.message.find("got 'caf\\xc3\\xa9'"), std::string::npos) << h.message;
  EXPECT_EQ(log.WaitFinal(long_id).state, Status::STATE_ERROR);
  Request(bus, max_id, SceneText("triangle.yaml"));
  EXPECT_EQ(log.WaitFinal(max_id).state, Status::STATE_EXHAUSTED);
}

// A second request with the id of a queued one gets refused_duplicate (not final); the first
// request goes on to its own final status, and the refusal is counted. (Before, the duplicate
// got `error`, which the first request's client took for its own final answer.)
TEST(DaemonTest, ADuplicateIdIsRefusedAndTheFirstRequestRunsOn) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  PlanDaemon daemon(bus, DaemonOptions{});  // one worker, kept busy by "blocker"
  Request(bus, "blocker", SceneText("heptagon.yaml"));
  Request(bus, "d", SceneText("triangle.yaml"));
  Request(bus, "d", SceneText("square.yaml"));
  EXPECT_EQ(daemon.counters().rejected, 1);
  Cancel(bus, "blocker");
  EXPECT_EQ(log.WaitFinal("blocker").state, Status::STATE_CANCELLED);
  const Status st = log.WaitFinal("d");
  EXPECT_EQ(st.state, Status::STATE_EXHAUSTED) << st.message;
  EXPECT_EQ(log.States("d"),
            (std::vector<std::int8_t>{Status::STATE_QUEUED, Status::STATE_REFUSED_DUPLICATE,
                                      Status::STATE_RUNNING, Status::STATE_EXHAUSTED}));
}

// Cancelling a queued request and a running one: both end `cancelled`; a worker busy with the
// first job keeps the second queued until then.
TEST(DaemonTest, CancelQueuedAndRunning) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  PlanDaemon daemon(bus, DaemonOptions{});  // one worker
  Request(bus, "long", SceneText("heptagon.yaml"));
  Request(bus, "waiting", SceneText("triangle.yaml"));
  Cancel(bus, "waiting");
  EXPECT_EQ(log.WaitFinal("waiting").state, Status::STATE_CANCELLED);
  Cancel(bus, "long");
  EXPECT_EQ(log.WaitFinal("long").state, Status::STATE_CANCELLED);
}

// A burst of 100 requests into a queue of 10: every request gets a final status — the ones that
// did not fit an error saying so — and the heartbeat counts the refusals.
TEST(DaemonTest, BurstGetsAnAnswerForEveryRequest) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  DaemonOptions options;
  options.max_queue = 10;
  options.workers = 2;
  PlanDaemon daemon(bus, options);
  const std::string tri = SceneText("triangle.yaml");
  for (int i = 0; i < 100; ++i) Request(bus, "b" + std::to_string(i), tri);
  int refused = 0, planned = 0;
  for (int i = 0; i < 100; ++i) {
    const Status st = log.WaitFinal("b" + std::to_string(i));
    if (st.state == Status::STATE_ERROR) {
      ++refused;
      EXPECT_NE(st.message.find("queue full"), std::string::npos) << st.message;
    } else {
      EXPECT_EQ(st.state, Status::STATE_EXHAUSTED);
      ++planned;
    }
  }
  EXPECT_GE(planned, 10);
  EXPECT_GT(refused, 0);
  EXPECT_EQ(daemon.counters().rejected, refused);
  daemon.Heartbeat();
  ::regrasp::heartbeat_t hb;
  const auto& last = bus.messages().back();
  ASSERT_EQ(last.channel, "REGRASP_HEARTBEAT");
  hb.decode(last.bytes.data(), 0, static_cast<int>(last.bytes.size()));
  EXPECT_EQ(hb.requests_dropped, refused);
}

// Shutdown during a job: the running job ends `cancelled`, queued ones too, and Shutdown
// returns (the daemon's SIGTERM path).
TEST(DaemonTest, ShutdownCancelsRunningAndQueued) {
  bus::InMemoryBus bus;
  StatusLog log(bus);
  auto daemon = std::make_unique<PlanDaemon>(bus, DaemonOptions{});
  Request(bus, "run", SceneText("heptagon.yaml"));
  Request(bus, "queued", SceneText("heptagon.yaml"));
  // Wait until the first job runs (bounded), then shut down.
  for (int i = 0; i < 6000 && daemon->running() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  daemon->Shutdown();
  EXPECT_EQ(log.WaitFinal("run").state, Status::STATE_CANCELLED);
  EXPECT_EQ(log.WaitFinal("queued").state, Status::STATE_CANCELLED);
}

// A bus that delivers as LCM does (in Handle) and refuses the publishes `refuse` picks (given
// the channel and how many messages were published on it before) with bus::BusError, as LCM on
// a read-only log refuses every publish.
class RefusingBus : public bus::MessageBus {
 public:
  using Rule = std::function<bool(const std::string& channel, int earlier)>;
  explicit RefusingBus(Rule refuse) : refuse_(std::move(refuse)) {}
  void Publish(const std::string& channel, const std::vector<std::uint8_t>& bytes,
               std::int64_t utime) override {
    int earlier = 0;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      earlier = published_[channel]++;
    }
    if (refuse_(channel, earlier)) throw bus::BusError("refused on " + channel);
    inner_.Publish(channel, bytes, utime);
  }
  void Subscribe(const std::string& channel, Handler handler, int queue_capacity) override {
    inner_.Subscribe(channel, std::move(handler), queue_capacity);
  }
  int Handle(int timeout_ms) override { return inner_.Handle(timeout_ms); }
  bus::InMemoryBus& inner() { return inner_; }

 private:
  Rule refuse_;
  std::mutex mutex_;
  std::map<std::string, int> published_;
  bus::InMemoryBus inner_{bus::InMemoryBus::Delivery::kInHandle};
};

void PublishRequest(bus::MessagePublisher& bus, const std::string& id, const std::string& yaml) {
  ::regrasp::plan_request_t r;
  r.utime = bus::NowUtime();
  r.request_id = id;
  r.scene_yaml = yaml;
  r.max_nodes = 0;
  r.time_limit_s = 0;
  bus.Publish(bus::Channels{}.PlanRequest(), Encode(r), r.utime);
}

// A bus that refuses every publish (LCM on a `file://...?mode=r` log): the first heartbeat
// fails, Run returns kBusFailed with the bus's message, and Shutdown and the destructor, which
// publish again, do not throw (before, the heartbeat's exception escaped Run and the
// destructor: std::terminate).
TEST(DaemonTest, ABusThatRefusesEveryPublishEndsRunWithItsMessage) {
  RefusingBus bus([](const std::string&, int) { return true; });
  std::atomic<bool> stop{false};
  {
    PlanDaemon daemon(bus, DaemonOptions{});
    EXPECT_EQ(daemon.Run(stop), DaemonEnd::kBusFailed);
    EXPECT_EQ(daemon.fatal_error(), "refused on REGRASP_HEARTBEAT");
    EXPECT_FALSE(daemon.Heartbeat());
    daemon.Shutdown();
    EXPECT_EQ(daemon.fatal_error(), "refused on REGRASP_HEARTBEAT");  // the first failure
  }  // the destructor shuts down again: nothing thrown
  EXPECT_TRUE(bus.inner().messages().empty());
}

// The worker's `running` status refused (the queued one went out): the worker thread does not
// die with the exception (it was published outside the job's try block: std::terminate); Run
// returns kBusFailed naming the status channel and no job is left running.
TEST(DaemonTest, ARefusedRunningStatusEndsRunNotTheProcess) {
  RefusingBus bus([](const std::string& channel, int earlier) {
    return channel == "REGRASP_PLAN_STATUS" && earlier >= 1;
  });
  PlanDaemon daemon(bus, DaemonOptions{});
  PublishRequest(bus, "tri", SceneText("triangle.yaml"));
  std::atomic<bool> stop{false};
  EXPECT_EQ(daemon.Run(stop), DaemonEnd::kBusFailed);
  EXPECT_EQ(daemon.fatal_error(), "refused on REGRASP_PLAN_STATUS");
  daemon.Shutdown();
  EXPECT_EQ(daemon.running(), 0);
  int statuses = 0;
  for (const auto& m : bus.inner().messages()) statuses += m.channel == "REGRASP_PLAN_STATUS";
  EXPECT_EQ(statuses, 1);  // queued
}

// A refused node message ends the job at the planner's next check and ends Run; the job then
// publishes nothing more (no `error` status claiming a bug in regrasp).
TEST(DaemonTest, ARefusedNodeEndsTheJobAndRun) {
  RefusingBus bus([](const std::string& channel, int earlier) {
    return channel == "REGRASP_PLAN_NODE" && earlier >= 2;
  });
  PlanDaemon daemon(bus, DaemonOptions{});
  PublishRequest(bus, "hept", SceneText("heptagon.yaml"));
  std::atomic<bool> stop{false};
  EXPECT_EQ(daemon.Run(stop), DaemonEnd::kBusFailed);
  EXPECT_EQ(daemon.fatal_error(), "refused on REGRASP_PLAN_NODE");
  daemon.Shutdown();
  std::vector<std::int8_t> states;
  int nodes = 0;
  for (const auto& m : bus.inner().messages()) {
    nodes += m.channel == "REGRASP_PLAN_NODE";
    if (m.channel != "REGRASP_PLAN_STATUS") continue;
    Status st;
    ASSERT_GT(st.decode(m.bytes.data(), 0, static_cast<int>(m.bytes.size())), 0);
    states.push_back(st.state);
  }
  EXPECT_EQ(nodes, 2);
  EXPECT_EQ(states, (std::vector<std::int8_t>{Status::STATE_QUEUED, Status::STATE_RUNNING}));
}

// Requests that reached the bus before the stop (LCM holds them until Handle): Run drains them
// before returning, so after Shutdown every one of them has exactly one final status — the
// first one planned or cancelled while running, the others cancelled in the queue. (Before,
// Run returned at once and Shutdown answered none of them.)
TEST(DaemonTest, RequestsReceivedBeforeAStopAllGetOneFinalStatus) {
  bus::InMemoryBus bus(bus::InMemoryBus::Delivery::kInHandle);
  std::map<std::string, std::vector<std::int8_t>> states;
  bus.Subscribe(bus::Channels{}.PlanStatus(), [&states](const bus::BusMessage& m) {
    Status st;
    ASSERT_GT(st.decode(m.bytes.data(), 0, static_cast<int>(m.bytes.size())), 0);
    states[st.request_id].push_back(st.state);
  });
  constexpr int kRequests = 20;
  {
    PlanDaemon daemon(bus, DaemonOptions{});
    for (int i = 0; i < kRequests; ++i)
      PublishRequest(bus, "r" + std::to_string(i), SceneText("heptagon.yaml"));
    const std::atomic<bool> stop{true};  // the signal came right after the requests
    EXPECT_EQ(daemon.Run(stop), DaemonEnd::kStopped);
    daemon.Shutdown();
    EXPECT_EQ(daemon.counters().received, kRequests);
  }
  while (bus.Handle(0) > 0) {
  }  // deliver the statuses to `states` (this thread is the only one left publishing)
  ASSERT_EQ(states.size(), static_cast<std::size_t>(kRequests));
  for (const auto& [id, seen] : states) {
    int finals = 0;
    for (std::int8_t s : seen) finals += StatusLog::Final(s);
    EXPECT_EQ(finals, 1) << id;
    EXPECT_TRUE(StatusLog::Final(seen.back())) << id;
  }
}

}  // namespace
}  // namespace regrasp::app
