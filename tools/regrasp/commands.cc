// Helpers shared by the command groups (commands.h).
#include "commands.h"

#include <sched.h>
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <system_error>

#include "regrasp/base/check.h"
#include "regrasp/formats/scene_file.h"

namespace regrasp::cli {

int AvailableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, s < 10 ? "%.2f s" : "%.1f s", s);
  return buf;
}

std::optional<planner::PlannerMethod> MethodOption(const std::string& text) {
  if (text.empty()) return std::nullopt;
  if (const auto method = formats::ParsePlannerMethod(text)) return method;
  throw base::InputError("--method " + text + ": unknown method (expected thesis or contact)");
}

CLI::Validator PositiveNumber(double below, const std::string& message) {
  return CLI::Validator(
      [below, message](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value) || (value > 0 && value < below)) return "";
        return message;
      },
      "");
}

bool ParseDecimalU64(const std::string& text, std::uint64_t& value) {
  if (text.empty() || text.size() > 20) return false;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
  }
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

CLI::Validator DecimalU64(std::uint64_t lo, std::uint64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        std::uint64_t value = 0;
        if (ParseDecimalU64(text, value) && value >= lo && value <= hi) return "";
        return "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
               "], got '" + text + "'";
      },
      "");
}

std::uint64_t DecimalU64Value(const std::string& text) {
  std::uint64_t value = 0;
  REGRASP_DEMAND_MSG(ParseDecimalU64(text, value), "unchecked decimal option '" + text + "'");
  return value;
}

}  // namespace regrasp::cli
