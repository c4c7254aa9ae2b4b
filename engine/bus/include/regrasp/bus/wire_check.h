// Checks of a message's wire bytes before the generated LCM decoder runs. lcm-gen's C++ decoder
// trusts the length fields it reads: a hostile int32 length (INT32_MIN, or more than the buffer
// holds) makes it copy or allocate gigabytes and crash. Each check walks the encoding of one
// type (lcmtypes/regrasp/*.lcm) without allocating: the type's fingerprint, every fixed field,
// every array length non-negative and within the buffer, every string an int32 length >= 1 then
// that many bytes ending in its one NUL (a NUL inside would not round-trip: the generated encoder
// measures strings with strlen) and valid UTF-8 before it (RFC 3629: no stray continuation
// byte, overlong form, surrogate or cut-off character), and nothing left over.
//
// Every decoder of these types (the plan assembler, the daemon, `regrasp request`, the evolve
// progress reader) goes through DecodeChecked: the walk, then bus::DecodeLcm. A message that
// fails is the caller's to count (the daemon's heartbeat says how many); nothing here throws
// for bad bytes.
#pragma once

#include <cstdint>
#include <vector>

#include "regrasp/bus/lcm_codec.h"

namespace regrasp::bus {

/// regrasp.plan_node_t.
bool WellFormedPlanNode(const std::vector<std::uint8_t>& bytes);
/// regrasp.plan_status_t.
bool WellFormedPlanStatus(const std::vector<std::uint8_t>& bytes);
/// regrasp.plan_request_t.
bool WellFormedPlanRequest(const std::vector<std::uint8_t>& bytes);
/// regrasp.trajectory_t (its path nodes and samples with their contacts).
bool WellFormedTrajectory(const std::vector<std::uint8_t>& bytes);
/// regrasp.cancel_t.
bool WellFormedCancel(const std::vector<std::uint8_t>& bytes);
/// regrasp.evo_progress_t.
bool WellFormedEvoProgress(const std::vector<std::uint8_t>& bytes);
/// regrasp.heartbeat_t.
bool WellFormedHeartbeat(const std::vector<std::uint8_t>& bytes);

/// The walk of the type whose fingerprint (T::getHash()) is `fingerprint`. A fingerprint of no
/// type above is a bug (REGRASP_DEMAND): every decoded type has its walk.
bool WellFormed(std::int64_t fingerprint, const std::vector<std::uint8_t>& bytes);

/// The one checked decoder: true when `bytes` pass the walk of T and decode into `*out` (T a
/// generated type of lcmtypes/regrasp). Never throws for bad bytes; on false `*out` may be
/// partly written.
template <typename T>
[[nodiscard]] bool DecodeChecked(const std::vector<std::uint8_t>& bytes, T* out) {
  return WellFormed(T::getHash(), bytes) && DecodeLcm(bytes, out);
}

}  // namespace regrasp::bus
