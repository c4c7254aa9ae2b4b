// The programs' stop request (regrasp's long-running commands, regrasp-logger): one flag per
// process, set by the signals InstallStopSignals names — SIGINT and SIGTERM everywhere, SIGHUP
// too for a batch. A signal handler has nowhere else to write, so this is the tools' one piece
// of process-wide state; the engine only ever sees a `const std::atomic<bool>&` (or pointer)
// passed in. The handler stores to a lock-free atomic (async-signal-safe) and is installed
// without SA_RESTART, so a blocking wait (LCM's) returns early.
#pragma once

#include <atomic>
#include <initializer_list>

namespace regrasp::cli {

/// True once one of the installed signals has arrived.
const std::atomic<bool>& StopRequested();

/// Installs the stop handler for `signals` (e.g. {SIGINT, SIGTERM}).
void InstallStopSignals(std::initializer_list<int> signals);

}  // namespace regrasp::cli
