#pragma once
// A render's tiles on its threads: in tile_order (so that the tiles done at any moment, and each
// of a budget's waves, are spread over the whole image), here or as a TileSource deals them,
// with progress, cancel, and every thread's counters added up at the end.

#include <tbb/task_arena.h>

#include <atomic>
#include <mutex>
#include <vector>

#include "penumbra/render.h"
#include "tile_renderer.h"

namespace penumbra::renderer {

class TileRun {
 public:
  /// Tiles of `stats.tile_size` pixels over an image of stats.width x stats.height, written to
  /// `image`.
  TileRun(const RenderParams& params, tbb::task_arena& arena, int threads, RenderStats& stats,
          Image& image);

  /// Renders places [begin, end) of tile_order with `tiles`; returns the visibility tests of the
  /// tiles rendered here (with a TileSource: those it dealt to this process).
  uint64_t render_wave(const TileRenderer& tiles, size_t begin, size_t end);

  /// Whether the render was cancelled (and it stops).
  bool stopped();
  /// The pixels of places [begin, end).
  uint64_t pixels(size_t begin, size_t end) const;
  size_t tile_count() const { return order_.size(); }

  /// Puts every thread's counters in the statistics: tests, rays, the estimator's named counters
  /// (`counter_names`), the thread-seconds of tracing and estimating, queries by width.
  void report(const std::vector<std::string>& counter_names) const;

 private:
  const RenderParams& params_;
  tbb::task_arena& arena_;
  int threads_;
  RenderStats& stats_;
  const TileRenderer::Output out_;
  std::vector<size_t> order_;  // tile_order
  const bool local_;
  std::atomic<size_t> tiles_done_{0};
  std::atomic<bool> cancelled_{false};
  std::mutex totals_mutex_, tiles_mutex_;
  TileCounters totals_;
  double busy_seconds_ = 0;
};

/// TSC cycles per second, measured once, to report cycle counts as seconds.
double tsc_per_second();

}  // namespace penumbra::renderer
