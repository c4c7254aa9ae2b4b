// The regrasp command groups. Each group registers its subcommands on the one CLI11 app and
// returns, per subcommand, the function main() runs when that subcommand was given. Option values
// live in a heap object owned by the group's closures (no global state).
//
// Exit status of every command: 0 success, 1 bad input or usage (one line on stderr),
// 2 internal error (a bug in regrasp), 3 the job ran but did not succeed (no plan, stopped, ...).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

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

// Helpers shared by the groups (commands.cc).

/// The CPUs this process may use (the default of --jobs): on a cluster node that is what the
/// scheduler granted (Slurm's --cpus-per-task sets the affinity mask), not the node's core count.
int AvailableCpus();
/// A duration for a progress line: "0.25 s" below 10 s, "12.3 s" from there.
std::string Seconds(double s);
/// The value of a `--method` option: nullopt when not given (empty), else the method it names.
/// Throws InputError "--method X: unknown method (expected thesis or contact)".
std::optional<planner::PlannerMethod> MethodOption(const std::string& text);

}  // namespace regrasp::cli
