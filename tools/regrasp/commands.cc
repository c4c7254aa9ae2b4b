// Helpers shared by the command groups (commands.h).
#include "commands.h"

#include <sched.h>
#include <unistd.h>

#include <cstdio>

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

}  // namespace regrasp::cli
