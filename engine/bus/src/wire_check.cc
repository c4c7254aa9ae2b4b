// The wire walks of wire_check.h, field by field as in lcmtypes/regrasp/*.lcm.
#include "regrasp/bus/wire_check.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "regrasp/cancel_t.hpp"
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
// round-trip). The
// walkers below follow lcmtypes/regrasp/*.lcm field by field; a field added there and not here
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
        std::find(p_, p_ + (n - 1), std::uint8_t{0}) != p_ + (n - 1)) {
      ok_ = false;
      return;
    }
    Skip(static_cast<std::size_t>(n));
  }

 private:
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

}  // namespace regrasp::bus
