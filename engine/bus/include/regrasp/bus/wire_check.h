// Checks of a message's wire bytes before the generated LCM decoder runs. lcm-gen's C++ decoder
// trusts the length fields it reads: a hostile int32 length (INT32_MIN, or more than the buffer
// holds) makes it copy or allocate gigabytes and crash. Each check walks the encoding of one
// type (lcmtypes/regrasp/*.lcm) without allocating: the type's fingerprint, every fixed field,
// every array length non-negative and within the buffer, every string an int32 length >= 1 then
// that many bytes ending in its one NUL (a NUL inside would not round-trip: the generated encoder
// measures strings with strlen), and nothing left over. Every decoder of these types (the plan
// assembler, the daemon, `regrasp request`) asks here first, then bus::DecodeLcm.
#pragma once

#include <cstdint>
#include <vector>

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

}  // namespace regrasp::bus
