#pragma once
// Progress on stderr: a bar with ETA on a terminal, a line every 5 s elsewhere (a log, a pipe;
// $PENUMBRA_PROGRESS_INTERVAL sets the seconds), nothing with --quiet.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace penumbra::app {

class ProgressBar {
 public:
  /// How progress shows: not at all (--quiet), as a bar redrawn in place (a terminal), or as a
  /// line every few seconds (a log file or a pipe, where a redrawn bar is garbage).
  enum class Style { off, bar, lines };
  ProgressBar(std::string label, Style style);
  ~ProgressBar();
  /// Thread-safe; redraws a bar at most ten times a second, writes a line every 5 s. The ETA
  /// is the time since update(0, total), the work's start, scaled by what is left.
  void update(size_t done, size_t total);
  /// Clears the bar's line.
  void finish();

 private:
  std::string label_;
  Style style_;
  bool drawn_ = false;
  double eta_ = -1;  // smoothed, so that it does not jump with each tile's cost
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, work_start_, last_draw_;
  std::chrono::duration<double> line_interval_{5.0};
};

/// The style for stderr: off when quiet, a bar on a terminal, else lines.
ProgressBar::Style progress_style(bool quiet);

/// Whether stderr is a terminal.
bool stderr_is_terminal();

}  // namespace penumbra::app
