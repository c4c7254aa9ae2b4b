#include "regrasp/app/daemon.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/bus/lcm_codec.h"
#include "regrasp/bus/plan_messages.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/cancel_t.hpp"
#include "regrasp/formats/scene_file.h"
#include "regrasp/heartbeat_t.hpp"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/planner/planner.h"

namespace regrasp::app {

// Everything the daemon holds: its queue, the running jobs' cancel flags and the worker threads,
// all behind mutex_ (the header shows none of it).
class PlanDaemon::Impl {
 public:
  Impl(bus::MessageBus& bus, DaemonOptions options);

  DaemonEnd Run(const std::atomic<bool>& stop);
  void Shutdown() noexcept;
  bool Heartbeat() noexcept;
  std::string fatal_error() const;
  DaemonCounters counters() const;
  int running() const;
  std::size_t queued() const;

 private:
  struct Job {
    std::string request_id;
    std::string scene_yaml;
    std::int32_t max_nodes = 0;
    double time_limit_s = 0.0;
    std::shared_ptr<std::atomic<bool>> cancel = std::make_shared<std::atomic<bool>>(false);
  };

  void OnRequest(const bus::BusMessage& message);
  void OnCancel(const bus::BusMessage& message);
  // Runs `handler` for a bus message: under LCM's C dispatch nothing may propagate.
  void Guarded(const char* what, const std::function<void()>& handler) noexcept;
  void WorkerLoop() noexcept;
  void RunJob(const Job& job);
  // False when the bus refused it (recorded as the fatal error); never throws.
  bool PublishStatus(const std::string& request_id, std::int8_t state,
                     const std::string& message) noexcept;
  // Keeps the first failure; later ones are consequences.
  void RecordFatal(const std::string& what) noexcept;
  bool failed() const;

  bus::MessageBus& bus_;
  DaemonOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> active_;  // running, by id
  std::set<std::string> announcing_;  // accepted, `queued` being published, not yet in queue_
  DaemonCounters counters_;
  bool shutting_down_ = false;
  std::string fatal_;  // the first failure, "" while there is none
  std::optional<std::chrono::steady_clock::time_point> last_heartbeat_;
  std::vector<std::thread> workers_;
};

PlanDaemon::Impl::Impl(bus::MessageBus& bus, DaemonOptions options)
    : bus_(bus), options_(std::move(options)) {
  REGRASP_DEMAND(options_.workers >= 1);
  bus_.Subscribe(
      options_.channels.PlanRequest(),
      [this](const bus::BusMessage& m) { Guarded("a plan request", [&] { OnRequest(m); }); },
      10000);
  bus_.Subscribe(
      options_.channels.PlanCancel(),
      [this](const bus::BusMessage& m) { Guarded("a cancel", [&] { OnCancel(m); }); }, 10000);
  for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

void PlanDaemon::Impl::RecordFatal(const std::string& what) noexcept {
  try {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (fatal_.empty()) fatal_ = what.empty() ? std::string("unknown failure") : what;
  } catch (...) {
    // Only a failed lock could land here: the failure is then lost, never thrown on.
  }
}

bool PlanDaemon::Impl::failed() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return !fatal_.empty();
}

std::string PlanDaemon::Impl::fatal_error() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return fatal_;
}

void PlanDaemon::Impl::Guarded(const char* what, const std::function<void()>& handler) noexcept {
  try {
    handler();
  } catch (const std::exception& e) {
    RecordFatal(std::string("internal error (a bug in regrasp) while handling ") + what + ": " +
                e.what());
  } catch (...) {
    RecordFatal(std::string("internal error (a bug in regrasp) while handling ") + what);
  }
}

bool PlanDaemon::Impl::PublishStatus(const std::string& request_id, std::int8_t state,
                                     const std::string& message) noexcept {
  try {
    ::regrasp::plan_status_t st{};
    st.utime = bus::NowUtime();
    st.request_id = request_id;
    st.state = state;
    st.message = message;
    st.nodes_start_tree = st.nodes_goal_tree = st.cf_transitions = 0;
    st.steps = 0;
    st.elapsed_s = 0.0;
    bus_.Publish(options_.channels.PlanStatus(), bus::EncodeLcm(st), st.utime);
    return true;
  } catch (const std::exception& e) {
    RecordFatal(e.what());
  } catch (...) {
    RecordFatal("publishing a status failed");
  }
  return false;
}

