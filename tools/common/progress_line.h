// The progress of a long command on stderr (regrasp batch, atlas, evolve, evolve-study): on a
// terminal one bar rewritten in place ("\r\x1b[K" + text) under the permanent lines; off a
// terminal no bar, only the permanent lines, so a log file reads one line per event.
#pragma once

#include <ostream>
#include <string>

namespace regrasp::cli {

/// True when file descriptor 2 is a terminal (the default `tty` of a ProgressLine on stderr).
bool StderrIsTerminal();

class ProgressLine {
 public:
  /// Draws into `out` (must outlive this); `tty` says whether `out` is a terminal.
  ProgressLine(std::ostream& out, bool tty) : out_(out), tty_(tty) {}
  /// On std::cerr, a terminal when StderrIsTerminal().
  ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  bool tty() const { return tty_; }
  /// A permanent line: clears the bar first (End), then writes `text` and "\n".
  void Line(const std::string& text);
  /// On a terminal, replaces the bar by `text` ("\r\x1b[K" + text, flushed); off one, nothing.
  void Bar(const std::string& text);
  /// Clears the bar when one is shown ("\r\x1b[K", flushed), e.g. before the final output.
  void End();

 private:
  std::ostream& out_;
  bool tty_;
  bool bar_shown_ = false;
};

}  // namespace regrasp::cli
