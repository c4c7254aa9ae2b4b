#include "message_fuzz.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/bus/plan_messages.h"
#include "regrasp/cancel_t.hpp"
#include "regrasp/formats/plan_file.h"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "seed_plans.h"

namespace regrasp::fuzz {

std::vector<bus::BusMessage> SeedPlanMessages() {
  bus::InMemoryBus memory;
  const bus::Channels channels;
  const std::vector<planner::Plan> plans = SeedPlans();
  {
    bus::PlanPublisher pub(memory, channels, plans[0].scene);
    for (int tree = 0; tree < 2; ++tree) {
      planner::CfNode node;
      node.id = 0;
      node.cf = {};
      node.grasp = plans[0].trajectory[tree].grasp;
      node.state = plans[0].trajectory[tree].state;
      pub.Node(tree, node);
      node.id = 1;
      node.parent = 0;
      node.row = 1;
      node.move = "spoke 3";
      pub.Node(tree, node);
    }
    pub.Finish(plans[0]);
  }
  for (std::size_t i = 1; i < plans.size(); ++i) {
    bus::PlanPublisher pub(memory, channels, "request-" + std::to_string(i));
    pub.Finish(plans[i]);
  }
  ::regrasp::plan_request_t req{};
  req.utime = 1700000000000000;
  req.request_id = "heptagon-1";
  req.scene_yaml = SourceFile("scenes/heptagon.yaml");
  req.max_nodes = 500;
  req.time_limit_s = 2.5;
  memory.Publish(channels.PlanRequest(), bus::EncodeLcm(req), req.utime);
  req.request_id = "x";
  req.scene_yaml = "format: regrasp.scene/1\nname: tiny\n";
  req.max_nodes = 0;
  req.time_limit_s = 0;
  memory.Publish(channels.PlanRequest(), bus::EncodeLcm(req), req.utime);
  ::regrasp::cancel_t cancel{};
  cancel.utime = 1700000000000001;
  cancel.request_id = "heptagon-1";
  memory.Publish(channels.PlanCancel(), bus::EncodeLcm(cancel), cancel.utime);
  // The publishers stamp their messages with the clock (bus::NowUtime): every message's utime
  // (the int64 after the 8-byte fingerprint of every top-level type) is set to a fixed time
  // here, so that the same --seed gives the same inputs on every run.
  std::vector<bus::BusMessage> messages = memory.messages();
  std::int64_t stamp = 1700000000000100;
  for (bus::BusMessage& m : messages) {
    REGRASP_DEMAND(m.bytes.size() >= 16);
    for (int b = 0; b < 8; ++b)
      m.bytes[8 + b] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(stamp) >> (56 - 8 * b));
    m.utime = stamp++;
  }
  return messages;
}

std::vector<std::uint8_t> StatusBytes(const std::string& request_id, std::int8_t state) {
  ::regrasp::plan_status_t st{};
  st.utime = 1700000000000002;
  st.request_id = request_id;
  st.state = state;
  st.message = "final";
  st.nodes_start_tree = 2;
  st.nodes_goal_tree = 2;
  st.elapsed_s = 0.5;
  return bus::EncodeLcm(st);
}

void FinishAndWrite(bus::PlanAssembler& assembler, const std::string& request_id, bool found) {
  const bus::Channels channels;
  const std::int8_t state =
      found ? ::regrasp::plan_status_t::STATE_FOUND : ::regrasp::plan_status_t::STATE_EXHAUSTED;
  if (!assembler.Add({channels.PlanStatus(), StatusBytes(request_id, state), 1}))
    Finding("a well-formed final status was refused for request id '" + request_id + "'");
  std::optional<planner::Plan> plan;
  MustNotThrow("PlanAssembler::AssembledPlan", [&] { plan = assembler.AssembledPlan(request_id); });
  if (!plan) Finding("no assembled plan after a final status for request id '" + request_id + "'");
  MustNotThrow("PlanJson of an assembled plan", [&] { (void)formats::PlanJson(*plan); });
  MustNotThrow("TrajectoryCsv of an assembled plan", [&] { (void)formats::TrajectoryCsv(*plan); });
}

std::vector<std::string> SeedsOn(const std::string& channel) {
  std::vector<std::string> out;
  for (const bus::BusMessage& m : SeedPlanMessages())
    if (m.channel == channel) out.emplace_back(m.bytes.begin(), m.bytes.end());
  if (out.empty()) Finding("no seed message on " + channel);
  return out;
}

}  // namespace regrasp::fuzz
