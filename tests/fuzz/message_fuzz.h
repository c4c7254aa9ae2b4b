// Helpers of the LCM message targets (*_message_fuzz.cc): the messages the engine's own
// publishers send, and the property every decoder of a plan message must keep.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_target.h"
#include "regrasp/bus/bus.h"
#include "regrasp/bus/lcm_codec.h"
#include "regrasp/bus/plan_messages.h"

namespace regrasp::fuzz {

/// Everything PlanPublisher sends for SeedPlans() (seed_plans.h), a node of each tree first,
/// on the default channels; plus a plan_request_t carrying scenes/heptagon.yaml and a cancel_t.
std::vector<bus::BusMessage> SeedPlanMessages();

/// The bytes of every seed message on `channel`.
std::vector<std::string> SeedsOn(const std::string& channel);

/// A plan_status_t for `request_id` in `state` (a plan_status_t::STATE_* value), encoded.
std::vector<std::uint8_t> StatusBytes(const std::string& request_id, std::int8_t state);

/// Feeds `assembler` a final status for `request_id` (found, or exhausted when `found` is false),
/// then asks for the assembled plan and writes it as plan.json and trajectory.csv, as
/// regrasp-logger does: none of it may throw (the assembler drops what a plan cannot hold).
void FinishAndWrite(bus::PlanAssembler& assembler, const std::string& request_id, bool found);

inline std::vector<std::uint8_t> Bytes(const std::uint8_t* data, std::size_t size) {
  return {data, data + size};
}

/// The engine's decode of a T (the wire check, then bus::DecodeLcm, as the daemon, the plan
/// assembler and `regrasp request` do it). Returns whether it decoded; then the message must
/// re-encode to the very same bytes (a message that passes the walk and does not round-trip
/// would be misread). Neither step may throw; `type` names T in findings.
template <class T>
bool DecodesAndRoundTrips(const std::vector<std::uint8_t>& bytes,
                          bool (*well_formed)(const std::vector<std::uint8_t>&),
                          std::string_view type, T* msg) {
  bool checked = false;
  MustNotThrow(std::string(type) + " wire check", [&] { checked = well_formed(bytes); });
  if (!checked) return false;
  bool decoded = false;
  MustNotThrow(std::string(type) + " DecodeLcm", [&] { decoded = bus::DecodeLcm(bytes, msg); });
  if (!decoded) Finding(std::string(type) + ": passes its wire check but does not decode");
  std::vector<std::uint8_t> again;
  MustNotThrow(std::string(type) + " EncodeLcm of a decoded message",
               [&] { again = bus::EncodeLcm(*msg); });
  if (again != bytes)
    Finding(std::string(type) + ": decodes, but re-encodes to other bytes (" +
            std::to_string(bytes.size()) + " -> " + std::to_string(again.size()) + ")");
  return true;
}

}  // namespace regrasp::fuzz
