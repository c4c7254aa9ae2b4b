#include "common/progress_line.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace regrasp::cli {
namespace {

// The calls of a batch of two scenes, the second of which crashes, into a string.
std::string Draw(bool tty) {
  std::ostringstream out;
  ProgressLine line(out, tty);
  EXPECT_EQ(line.tty(), tty);
  line.Line("start");
  line.Bar("[1/2] 50%");
  line.Bar("[2/2] 100%");
  line.Line("b: crashed");
  line.Bar("[2/2] 100% crashed 1");
  line.End();
  line.End();
  line.Line("done");
  return out.str();
}

// On a terminal: the bar is rewritten in place, a permanent line clears it first, End clears
// it once (and not again when nothing is shown).
TEST(ProgressLineTest, TerminalRewritesTheBarInPlace) {
  EXPECT_EQ(Draw(true),
            "start\n"
            "\r\x1b[K[1/2] 50%"
            "\r\x1b[K[2/2] 100%"
            "\r\x1b[Kb: crashed\n"
            "\r\x1b[K[2/2] 100% crashed 1"
            "\r\x1b[K"
            "done\n");
}

// Off a terminal: no bar and no escape codes, only the permanent lines.
TEST(ProgressLineTest, PlainOutputHasOnlyLines) {
  EXPECT_EQ(Draw(false), "start\nb: crashed\ndone\n");
}

}  // namespace
}  // namespace regrasp::cli
