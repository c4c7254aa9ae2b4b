// The planner's broadcast (lcmtypes/regrasp/*.lcm): every CF-tree node as it is created, then
// the trajectory of a found plan and the final status, on the channels of io::Channels.
#pragma once

#include <cstdint>
#include <string>

#include "regrasp/io/bus.h"
#include "regrasp/planner/cf_tree.h"
#include "regrasp/planner/plan.h"

namespace regrasp::io {

/// Microseconds since the Unix epoch, system clock (the utime of every message).
std::int64_t NowUtime();

class PlanPublisher {
 public:
  PlanPublisher(MessageBus& bus, Channels channels, std::string request_id);

  /// plan_node_t for a node entering tree 0 (start) or 1 (goal).
  void Node(int tree, const planner::CfNode& node);
  /// trajectory_t (when found) and the final plan_status_t.
  void Finish(const planner::Plan& plan);
  int nodes_published() const { return nodes_; }

 private:
  MessageBus& bus_;
  Channels channels_;
  std::string request_id_;
  int nodes_ = 0;
};

}  // namespace regrasp::io
