#include "stop_signals.h"

#include <signal.h>

namespace regrasp::cli {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag must be signal-safe");

extern "C" void OnStopSignal(int) { g_stop.store(true); }

}  // namespace

const std::atomic<bool>& StopRequested() { return g_stop; }

void InstallStopSignals(std::initializer_list<int> signals) {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART
  for (int sig : signals) sigaction(sig, &action, nullptr);
}

}  // namespace regrasp::cli
