// A render's tiles on its threads (tile_run.h).

#include "tile_run.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <x86intrin.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "../backend/ray_queries.h"
#include "penumbra/error.h"
#include "penumbra/stopwatch.h"

namespace penumbra::renderer {

double tsc_per_second() {
  static const double rate = [] {
    Stopwatch clock;
    uint64_t c0 = __rdtsc();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return double(__rdtsc() - c0) / clock.seconds();
  }();
  return rate;
}

// Tiles go in tile_order, not in rows: the tiles done at any moment are spread over all of the
// image, so that the share done is the share of the work done (a sky of cheap tiles first would
// make the ETA a fraction of the truth), and each of a budget's waves, a stretch of that order,
// is a stratified sample of the whole. (A golden-ratio stride over the tiles in rows was 16% off
// the dragon's mean cost in its first eighth.) Images do not depend on the order.
TileRun::TileRun(const RenderParams& params, tbb::task_arena& arena, int threads,
                 RenderStats& stats, Image& image)
    : params_(params),
      arena_(arena),
      threads_(threads),
      stats_(stats),
      out_(TileRenderer::Output::channels_of(image)),
      local_(!params.tile_source) {
  const int T = stats.tile_size;
  const int tiles_x = (stats.width + T - 1) / T, tiles_y = (stats.height + T - 1) / T;
  order_ = tile_order(tiles_x, tiles_y);
  stats.tile_count = order_.size();
}

bool TileRun::stopped() {
  if (cancelled_.load(std::memory_order_relaxed) ||
      (params_.cancel && params_.cancel->load(std::memory_order_relaxed)))
    return cancelled_ = true;
  return false;
}

uint64_t TileRun::pixels(size_t begin, size_t end) const {
  uint64_t sum = 0;
  for (size_t place = begin; place < end; ++place) {
    const TileRect t = tile_rect(stats_, order_[place]);
    sum += uint64_t(t.width) * uint64_t(t.height);
  }
  return sum;
}

uint64_t TileRun::render_wave(const TileRenderer& tiles, size_t begin, size_t end) {
  std::atomic<uint64_t> wave_tests{0};
  const size_t count = order_.size();
  // The wave's tiles here (in tile_order), or those the source gives, one task a thread pulling
  // them.
  const size_t tasks = local_ ? end - begin : size_t(threads_);
  arena_.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, tasks, 1), [&](const tbb::blocked_range<size_t>& range) {
          backend::enable_fast_float_mode();
          Stopwatch busy;
          TileCounters counters;
          auto render_tile = [&](size_t at) {
            const TileRect t = tile_rect(stats_, at);
            tiles.render(t.x0, t.y0, t.width, t.height, out_, counters);
          };
          for (size_t task = range.begin(); task != range.end() && !stopped(); ++task) {
            if (local_) {
              render_tile(order_[begin + task]);
              const size_t done = ++tiles_done_;
              if (params_.progress) params_.progress(done, count);
              continue;
            }
            while (!stopped()) {
              const std::optional<size_t> place = params_.tile_source->next(count, end);
              if (!place) break;
              if (*place >= end) throw Error("the tile source gave a tile out of range");
              render_tile(order_[*place]);
              std::lock_guard<std::mutex> lock(tiles_mutex_);
              stats_.tiles.push_back(order_[*place]);
            }
          }
          wave_tests += counters.estimator.queries.visibility_tests;
          std::lock_guard<std::mutex> lock(totals_mutex_);
          totals_.add(counters);
          busy_seconds_ += busy.seconds();
        });
  });
  return wave_tests;
}

void TileRun::report(const std::vector<std::string>& counter_names) const {
  RenderStats& stats = stats_;
  const backend::QueryCounters& queries = totals_.estimator.queries;
  stats.visibility_tests = queries.visibility_tests;
  stats.reflection_rays = totals_.reflection_rays;
  stats.camera_rays = queries.closest_hit_queries - totals_.reflection_rays;
  stats.supersampled_pixels = totals_.supersampled_pixels;
  stats.extra_shaded_points = totals_.extra_shaded_points;
  for (size_t c = 0; c < counter_names.size(); ++c)
    stats.counters.emplace_back(counter_names[c], totals_.estimator.named[c]);
  stats.shadow_thread_seconds = double(queries.occlusion_cycles) / tsc_per_second();
  stats.trace_thread_seconds =
      stats.shadow_thread_seconds + double(queries.intersect_cycles) / tsc_per_second();
  for (int w = 0; w < 4; ++w)
    if (queries.queries_by_width[w])
      stats.query_widths.push_back({backend::QueryCounters::kWidths[w], queries.queries_by_width[w],
                                    queries.active_by_width[w]});
  stats.estimate_thread_seconds = std::max(0.0, busy_seconds_ - stats.trace_thread_seconds);
}

}  // namespace penumbra::renderer
