// `regrasp serve`: the headless engine daemon. It plans the requests that arrive on the bus
// (regrasp.plan_request_t on REGRASP_PLAN_REQUEST[_suffix]) with a fixed pool of worker
// threads, publishes each job's nodes, trajectory and status tagged with its request id,
// honours cancel requests, and publishes a heartbeat every period.
//
// Bad input never takes it down: an undecodable message is counted (the heartbeat says how
// many); a request without an id, with an oversized scene, with bad overrides, arriving while
// the queue is full, or whose scene fails validation gets an `error` status naming the problem
// — and the next good request is served. A request with the id of one already queued or
// running gets `refused_duplicate` (not final: the first request goes on to its own final
// status). An accepted request's `queued` is published before a worker can start it.
//
// A bus that refuses a publish (bus::BusError) cannot be served on: the daemon records the
// first such failure (fatal_error()), Run returns kBusFailed, and the caller shuts down and
// reports it (`regrasp serve`: one line on stderr, exit 2). Nothing escapes a bus handler, a
// worker thread or the destructor: an exception there (a bug) ends Run the same way.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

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
  std::int64_t received = 0;     // plan requests decoded
  std::int64_t undecodable = 0;  // messages on the request/cancel channels that did not decode
  std::int64_t rejected = 0;     // requests answered with an error status before running
  std::int64_t finished = 0;     // jobs that published a final status after running
};

/// Why Run returned.
enum class DaemonEnd {
  kStopped,    // `stop` became true
  kBusFailed,  // a publish failed, or a handler or worker threw: see fatal_error()
};

class PlanDaemon {
 public:
  /// Subscribes to the request and cancel channels and starts the workers.
  PlanDaemon(bus::MessageBus& bus, DaemonOptions options);
  /// Shutdown() if not done yet.
  ~PlanDaemon();
  PlanDaemon(const PlanDaemon&) = delete;
  PlanDaemon& operator=(const PlanDaemon&) = delete;

  /// Handles the bus and sends heartbeats (the first at once, unless Heartbeat() was just
  /// called) until `stop` becomes true (checked every 100 ms) or the bus fails. On stop it first
  /// handles every message already received (MessageBus::Handle with a zero timeout until none
  /// is left), so that each request that arrived before the stop is queued and Shutdown gives it
  /// a final status.
  [[nodiscard]] DaemonEnd Run(const std::atomic<bool>& stop);
  /// Cancels queued and running jobs, waits for the workers (each publishes its final status)
  /// and sends a last heartbeat. Never throws: a publish that fails here is recorded in
  /// fatal_error(). A second call does nothing.
  void Shutdown() noexcept;
  /// Publishes one heartbeat now; false when the bus refused it (recorded in fatal_error()).
  bool Heartbeat() noexcept;
  /// The first failure that ends the daemon (a publish the bus refused, or an exception in a
  /// handler or worker), one line; empty while there is none.
  std::string fatal_error() const;

  DaemonCounters counters() const;
  int running() const;
  std::size_t queued() const;

 private:
  class Impl;  // the queue, the jobs, the worker threads and their mutex (daemon.cc)
  std::unique_ptr<Impl> impl_;
};

}  // namespace regrasp::app
