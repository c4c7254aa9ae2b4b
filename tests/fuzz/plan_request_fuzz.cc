// regrasp.plan_request_t bytes, decoded as the daemon and the plan assembler decode them
// (bus/wire_check.h, then bus::DecodeLcm). Properties: what decodes re-encodes to its bytes; the
// assembler takes exactly those messages (reading the scene's name from scene_yaml, any text),
// and the exhausted plan it then assembles writes as plan.json without an exception.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "message_fuzz.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/plan_request_t.hpp"

namespace regrasp::fuzz {

TargetInfo Target() {
  return {"plan_request", InputKind::kBinary, SeedsOn(bus::Channels{}.PlanRequest())};
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::vector<std::uint8_t> bytes = fuzz::Bytes(data, size);
  ::regrasp::plan_request_t msg{};
  const bool decoded =
      fuzz::DecodesAndRoundTrips(bytes, bus::WellFormedPlanRequest, "plan_request_t", &msg);
  bus::PlanAssembler assembler;
  bool added = false;
  fuzz::MustNotThrow("PlanAssembler::Add(plan_request_t)", [&] {
    added = assembler.Add({bus::Channels{}.PlanRequest(), bytes, 1});
  });
  if (added != decoded)
    fuzz::Finding(decoded ? "the assembler refused a plan_request_t that decodes"
                          : "the assembler took a plan_request_t that does not decode");
  if (!decoded) return 0;
  fuzz::NoteAccepted();
  fuzz::FinishAndWrite(assembler, msg.request_id, false);
  return 0;
}