namespace {

// The longest request id accepted, in bytes (printable ASCII: one byte a character).
constexpr std::size_t kMaxRequestIdBytes = 128;

// `id` for an error message: control bytes and bytes outside ASCII as \xHH, cut at 140 bytes.
std::string EscapedId(const std::string& id) {
  std::string out;
  for (std::size_t i = 0; i < id.size() && i < kMaxRequestIdBytes + 12; ++i) {
    const auto c = static_cast<unsigned char>(id[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (id.size() > kMaxRequestIdBytes + 12) out += "...";
  return out;
}

}  // namespace

void PlanDaemon::Impl::OnRequest(const bus::BusMessage& m) {
  ::regrasp::plan_request_t req{};
  if (!bus::DecodeChecked(m.bytes, &req)) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.undecodable;
    return;
  }
  std::string problem;
  const std::string& id = req.request_id;
  const bool printable = std::all_of(id.begin(), id.end(), [](char c) {
    return static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f;
  });
  if (id.empty() || id.size() > kMaxRequestIdBytes || !printable) {
    problem = "request_id must be 1 to " + std::to_string(kMaxRequestIdBytes) +
              " printable ASCII characters, got '" + EscapedId(id) + "'";
  } else if (req.scene_yaml.size() > options_.max_scene_bytes) {
    problem = "scene_yaml is " + std::to_string(req.scene_yaml.size()) + " bytes, more than the " +
              std::to_string(options_.max_scene_bytes) + " accepted";
  } else if (req.max_nodes < 0 || req.max_nodes > 10000000) {
    problem = "max_nodes override must be 0 (the scene's) or 1..10000000, got " +
              std::to_string(req.max_nodes);
  } else if (!std::isfinite(req.time_limit_s) || req.time_limit_s < 0 || req.time_limit_s > 1e6) {
    problem = "time_limit_s override must be 0 (the scene's) or in (0, 1e6]";
  }
  std::unique_lock<std::mutex> lock(mutex_);
  ++counters_.received;
  if (problem.empty()) {
    bool duplicate = active_.count(req.request_id) > 0 || announcing_.count(req.request_id) > 0;
    for (const Job& j : queue_) duplicate = duplicate || j.request_id == req.request_id;
    if (duplicate) {
      ++counters_.rejected;
      lock.unlock();
      PublishStatus(req.request_id, ::regrasp::plan_status_t::STATE_REFUSED_DUPLICATE,
                    "refused: a request with id '" + req.request_id +
                        "' is already queued or running (that one goes on)");
      return;
    }
    if (shutting_down_)
      problem = "the daemon is shutting down";
    else if (queue_.size() >= options_.max_queue)
      problem = "queue full (" + std::to_string(options_.max_queue) +
                " requests waiting); request dropped";
  }
  if (!problem.empty()) {
    ++counters_.rejected;
    lock.unlock();
    PublishStatus(req.request_id, ::regrasp::plan_status_t::STATE_ERROR, problem);
    return;
  }
  Job job;
  job.request_id = req.request_id;
  job.scene_yaml = std::move(req.scene_yaml);
  job.max_nodes = req.max_nodes;
  job.time_limit_s = req.time_limit_s;
  // `queued` goes out before a worker can take the job (and publish `running`): a client reads
  // the first status for its id as the daemon's answer to its request (RequestFollower). The id
  // is held in announcing_ meanwhile, so a duplicate is still refused.
  announcing_.insert(job.request_id);
  lock.unlock();
  const bool announced =
      PublishStatus(job.request_id, ::regrasp::plan_status_t::STATE_QUEUED, "queued");
  lock.lock();
  announcing_.erase(job.request_id);
  const bool too_late = shutting_down_;
  if (announced && !too_late) queue_.push_back(std::move(job));
  lock.unlock();
  if (announced && too_late)
    PublishStatus(req.request_id, ::regrasp::plan_status_t::STATE_CANCELLED,
                  "cancelled: the daemon is shutting down");
  wake_.notify_one();
}

void PlanDaemon::Impl::OnCancel(const bus::BusMessage& m) {
  ::regrasp::cancel_t c{};
  if (!bus::DecodeChecked(m.bytes, &c)) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.undecodable;
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  for (auto it = queue_.begin(); it != queue_.end(); ++it) {
    if (it->request_id != c.request_id) continue;
    queue_.erase(it);
    lock.unlock();
    PublishStatus(c.request_id, ::regrasp::plan_status_t::STATE_CANCELLED,
                  "cancelled before it started");
    return;
  }
  const auto running = active_.find(c.request_id);
  if (running != active_.end()) running->second->store(true);  // the worker reports it
}

void PlanDaemon::Impl::WorkerLoop() noexcept {
  try {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return shutting_down_ || !queue_.empty(); });
        if (queue_.empty()) return;  // shutting down
        job = std::move(queue_.front());
        queue_.pop_front();
        active_[job.request_id] = job.cancel;
        if (shutting_down_) job.cancel->store(true);
      }
      RunJob(job);
      const std::lock_guard<std::mutex> lock(mutex_);
      active_.erase(job.request_id);
      ++counters_.finished;
    }
  } catch (const std::exception& e) {
    RecordFatal(std::string("internal error (a bug in regrasp) in a worker: ") + e.what());
  } catch (...) {
    RecordFatal("internal error (a bug in regrasp) in a worker");
  }
}

