#include "regrasp/base/check.h"

namespace regrasp::base::internal {

void FailDemand(const char* condition, const char* file, int line, const std::string& detail) {
  std::string message = std::string("internal error (a bug in regrasp): ") + file + ":" +
                        std::to_string(line) + ": REGRASP_DEMAND(" + condition + ") failed";
  if (!detail.empty()) message += ": " + detail;
  throw InternalError(message);
}

}  // namespace regrasp::base::internal
