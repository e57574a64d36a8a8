#pragma once
// A progress bar with ETA on stderr, drawn only when stderr is a terminal and not --quiet.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace penumbra::app {

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  /// Thread-safe; redraws at most ten times a second.
  void update(size_t done, size_t total);
  /// Clears the bar's line.
  void finish();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

/// Whether stderr is a terminal.
bool stderr_is_terminal();

}  // namespace penumbra::app
