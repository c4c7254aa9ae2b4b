// `regrasp serve`: the headless engine daemon. It plans the requests that arrive on the bus
// (regrasp.plan_request_t on REGRASP_PLAN_REQUEST[_suffix]) with a fixed pool of worker
// threads, publishes each job's nodes, trajectory and status tagged with its request id,
// honours cancel requests, and publishes a heartbeat every period.
//
// Bad input never takes it down: an undecodable message is counted (the heartbeat says how
// many); a request without an id, with an oversized scene, with bad overrides, with an id
// already queued or running, arriving while the queue is full, or whose scene fails
// validation gets an `error` status naming the problem — and the next good request is served.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "regrasp/bus/bus.h"

namespace regrasp::app {

struct DaemonOptions {
  bus::Channels channels;
  /// Concurrent jobs (worker threads), >= 1.
  int workers = 1;
  /// Requests waiting for a worker; one more is refused with an `error` status ("queue full").
  std::size_t max_queue = 64;
  /// Largest scene text accepted, bytes.
  std::size_t max_scene_bytes = 1 << 20;
  /// Heartbeat period, seconds.
  double heartbeat_period_s = 1.0;
  std::string engine_id = "regrasp";
};

struct DaemonCounters {
  std::int64_t received = 0;      // plan requests decoded
  std::int64_t undecodable = 0;   // messages on the request/cancel channels that did not decode
  std::int64_t rejected = 0;      // requests answered with an error status before running
  std::int64_t finished = 0;      // jobs that published a final status after running
};

class PlanDaemon {
 public:
  /// Subscribes to the request and cancel channels and starts the workers.
  PlanDaemon(bus::MessageBus& bus, DaemonOptions options);
  /// Shutdown() if not done yet.
  ~PlanDaemon();
  PlanDaemon(const PlanDaemon&) = delete;
  PlanDaemon& operator=(const PlanDaemon&) = delete;

  /// Handles the bus and sends heartbeats until `stop` becomes true (checked every 100 ms).
  void Run(const std::atomic<bool>& stop);
  /// Cancels queued and running jobs, waits for the workers (each publishes its final status)
  /// and sends a last heartbeat.
  void Shutdown();
  /// Publishes one heartbeat now.
  void Heartbeat();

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
  void WorkerLoop();
  void RunJob(const Job& job);
  void PublishStatus(const std::string& request_id, std::int8_t state, const std::string& message);

  bus::MessageBus& bus_;
  DaemonOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> active_;  // running, by id
  DaemonCounters counters_;
  bool shutting_down_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace regrasp::app
