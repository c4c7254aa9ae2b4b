// Shortest round-trip text of a double, shared by the file readers (messages) and writers (scene,
// experiment and batch files).
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <string>
#include <system_error>

#include "regrasp/base/check.h"

namespace regrasp::base {

/// The shortest decimal text that parses back to the same double, as std::to_chars writes it
/// ("0.1", "1e-05", "1e+06"; "inf", "nan" for non-finite values).
inline std::string ShortestDouble(double v) {
  std::array<char, 64> buf{};  // the longest shortest form of a double is 24 characters
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  REGRASP_DEMAND(ec == std::errc());
  return std::string(buf.data(), end);
}

/// ShortestDouble with the exponent written without '+' or leading zeros, as in hand-written
/// YAML ("1e6", "1e-5", "0.005", "-3").
inline std::string FormatNumber(double v) {
  const std::string s = ShortestDouble(v);
  const std::size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exponent = s.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
  return s.substr(0, e) + "e" + sign + exponent;
}

}  // namespace regrasp::base
