// The logger's bound on what it keeps: the requests that have started (a message arrived) and
// not finished (no final status yet). Each open request holds its nodes and, once found, its
// trajectory in the logger's bus::PlanAssembler, so a sender that starts requests and never
// finishes them (a crashed engine, fresh ids in a loop) would grow the logger without end.
//
// OpenRequests keeps the open ids ordered by their last message and says which to evict:
//  - by count: when a new id would make more than `max_open` open, the one whose last message
//    is oldest goes (least recently heard from, never the id just heard);
//  - by age: Expire(now) evicts every id whose last message came more than `max_age_s` seconds
//    before `now`.
// Times are seconds on any clock that does not go backwards (the logger uses steady_clock), given
// by the caller: the class reads no clock, so tests give it the times.
#pragma once

#include <cstddef>
#include <list>
#include <string>
#include <unordered_map>
#include <vector>

namespace regrasp::logger {

/// The bounds: at most `max_open` open requests (>= 1), none silent for more than `max_age_s`
/// seconds (> 0).
struct OpenRequestLimits {
  std::size_t max_open = 1024;
  double max_age_s = 3600;
};

/// An evicted request and why, on one line: "more than 1024 requests open" or "no message for
/// more than 3600 s".
struct Eviction {
  std::string id;
  std::string reason;
};

class OpenRequests {
 public:
  /// REGRASP_DEMAND: max_open >= 1 and max_age_s > 0 (the command line checks its flags).
  explicit OpenRequests(OpenRequestLimits limits);

  /// A message for `id` at `t_s`: `id` is open with its last message at t_s (t_s not before the
  /// previous call's). Returns the requests evicted to keep at most max_open open, oldest last
  /// message first; never `id` itself.
  std::vector<Eviction> Heard(const std::string& id, double t_s);
  /// Evicts, oldest first, every request whose last message is more than max_age_s before
  /// `now_s`.
  std::vector<Eviction> Expire(double now_s);
  /// `id` finished (or was dropped otherwise): no longer open. Unknown ids are ignored.
  void Close(const std::string& id);

  std::size_t size() const { return order_.size(); }
  bool Contains(const std::string& id) const { return where_.count(id) != 0; }
  /// Requests evicted so far, by count and by age.
  long long evicted() const { return evicted_; }

 private:
  struct Entry {
    std::string id;
    double last_s;
  };
  Eviction EvictOldest(std::string reason);

  OpenRequestLimits limits_;
  std::list<Entry> order_;  // by last message, oldest first
  std::unordered_map<std::string, std::list<Entry>::iterator> where_;
  long long evicted_ = 0;
};

}  // namespace regrasp::logger
