// Helpers shared by the command groups (commands.h).
#include "commands.h"

#include <sched.h>
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <system_error>
#include <utility>

#include "regrasp/app/plan_directory.h"
#include "regrasp/base/check.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/geometry/pose2.h"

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

std::string WithoutState(const std::string& state, const std::string& message) {
  return message.rfind(state + ": ", 0) == 0 ? message.substr(state.size() + 2) : message;
}

std::string StateAndMessage(const std::string& state, const std::string& message) {
  if (message.empty() || message == state) return state;
  return state + ": " + WithoutState(state, message);
}

std::optional<planner::PlannerMethod> MethodOption(const std::string& text) {
  if (text.empty()) return std::nullopt;
  if (const auto method = formats::ParsePlannerMethod(text)) return method;
  throw base::InputError("--method " + text + ": unknown method (expected thesis or contact)");
}

namespace {

// The text member and the help of each planner option, in the order of
// formats::kPlannerFlagNames (which names its key and its flag).
struct PlannerFlagSpec {
  std::string PlannerFlags::*text;
  const char* type;  // the value's name in --help
  const char* help;
};
constexpr PlannerFlagSpec kPlannerFlags[] = {
    {&PlannerFlags::spokes, "N",
     "Joint-velocity directions per node, 1..360 (overrides planner.spokes)"},
    {&PlannerFlags::step_deg, "DEG",
     "Joint increment while exploring, degrees, (0, 45] (overrides planner.step_deg)"},
    {&PlannerFlags::min_step_deg, "DEG",
     "Smallest halved increment, degrees, (0, 45], <= the step (overrides planner.min_step_deg)"},
    {&PlannerFlags::max_nodes, "N",
     "Node budget per tree, 1..10000000 (overrides planner.max_nodes)"},
    {&PlannerFlags::time_limit, "S|none",
     "Wall-clock budget, seconds, (0, 1e6], or 'none' for no wall-clock budget (overrides "
     "planner.time_limit_s)"},
    {&PlannerFlags::joint_speed, "DEG/S",
     "Joint speed of the trajectory's time axis, degrees per second, (0, 1e6] (overrides "
     "planner.joint_speed_deg_s)"},
};
static_assert(std::size(kPlannerFlags) == std::size(formats::kPlannerFlagNames));

}  // namespace

std::vector<formats::PlannerFlag> GivenPlannerFlags(const PlannerFlags& flags) {
  std::vector<formats::PlannerFlag> given;
  for (std::size_t i = 0; i < std::size(kPlannerFlags); ++i) {
    const std::string& text = flags.*kPlannerFlags[i].text;
    if (text.empty()) continue;
    given.push_back({std::string(formats::kPlannerFlagNames[i].key),
                     std::string(formats::kPlannerFlagNames[i].flag), text});
  }
  return given;
}

bool PlannerFlags::empty() const { return GivenPlannerFlags(*this).empty(); }

void AddPlannerFlags(CLI::App* command, PlannerFlags& flags) {
  for (std::size_t i = 0; i < std::size(kPlannerFlags); ++i) {
    command
        ->add_option(std::string(formats::kPlannerFlagNames[i].flag), flags.*kPlannerFlags[i].text,
                     kPlannerFlags[i].help)
        ->type_name(kPlannerFlags[i].type)
        ->group("Planner settings");
  }
}

PlannerSettings ApplyPlannerFlags(const planner::PlannerOptions& scene_options,
                                  const PlannerFlags& flags) {
  PlannerSettings settings;
  settings.options = scene_options;
  app::PlanRun run = app::OverridePlanner(settings.options, GivenPlannerFlags(flags));
  settings.use_time_limit = run.use_time_limit;
  settings.overrides = std::move(run.overrides);
  return settings;
}

std::vector<planner::PlannerOverride> CheckPlannerFlags(const PlannerFlags& flags) {
  // The widest step range: only two given steps can be reversed.
  planner::PlannerOptions widest;
  widest.step_rad = geometry::DegToRad(45.0);
  widest.min_step_rad = std::numeric_limits<double>::denorm_min();
  return ApplyPlannerFlags(widest, flags).overrides;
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
