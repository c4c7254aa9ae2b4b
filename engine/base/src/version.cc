#include "regrasp/base/version.h"

#include "regrasp_git_commit.h"  // generated at build time: REGRASP_GIT_COMMIT

namespace regrasp::base {

std::string_view EngineVersion() { return REGRASP_PROJECT_VERSION "+" REGRASP_GIT_COMMIT; }

}  // namespace regrasp::base
