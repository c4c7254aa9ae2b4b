// Encoding and decoding of the generated LCM message types (lcmtypes/regrasp/*.lcm -> the
// regrasp::<name>_t classes lcm-gen writes): the one place that calls their encode and decode.
// T is a generated type; this header names none of them and includes nothing of LCM, so each
// caller includes the types it uses (in src/ only: they never appear in a public header).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::bus {

/// The wire bytes of `msg`. lcm-gen's encoder trusts the num_* length fields, so a message whose
/// array does not match its length field fails to encode: a bug (REGRASP_DEMAND).
template <typename T>
std::vector<std::uint8_t> EncodeLcm(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  REGRASP_DEMAND(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
                 static_cast<int>(bytes.size()));
  return bytes;
}

/// Decodes `bytes` into `*out`: true when they are exactly one T (its fingerprint, no byte short,
/// none left over). Never throws: lcm-gen's decoder can (std::length_error, std::bad_alloc on a
/// hostile length), and a handler runs inside LCM's C dispatch, so that is a false here. On false
/// `*out` may be partly written.
template <typename T>
[[nodiscard]] bool DecodeLcm(const std::vector<std::uint8_t>& bytes, T* out) {
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) return false;
  try {
    return out->decode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
           static_cast<int>(bytes.size());
  } catch (...) {
    return false;
  }
}

}  // namespace regrasp::bus
