// every_layer DIR: links the top layers (regrasp::app, regrasp::app_reach) and so, statically,
// every layer below them with their private dependencies (LCM, Nettle, Clp, Ipopt, Box2D, ...);
// creates DIR through the app layer and prints "ok" (tests/tools/install_test.py).
#include <cstdio>
#include <string>

#include "regrasp/app/plan_directory.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: every_layer DIR\n");
    return 1;
  }
  const std::string problem = regrasp::app::CreateOutputDirectory(argv[1]);
  std::printf("%s\n", problem.empty() ? "ok" : problem.c_str());
  return problem.empty() ? 0 : 1;
}