void PlanDaemon::Impl::RunJob(const Job& job) {
  if (!PublishStatus(job.request_id, ::regrasp::plan_status_t::STATE_RUNNING, "running")) return;
  planner::Plan plan;
  try {
    planner::Scene scene = formats::ParseScene(job.scene_yaml, "request " + job.request_id);
    if (job.max_nodes > 0) scene.planner.max_nodes = job.max_nodes;
    if (job.time_limit_s > 0) scene.planner.time_limit_s = job.time_limit_s;
    bus::PlanPublisher publisher(bus_, options_.channels, job.request_id);
    planner::PlanOptions options;
    options.cancel = job.cancel.get();
    // A node the bus refuses ends the job (and the daemon): the planner stops at its next check.
    bool bus_failed = false;
    options.on_node = [&](int tree, const planner::CfNode& node) {
      if (bus_failed) return;
      try {
        publisher.Node(tree, node);
      } catch (const bus::BusError& e) {
        bus_failed = true;
        RecordFatal(e.what());
        job.cancel->store(true);
      }
    };
    plan = planner::PlanScene(scene, options);
    if (bus_failed) return;
    if (job.cancel->load() && plan.status != planner::PlanStatus::kFound) {
      PublishStatus(job.request_id, ::regrasp::plan_status_t::STATE_CANCELLED,
                    "cancelled while running");
      return;
    }
    publisher.Finish(plan);
  } catch (const bus::BusError& e) {
    RecordFatal(e.what());
  } catch (const base::InputError& e) {
    PublishStatus(job.request_id, ::regrasp::plan_status_t::STATE_ERROR, e.what());
  } catch (const std::exception& e) {
    // A bug in one job must not take the daemon down; it is reported as such.
    PublishStatus(job.request_id, ::regrasp::plan_status_t::STATE_ERROR,
                  std::string("internal error (a bug in regrasp): ") + e.what());
  }
}

bool PlanDaemon::Impl::Heartbeat() noexcept {
  try {
    ::regrasp::heartbeat_t hb{};
    hb.utime = bus::NowUtime();
    hb.engine_id = options_.engine_id;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      hb.jobs_running = static_cast<std::int32_t>(active_.size());
      hb.jobs_queued = static_cast<std::int32_t>(queue_.size());
      hb.requests_dropped = counters_.rejected;
      hb.messages_undecodable = counters_.undecodable;
    }
    bus_.Publish(options_.channels.Heartbeat(), bus::EncodeLcm(hb), hb.utime);
    const std::lock_guard<std::mutex> lock(mutex_);
    last_heartbeat_ = std::chrono::steady_clock::now();
    return true;
  } catch (const std::exception& e) {
    RecordFatal(e.what());
  } catch (...) {
    RecordFatal("publishing the heartbeat failed");
  }
  return false;
}

DaemonEnd PlanDaemon::Impl::Run(const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.heartbeat_period_s));
  auto next = Clock::now();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (last_heartbeat_) next = *last_heartbeat_ + period;
  }
  try {
    while (!stop.load() && !failed()) {
      if (Clock::now() >= next) {
        if (!Heartbeat()) break;
        next += period;
      }
      bus_.Handle(100);
    }
    // What arrived before the stop is answered: every message LCM already holds is handled
    // (queued, or refused) before Shutdown cancels the queue. Bounded, against a flood.
    for (int i = 0; i < 1000000 && !failed() && bus_.Handle(0) > 0; ++i) {
    }
  } catch (const std::exception& e) {
    RecordFatal(std::string("internal error (a bug in regrasp) in the bus loop: ") + e.what());
  }
  return failed() ? DaemonEnd::kBusFailed : DaemonEnd::kStopped;
}

void PlanDaemon::Impl::Shutdown() noexcept {
  std::vector<std::string> dropped;
  try {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (shutting_down_ && workers_.empty()) return;
      shutting_down_ = true;
      for (const Job& j : queue_) dropped.push_back(j.request_id);
      queue_.clear();
      for (auto& [id, flag] : active_) flag->store(true);
    }
  } catch (...) {
    RecordFatal("internal error (a bug in regrasp) while shutting down");
  }
  for (const std::string& id : dropped)
    PublishStatus(id, ::regrasp::plan_status_t::STATE_CANCELLED,
                  "cancelled: the daemon is shutting down");
  wake_.notify_all();
  for (std::thread& t : workers_) {
    try {
      t.join();
    } catch (...) {
      RecordFatal("internal error (a bug in regrasp): a worker could not be joined");
    }
  }
  workers_.clear();
  Heartbeat();
}

DaemonCounters PlanDaemon::Impl::counters() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

int PlanDaemon::Impl::running() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(active_.size());
}

std::size_t PlanDaemon::Impl::queued() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

PlanDaemon::PlanDaemon(bus::MessageBus& bus, DaemonOptions options)
    : impl_(std::make_unique<Impl>(bus, std::move(options))) {}

PlanDaemon::~PlanDaemon() { Shutdown(); }

DaemonEnd PlanDaemon::Run(const std::atomic<bool>& stop) { return impl_->Run(stop); }
void PlanDaemon::Shutdown() noexcept { impl_->Shutdown(); }
bool PlanDaemon::Heartbeat() noexcept { return impl_->Heartbeat(); }
std::string PlanDaemon::fatal_error() const { return impl_->fatal_error(); }
DaemonCounters PlanDaemon::counters() const { return impl_->counters(); }
int PlanDaemon::running() const { return impl_->running(); }
std::size_t PlanDaemon::queued() const { return impl_->queued(); }

}  // namespace regrasp::app
