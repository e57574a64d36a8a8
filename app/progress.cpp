#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace penumbra::app {

bool stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

ProgressBar::Style progress_style(bool quiet) {
  if (quiet) return ProgressBar::Style::off;
  return stderr_is_terminal() ? ProgressBar::Style::bar : ProgressBar::Style::lines;
}

ProgressBar::ProgressBar(std::string label, Style style)
    : label_(std::move(label)),
      style_(style),
      start_(std::chrono::steady_clock::now()),
      work_start_(start_),
      last_draw_(start_) {
  if (const char* env = std::getenv("PENUMBRA_PROGRESS_INTERVAL"); env && *env)
    line_interval_ = std::chrono::duration<double>(std::max(0.0, std::atof(env)));
}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::update(size_t done, size_t total) {
  if (style_ == Style::off || total == 0) return;
  auto now = std::chrono::steady_clock::now();
  if (done == 0) {  // the work starts now: what came before (loading, building) is not its pace
    std::lock_guard<std::mutex> lock(mutex_);
    work_start_ = now;
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // another thread is drawing; skip rather than wait
  const auto since = now - last_draw_;
  if (style_ == Style::bar && done < total && drawn_ && since < std::chrono::milliseconds(100))
    return;
  // Lines: one every interval (5 s), none for a render shorter than that, none at 100%.
  if (style_ == Style::lines && (since < line_interval_ || done >= total)) return;
  last_draw_ = now;
  drawn_ = true;
  const double fraction = double(done) / double(total);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double working = std::chrono::duration<double>(now - work_start_).count();
  const double eta = fraction > 0 ? working * (1 - fraction) / fraction : 0;
  // A bar redraws ten times a second: its estimate moves a fifth of the way to each new one, so
  // that it does not jump with each tile's cost. Lines, seconds apart, take the new one.
  const double carried = eta_ - std::chrono::duration<double>(since).count();
  const double weight = style_ == Style::lines || eta_ < 0 || fraction < 0.02 ? 1.0 : 0.2;
  eta_ = weight * eta + (1 - weight) * carried;
  eta_ = std::max(0.0, eta_);
  if (style_ == Style::lines) {
    std::fprintf(stderr, "%s: %3d%%, %.1f s elapsed, about %.1f s left\n", label_.c_str(),
                 int(fraction * 100 + 0.5), elapsed, eta_);
    std::fflush(stderr);
    return;
  }
  constexpr int kWidth = 30;
  char bar[kWidth + 1];
  int filled = int(fraction * kWidth + 0.5);
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = 0;
  std::fprintf(stderr, "\r%s [%s] %3d%%  %5.1fs elapsed, ETA %5.1fs ", label_.c_str(), bar,
               int(fraction * 100 + 0.5), elapsed, eta_);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (style_ == Style::bar && drawn_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }
  drawn_ = false;
}

}  // namespace penumbra::app
