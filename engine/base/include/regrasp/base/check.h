// Error tiers shared by every layer (see README, "Errors").
//
//  1. Internal invariants: REGRASP_DEMAND(condition) is always on. A failure is a bug in regrasp;
//     it throws regrasp::base::InternalError naming the condition, file and line.
//  2. Bad input (scene files, CLI flags, requests): regrasp::base::InputError, whose what() is the
//  one
//     line shown to the user ("file:line:col: key.path: what is wrong"). The program edge turns
//     it into a message on stderr and exit status 1.
//  3. Expected outcomes (unstable grasp, finger cannot reach, no plan) are result values, never
//     exceptions.
#pragma once

#include <stdexcept>
#include <string>

namespace regrasp::base {

/// A bug in regrasp: an invariant that must hold did not.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Bad input from a user. what() is a complete, single-line message.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
[[noreturn]] void FailDemand(const char* condition, const char* file, int line,
                             const std::string& detail);
}  // namespace internal

}  // namespace regrasp::base

/// Always-on invariant check. Throws regrasp::base::InternalError when `condition` is false.
#define REGRASP_DEMAND(condition)                                                                \
  do {                                                                                           \
    if (!(condition)) ::regrasp::base::internal::FailDemand(#condition, __FILE__, __LINE__, ""); \
  } while (0)

/// As REGRASP_DEMAND, with a detail message (a std::string expression).
#define REGRASP_DEMAND_MSG(condition, detail)                                          \
  do {                                                                                 \
    if (!(condition))                                                                  \
      ::regrasp::base::internal::FailDemand(#condition, __FILE__, __LINE__, (detail)); \
  } while (0)
