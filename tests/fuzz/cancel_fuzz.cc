// regrasp.cancel_t bytes, decoded as the daemon decodes them (bus/wire_check.h, then
// bus::DecodeLcm). Properties: what decodes re-encodes to its bytes; the plan assembler, which
// does not read cancels, neither takes one nor counts it undecodable.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "message_fuzz.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/cancel_t.hpp"

namespace regrasp::fuzz {

TargetInfo Target() {
  return {"cancel", InputKind::kBinary, SeedsOn(bus::Channels{}.PlanCancel())};
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::vector<std::uint8_t> bytes = fuzz::Bytes(data, size);
  ::regrasp::cancel_t msg{};
  if (fuzz::DecodesAndRoundTrips(bytes, bus::WellFormedCancel, "cancel_t", &msg))
    fuzz::NoteAccepted();
  bus::PlanAssembler assembler;
  bool added = true;
  fuzz::MustNotThrow("PlanAssembler::Add(cancel_t)", [&] {
    added = assembler.Add({bus::Channels{}.PlanCancel(), bytes, 1});
  });
  if (added || assembler.undecodable() != 0)
    fuzz::Finding("the plan assembler took or counted a message on the cancel channel");
  return 0;
}
