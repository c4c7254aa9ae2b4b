// regrasp.plan_node_t bytes, decoded as the plan assembler decodes them (bus/wire_check.h, then
// bus::DecodeLcm). Properties: what decodes re-encodes to its bytes; the assembler takes exactly
// the decodable nodes of tree 0 or 1 and counts each in its tree.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "message_fuzz.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/plan_node_t.hpp"

namespace regrasp::fuzz {

TargetInfo Target() {
  return {"plan_node", InputKind::kBinary, SeedsOn(bus::Channels{}.PlanNode())};
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::vector<std::uint8_t> bytes = fuzz::Bytes(data, size);
  ::regrasp::plan_node_t msg{};
  const bool decoded =
      fuzz::DecodesAndRoundTrips(bytes, bus::WellFormedPlanNode, "plan_node_t", &msg);
  const bool usable = decoded && (msg.tree == ::regrasp::plan_node_t::TREE_START ||
                                  msg.tree == ::regrasp::plan_node_t::TREE_GOAL);
  bus::PlanAssembler assembler;
  bool added = false;
  fuzz::MustNotThrow("PlanAssembler::Add(plan_node_t)", [&] {
    added = assembler.Add({bus::Channels{}.PlanNode(), bytes, 1});
  });
  if (added != usable)
    fuzz::Finding(usable ? "the assembler refused a usable plan_node_t"
                         : "the assembler took a plan_node_t of no tree");
  if (!usable) return 0;
  fuzz::NoteAccepted();
  const std::optional<bus::RequestProgress> p = assembler.Progress(msg.request_id);
  if (!p || p->nodes_start_tree + p->nodes_goal_tree != 1)
    fuzz::Finding("one plan_node_t taken, but not counted once");
  return 0;
}
