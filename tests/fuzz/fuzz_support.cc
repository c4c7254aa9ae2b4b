// Finding(), the accepted-input flag and seed files (fuzz_target.h).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include "fuzz_target.h"

namespace regrasp::fuzz {
namespace {
bool accepted = false;
}  // namespace

void Finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

void NoteAccepted() { accepted = true; }

bool TakeAccepted() {
  const bool was = accepted;
  accepted = false;
  return was;
}

std::string SourceFile(std::string_view relative) {
  const std::string path = std::string(REGRASP_SOURCE_DIR) + "/" + std::string(relative);
  std::ifstream in(path, std::ios::binary);
  if (!in) Finding("seed file " + path + " cannot be read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace regrasp::fuzz
