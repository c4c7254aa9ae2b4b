// The wire walks of wire_check.h, field by field as in lcmtypes/regrasp/*.lcm.
#include "regrasp/bus/wire_check.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/utf8.h"
#include "regrasp/cancel_t.hpp"
#include "regrasp/evo_progress_t.hpp"
#include "regrasp/heartbeat_t.hpp"
#include "regrasp/plan_node_t.hpp"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/trajectory_t.hpp"

namespace regrasp::bus {
namespace {

// lcm-gen's C++ decoder resizes every vector to the count it has just read, before checking
// that the bytes are there: a corrupt count in one datagram could make it allocate (and zero)
// gigabytes. WireCheck walks the encoding first, allocating nothing: big-endian integers, a
// string is an int32 length (NUL included, so >= 1) then that many bytes ending in NUL, with no
// other NUL (the generated encoder measures a string with strlen: a NUL inside would not
// round-trip) and valid UTF-8 before it (the LCM string type is UTF-8: Python subscribers
// decode it as such and fail on anything else, and a message quoting it must stay readable).
// The walkers below follow lcmtypes/regrasp/*.lcm field by field; a field added there and not here
// makes every message undecodable, which the round-trip tests catch at once.
class WireCheck {
 public:
  explicit WireCheck(const std::vector<std::uint8_t>& bytes)
      : p_(bytes.data()), left_(bytes.size()) {}
  /// The whole buffer was consumed, exactly, without a failed check.
  bool done() const { return ok_ && left_ == 0; }
  bool ok() const { return ok_; }

