// The regrasp command groups. Each group registers its subcommands on the one CLI11 app and
// returns, per subcommand, the function main() runs when that subcommand was given. Option values
// live in a heap object owned by the group's closures (no global state).
//
// Exit status of every command: 0 success, 1 bad input or usage (one line on stderr),
// 2 internal error (a bug in regrasp), 3 the job ran but did not succeed (no plan, stopped, ...).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInputError = 1;
inline constexpr int kExitInternalError = 2;
inline constexpr int kExitStopped = 3;

struct Command {
  CLI::App* app;             // the registered subcommand
  std::function<int()> run;  // runs it; returns the exit status; may throw InputError/InternalError
};
using Commands = std::vector<Command>;

/// inspect, step, plan, replay, serve, request (plan_commands.cc).
void AddPlanCommands(CLI::App& app, Commands& out);
/// batch, batch-merge, atlas, compare (batch_commands.cc).
void AddBatchCommands(CLI::App& app, Commands& out);
/// gen-scenes (generate_commands.cc).
void AddGenerateCommands(CLI::App& app, Commands& out);
/// evolve, eval-agent, evolve-study (reach_commands.cc).
void AddReachCommands(CLI::App& app, Commands& out);
/// show: pictures of a scene's two grasps (show_command.cc).
void AddShowCommand(CLI::App& app, Commands& out);
/// completion, printing BashCompletion(app) (completion_command.cc). Register it last: the
/// script lists the commands registered when it runs.
void AddCompletionCommand(CLI::App& app, Commands& out);
/// A bash completion script for `app`: its visible subcommands and every option of each.
std::string BashCompletion(const CLI::App& app);
/// batch-worker, hidden: the process a batch starts per scene (batch_worker_command.cc).
void AddBatchWorkerCommand(CLI::App& app, Commands& out);

// Helpers shared by the groups (commands.cc).

/// The CPUs this process may use (the default of --jobs): on a cluster node that is what the
/// scheduler granted (Slurm's --cpus-per-task sets the affinity mask), not the node's core count.
int AvailableCpus();
/// A duration for a progress line: "0.25 s" below 10 s, "12.3 s" from there.
std::string Seconds(double s);
/// "STATE: MESSAGE" with the state said once: a message that begins with the state already
/// ("exhausted: neither tree ...", as the planner's messages do) is not prefixed again, and an
/// empty message (or one that is just the state) gives "STATE".
std::string StateAndMessage(const std::string& state, const std::string& message);
/// `message` without a leading "STATE: " (for a line that has said the state already).
std::string WithoutState(const std::string& state, const std::string& message);
/// The value of a `--method` option: nullopt when not given (empty), else the method it names.
/// Throws InputError "--method X: unknown method (expected thesis or contact)".
std::optional<planner::PlannerMethod> MethodOption(const std::string& text);

/// The planner options of plan, batch, atlas and request (docs/formats.md §6), each in place of
/// a scene key: `--max-nodes`, `--time-limit` (seconds, or `none`: no wall-clock budget),
/// `--spokes`, `--step-deg`, `--min-step-deg`, `--joint-speed` (degrees per second). Kept as
/// text: the scene reader's own checks read them (formats::OverridePlannerOptions).
struct PlannerFlags {
  std::string max_nodes;
  std::string time_limit;
  std::string spokes;
  std::string step_deg;
  std::string min_step_deg;
  std::string joint_speed;

  /// No option was given.
  bool empty() const;
};
/// Registers the PlannerFlags options on `command`.
void AddPlannerFlags(CLI::App* command, PlannerFlags& flags);

/// What the planner options make of a scene's settings.
struct PlannerSettings {
  planner::PlannerOptions options;
  /// False for `--time-limit none`.
  bool use_time_limit = true;
  /// The options given, as a plan records them (planner::PlanStats::overrides).
  std::vector<planner::PlannerOverride> overrides;
};
/// `scene_options` with `flags` applied, checked with the scene keys' ranges and wording.
/// Throws InputError "--spokes: must be an integer in [1, 360], got 0".
PlannerSettings ApplyPlannerFlags(const planner::PlannerOptions& scene_options,
                                  const PlannerFlags& flags);
/// Checks every option's value on its own, before a scene is read (min <= step too when both are
/// given; against a scene's steps only in ApplyPlannerFlags). Throws InputError as that does.
/// Returns what a plan records of them (the same for every scene).
std::vector<planner::PlannerOverride> CheckPlannerFlags(const PlannerFlags& flags);
/// The options given, in the order of formats::kPlannerFlagNames.
std::vector<formats::PlannerFlag> GivenPlannerFlags(const PlannerFlags& flags);

// Option checks (CLI11 validators). A failing check's message is what follows the option's name:
// CLI11 throws ValidationError "--name: <message>", which main() prints as one line and exit 1,
// like any other bad input. Text CLI11 cannot convert to the option's type is left to CLI11's
// own conversion error.

/// An integer option of type T in [lo, hi]: else "must be LO..HI, got V" (V as converted).
template <typename T>
CLI::Validator IntegerRange(T lo, T hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        T value{};
        if (!CLI::detail::lexical_cast(text, value) || (value >= lo && value <= hi)) return "";
        return "must be " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
               std::to_string(value);
      },
      "");
}

/// A number x with 0 < x < below: else `message`.
CLI::Validator PositiveNumber(double below, const std::string& message);

/// A whole decimal number (digits only: no sign, spaces or exponent) that fits a uint64.
bool ParseDecimalU64(const std::string& text, std::uint64_t& value);
/// Text ParseDecimalU64 accepts with a value in [lo, hi]: else
/// "must be an integer in [LO, HI], got 'TEXT'".
CLI::Validator DecimalU64(std::uint64_t lo = 0,
                          std::uint64_t hi = std::numeric_limits<std::uint64_t>::max());
/// The value of an option DecimalU64 has checked (InternalError if it does not parse).
std::uint64_t DecimalU64Value(const std::string& text);

}  // namespace regrasp::cli
