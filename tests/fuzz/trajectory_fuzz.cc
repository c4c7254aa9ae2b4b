// regrasp.trajectory_t bytes, decoded as the plan assembler decodes them (bus/wire_check.h, then
// bus::DecodeLcm, then the plan's invariants). Properties: what decodes re-encodes to its bytes;
// the assembler takes only decodable trajectories, and once one is taken and a final `found`
// status follows, the assembled plan writes as plan.json and trajectory.csv without an exception.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "message_fuzz.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/trajectory_t.hpp"

namespace regrasp::fuzz {

TargetInfo Target() {
  return {"trajectory", InputKind::kBinary, SeedsOn(bus::Channels{}.PlanTrajectory())};
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::vector<std::uint8_t> bytes = fuzz::Bytes(data, size);
  ::regrasp::trajectory_t msg{};
  const bool decoded =
      fuzz::DecodesAndRoundTrips(bytes, bus::WellFormedTrajectory, "trajectory_t", &msg);
  bus::PlanAssembler assembler;
  bool added = false;
  fuzz::MustNotThrow("PlanAssembler::Add(trajectory_t)", [&] {
    added = assembler.Add({bus::Channels{}.PlanTrajectory(), bytes, 1});
  });
  if (added && !decoded) fuzz::Finding("the assembler took a trajectory_t that does not decode");
  if (!added) return 0;
  fuzz::NoteAccepted();
  fuzz::FinishAndWrite(assembler, msg.request_id, true);
  return 0;
}