  void Skip(std::size_t n) {
    if (!ok_ || n > left_) {
      ok_ = false;
      return;
    }
    p_ += n;
    left_ -= n;
  }
  std::uint64_t Uint(int bytes) {
    if (!ok_ || left_ < static_cast<std::size_t>(bytes)) {
      ok_ = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | p_[i];
    Skip(static_cast<std::size_t>(bytes));
    return v;
  }
  void Hash(std::int64_t expected) {
    if (Uint(8) != static_cast<std::uint64_t>(expected)) ok_ = false;
  }
  /// An array length: a non-negative int32 (0 after a failure, which ends the caller's loop).
  std::int32_t Count() {
    const auto n = static_cast<std::int32_t>(static_cast<std::uint32_t>(Uint(4)));
    if (n < 0) ok_ = false;
    return ok_ ? n : 0;
  }
  void String() {
    const auto n = static_cast<std::int32_t>(static_cast<std::uint32_t>(Uint(4)));
    if (!ok_ || n < 1 || static_cast<std::size_t>(n) > left_ || p_[n - 1] != 0 ||
        std::find(p_, p_ + (n - 1), std::uint8_t{0}) != p_ + (n - 1) ||
        !Utf8(
            std::string_view(reinterpret_cast<const char*>(p_), static_cast<std::size_t>(n - 1)))) {
      ok_ = false;
      return;
    }
    Skip(static_cast<std::size_t>(n));
  }

 private:
  // RFC 3629 UTF-8 throughout (base::DecodeUtf8): no stray continuation byte, no overlong form,
  // no surrogate, nothing past U+10FFFF, no character cut off by the string's end.
  static bool Utf8(std::string_view text) {
    for (std::size_t at = 0; at < text.size();) {
      const base::Utf8Char c = base::DecodeUtf8(text, at);
      if (c.problem != base::Utf8Char::Problem::kNone) return false;
      at += c.length;
    }
    return true;
  }

  const std::uint8_t* p_;
  std::size_t left_;
  bool ok_ = true;
};

constexpr std::size_t kInt8 = 1, kInt32 = 4, kDouble = 8, kPose = 3 * kDouble;
// contact_t: hand_polygon, kind, object_feature, hand_feature, p_WC[2], n_C_W[2], force.
constexpr std::size_t kContact = kInt32 + kInt8 + 2 * kInt32 + 5 * kDouble;

}  // namespace

bool WellFormedPlanNode(const std::vector<std::uint8_t>& b) {
  WireCheck w(b);
  w.Hash(::regrasp::plan_node_t::getHash());
  w.Skip(kDouble);             // utime
  w.String();                  // request_id
  w.Skip(kInt8 + 3 * kInt32);  // tree, node_id, parent_id, row
  w.String();                  // cf
  w.Skip(kInt8);               // grasp
  w.String();                  // move
  const std::int32_t joints = w.Count();
  w.Skip(static_cast<std::size_t>(joints) * kDouble);
  w.Skip(kPose);
  return w.done();
}

bool WellFormedPlanStatus(const std::vector<std::uint8_t>& b) {
  WireCheck w(b);
  w.Hash(::regrasp::plan_status_t::getHash());
  w.Skip(kDouble);  // utime
  w.String();       // request_id
  w.Skip(kInt8);    // state
  w.String();       // message
  w.Skip(3 * kInt32 +
         2 * kDouble);  // nodes_start_tree, nodes_goal_tree, cf_transitions, steps, elapsed_s
  return w.done();
}

bool WellFormedPlanRequest(const std::vector<std::uint8_t>& b) {
  WireCheck w(b);
  w.Hash(::regrasp::plan_request_t::getHash());
  w.Skip(kDouble);           // utime
  w.String();                // request_id
  w.String();                // scene_yaml
  w.Skip(kInt32 + kDouble);  // max_nodes, time_limit_s
  return w.done();
}

bool WellFormedTrajectory(const std::vector<std::uint8_t>& b) {
  WireCheck w(b);
  w.Hash(::regrasp::trajectory_t::getHash());
  w.Skip(kDouble);  // utime
  w.String();       // request_id
  w.String();       // scene
  const std::int32_t path = w.Count();
  for (std::int32_t i = 0; i < path && w.ok(); ++i) {
    w.Skip(kInt8 + kInt32);  // tree, node_id
    w.String();              // cf
    w.Skip(kInt8);           // grasp
  }
  const std::int32_t samples = w.Count();
  for (std::int32_t i = 0; i < samples && w.ok(); ++i) {
    w.Skip(kDouble + kInt8);  // t_s, grasp
    const std::int32_t joints = w.Count();
    w.Skip(static_cast<std::size_t>(joints) * kDouble);
    w.Skip(kPose);
    const std::int32_t contacts = w.Count();
    w.Skip(static_cast<std::size_t>(contacts) * kContact);
  }
  return w.done();
}

bool WellFormedCancel(const std::vector<std::uint8_t>& b) {
  WireCheck w(b);
  w.Hash(::regrasp::cancel_t::getHash());
  w.Skip(kDouble);  // utime
  w.String();       // request_id
  return w.done();
}

bool WellFormedEvoProgress(const std::vector<std::uint8_t>& b) {
  WireCheck w(b);
  w.Hash(::regrasp::evo_progress_t::getHash());
  w.Skip(kDouble);  // utime
  w.String();       // run_id
  w.String();       // experiment
  w.String();       // variant
  w.String();       // method
  w.Skip(kDouble + kInt32 + 3 * kDouble +
         3 * kDouble);  // seed, epoch, tournaments, tournaments_total, evaluations, best..worst
  return w.done();
}

bool WellFormedHeartbeat(const std::vector<std::uint8_t>& b) {
  WireCheck w(b);
  w.Hash(::regrasp::heartbeat_t::getHash());
  w.Skip(kDouble);                   // utime
  w.String();                        // engine_id
  w.Skip(2 * kInt32 + 2 * kDouble);  // jobs_running, jobs_queued, requests_dropped, undecodable
  return w.done();
}

bool WellFormed(std::int64_t fingerprint, const std::vector<std::uint8_t>& bytes) {
  using Check = bool (*)(const std::vector<std::uint8_t>&);
  static constexpr struct {
    std::int64_t (*hash)();
    Check check;
  } kChecks[] = {
      {&::regrasp::plan_node_t::getHash, &WellFormedPlanNode},
      {&::regrasp::plan_status_t::getHash, &WellFormedPlanStatus},
      {&::regrasp::plan_request_t::getHash, &WellFormedPlanRequest},
      {&::regrasp::trajectory_t::getHash, &WellFormedTrajectory},
      {&::regrasp::cancel_t::getHash, &WellFormedCancel},
      {&::regrasp::evo_progress_t::getHash, &WellFormedEvoProgress},
      {&::regrasp::heartbeat_t::getHash, &WellFormedHeartbeat},
  };
  for (const auto& c : kChecks)
    if (c.hash() == fingerprint) return c.check(bytes);
  REGRASP_DEMAND_MSG(
      false, "no wire check for the LCM type with fingerprint " + std::to_string(fingerprint));
  return false;
}

}  // namespace regrasp::bus
