// Run progress for people: a bar redrawn in place on a terminal (at most 4 times a
// second), plain lines every ~5 s otherwise (logs, CI), both on stderr so that stdout
// carries only the summary JSON.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "shearcell/simulation.h"

namespace shearcell::cli {

class ProgressBar {
 public:
  /// tty: draw a bar (else plain lines).
  ProgressBar(std::FILE* out, bool tty);
  void update(const Progress& p);
  /// Ends the bar's line so that later messages start on a fresh one.
  void finish();

  static std::string format_duration(double seconds);

 private:
  std::string bar_line(const Progress& p) const;
  std::string plain_line(const Progress& p) const;

  std::FILE* out_;
  bool tty_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
  bool first_ = true;
};

}  // namespace shearcell::cli
