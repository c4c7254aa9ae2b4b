// regrasp.plan_status_t bytes, decoded as `regrasp request` and the plan assembler decode them
// (bus/wire_check.h, then bus::DecodeLcm). Properties: what decodes re-encodes to its bytes; the
// assembler takes exactly the decodable statuses with a known state and a finite elapsed_s, and
// a final exhausted or budget status gives a plan that writes as plan.json without an exception.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "message_fuzz.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/plan_status_t.hpp"

namespace regrasp::fuzz {

TargetInfo Target() {
  return {"plan_status", InputKind::kBinary, SeedsOn(bus::Channels{}.PlanStatus())};
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::vector<std::uint8_t> bytes = fuzz::Bytes(data, size);
  ::regrasp::plan_status_t msg{};
  const bool decoded =
      fuzz::DecodesAndRoundTrips(bytes, bus::WellFormedPlanStatus, "plan_status_t", &msg);
  // A plain value and a flag, not an optional: GCC 12 warns (falsely) of an uninitialised read.
  const std::optional<bus::RequestState> known =
      decoded ? bus::RequestStateOf(msg.state) : std::nullopt;
  const bool usable = known.has_value() && std::isfinite(msg.elapsed_s);
  const bus::RequestState state = known.value_or(bus::RequestState::kQueued);
  bus::PlanAssembler assembler;
  bool added = false;
  fuzz::MustNotThrow("PlanAssembler::Add(plan_status_t)", [&] {
    added = assembler.Add({bus::Channels{}.PlanStatus(), bytes, 1});
  });
  if (added != usable)
    fuzz::Finding(usable ? "the assembler refused a usable plan_status_t"
                         : "the assembler took a plan_status_t it should refuse");
  if (!usable) return 0;
  fuzz::NoteAccepted();
  if (state == bus::RequestState::kExhausted || state == bus::RequestState::kBudget) {
    std::optional<planner::Plan> plan;
    fuzz::MustNotThrow("AssembledPlan", [&] { plan = assembler.AssembledPlan(msg.request_id); });
    if (!plan) fuzz::Finding("no plan assembled after a final exhausted or budget status");
    fuzz::MustNotThrow("PlanJson of an assembled plan", [&] { (void)formats::PlanJson(*plan); });
  }
  return 0;
}
