#include "progress_line.h"

#include <unistd.h>

#include <iostream>

namespace regrasp::cli {

bool StderrIsTerminal() { return ::isatty(2) == 1; }

ProgressLine::ProgressLine() : ProgressLine(std::cerr, StderrIsTerminal()) {}

void ProgressLine::Line(const std::string& text) {
  End();
  out_ << text << "\n";
}

void ProgressLine::Bar(const std::string& text) {
  if (!tty_) return;
  out_ << "\r\x1b[K" << text << std::flush;
  bar_shown_ = true;
}

void ProgressLine::End() {
  if (tty_ && bar_shown_) out_ << "\r\x1b[K" << std::flush;
  bar_shown_ = false;
}

}  // namespace regrasp::cli
