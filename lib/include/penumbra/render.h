#pragma once
// Rendering a scene: a camera ray through each pixel centre, more inside the pixels on an edge
// (adaptive anti-aliasing), direct illumination of the hit points by every light with soft
// shadows, optionally mirror reflections.
//
//   penumbra::Scene scene = penumbra::load_scene("data/scenes/default.json");
//   penumbra::RenderParams params;          // the adaptive integrator, default settings
//   penumbra::RenderResult result = penumbra::render(scene, params);
//   // result.image has channels R G B A, visibility.tests, visibility.fraction, visibility.noise
//
// The image depends only on the scene, the parameters and the seed: not on the thread count,
// the tile order or the machine.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "penumbra/image.h"
#include "penumbra/scene.h"

namespace penumbra {

/// Upper bounds that keep a bad parameter or a huge scene from exhausting the machine: a render
/// beyond them is an InputError before anything is allocated. The k* constants are the largest
/// values scene files may carry at all.
struct RenderLimits {
  static constexpr int kMaxResolution = 16384;
  static constexpr int kMaxSamplesPerPixel = 1 << 20;
  static constexpr int kMaxReflectionDepth = 8;
  int max_resolution = kMaxResolution;              ///< per side
  int max_samples_per_pixel = kMaxSamplesPerPixel;  ///< light samples (brute, ratio: spp)
  int max_reflection_depth = kMaxReflectionDepth;
  uint64_t max_triangles = 0;  ///< 0: no fixed limit, only the memory estimate's
  /// The share of the machine's available memory (MemAvailable) the estimated footprint (BVH,
  /// framebuffer) may take; 0 disables the check.
  double max_memory_fraction = 0.8;
};

/// How much time the acceleration structure's build spends to make rays cheaper. `automatic`
/// chooses `low` (a Morton build: about 2.5x faster to build, rays about 12% dearer) when the
/// scene has more triangles than half its pixels times its lights, where the build is the
/// larger part of the time (docs/BENCHMARKS_HISTORY.md measured the crossover), else `medium`.
enum class BvhQuality { automatic, low, medium, high };

/// "auto", "low", "medium", "high".
const char* bvh_quality_name(BvhQuality quality);
/// The quality of that name, or none.
std::optional<BvhQuality> bvh_quality_named(const std::string& name);
/// The quality `automatic` resolves to for a scene of `triangles` seen at `pixels` by `lights`.
BvhQuality choose_bvh_quality(uint64_t triangles, uint64_t pixels, size_t lights);

/// Where a render's tiles come from, when not all of them are rendered here: a distributed
/// render hands each process the tiles it asks for. Tiles are numbered in [0, count) in rows
/// (tile_rect gives their pixels); each one's pixels depend only on the scene, the parameters
/// and its place, so any process may render any tile.
class TileSource {
 public:
  virtual ~TileSource() = default;
  /// Called once, after the build, right before the first tile (a distributed render waits
  /// there for the other processes, so that none asks for tiles before all can answer).
  virtual void start() {}
  /// The next place in tile_order's order of the `count` tiles to render, or none when there
  /// are no more before place `end`: places are dealt in turn, each once. A render in waves
  /// (a budget's) renders places [0, end) before the next wave, else `end` is `count`. Called
  /// from the render threads.
  virtual std::optional<size_t> next(size_t count, size_t end) = 0;
  /// Called by a render in waves after each wave, from one thread, with the
  /// visibility tests of the wave's tiles rendered here; returns the wave's tests over every
  /// process (a distributed render waits there for all of them).
  virtual uint64_t end_wave(uint64_t tests) { return tests; }
};

/// Render parameters. Unset integrator settings take the scene's, then the defaults.
struct RenderParams {
  IntegratorSettings settings;
  /// Override the camera's resolution; one side alone keeps the camera's aspect ratio.
  std::optional<int> width;
  std::optional<int> height;
  /// Camera samples in a pixel on an edge (a silhouette, a crease, a depth step): adaptive
  /// anti-aliasing with a box filter; a surface the samples share is shaded once. 1 turns it
  /// off: one ray through each pixel centre.
  static constexpr int kDefaultPixelSamples = 16;
  static constexpr int kMaxPixelSamples = 256;
  int pixel_samples = kDefaultPixelSamples;
  /// Shadow rays start on the smooth surface a mesh's vertex normals describe, not on its flat
  /// triangles (Hanika's shadow terminator fix), so low-poly smooth meshes do not shadow
  /// themselves along their facets. false: from the triangles, as before.
  bool terminator_offset = true;
  static constexpr int kMaxThreads = 1024;
  int threads = 0;     ///< 0: all hardware threads; at most kMaxThreads
  int tile_size = 16;  ///< pixels per tile side
  BvhQuality bvh_quality = BvhQuality::automatic;
  /// Called with (0, tiles total) when the tiles start (after the build), then from the render
  /// threads with (tiles done, tiles total) as each ends; keep it cheap.
  std::function<void(size_t, size_t)> progress;
  /// Called with a line on what the render does before its tiles start: each trial of the
  /// quality pilot (a goal's). Null: nothing said.
  std::function<void(const std::string&)> status;
  /// Null: every tile, here. Else only the tiles it gives (progress is then not called, and the
  /// black-image warning, which needs the whole image, is left to the caller).
  TileSource* tile_source = nullptr;
  /// Set to true from any thread to stop; render() then throws CancelledError.
  const std::atomic<bool>* cancel = nullptr;
  RenderLimits limits;
};

/// What a render cost.
/// Occlusion queries of one width: how many were issued and how full they were.
struct QueryWidthStats {
  int width = 1;              ///< lanes per query: 1, 4, 8 or 16
  uint64_t queries = 0;       ///< queries issued
  uint64_t active_lanes = 0;  ///< lanes that carried a ray (visibility tests)
  /// Active lanes over lanes issued: 1 when every query is full.
  double occupancy() const { return queries ? double(active_lanes) / double(queries * width) : 0; }
};

/// With a quality goal (IntegratorSettings::goal): what the pilot measured and chose.
struct QualityPilotStats {
  std::string goal;       ///< "target_error" or "budget"
  double goal_value = 0;  ///< the error asked for, or the tests per pixel
  std::string parameter;  ///< the quality parameter it set ("split_tolerance")
  double value = 0;       ///< the value the render used
  double predicted = 0;   ///< the pilot's error, or tests per pixel, at that value
  /// Every trial: the value, its tests per pixel, its estimated error (-1: not measured; a
  /// target error's first trial is the reference).
  struct Trial {
    double value = 0, tests_per_pixel = 0, error = -1;
  };
  std::vector<Trial> trials;
  size_t tiles = 0;               ///< pilot tiles (32 x 32 pixels)
  uint64_t pixels = 0;            ///< their pixels
  uint64_t visibility_tests = 0;  ///< every trial's, not in RenderStats::visibility_tests
  double seconds = 0;             ///< wall clock, after the build and before the render
  /// A budget's render goes in waves of tiles spread over the image, the first at `value`,
  /// each next at the value that spends what is left of the budget on what is left: each
  /// wave's value, pixels and tests.
  struct Wave {
    double value = 0;
    uint64_t pixels = 0, visibility_tests = 0;
  };
  std::vector<Wave> waves;
};

struct RenderStats {
  std::string integrator;
  int width = 0, height = 0;
  uint64_t seed = 0;
  int reflection_depth = 0;
  int threads = 0;
  uint64_t visibility_tests = 0;  ///< active lanes of every occlusion query
  uint64_t camera_rays = 0;
  uint64_t reflection_rays = 0;
  int pixel_samples = 1;             ///< the most camera samples a pixel took
  uint64_t supersampled_pixels = 0;  ///< pixels on an edge, which took pixel_samples
  uint64_t extra_shaded_points = 0;  ///< their surfaces shaded beyond the pixel centres
  uint64_t triangles = 0;
  int tile_size = 0;          ///< pixels per tile side, as rendered (aligned to the estimator's)
  size_t tile_count = 0;      ///< tiles in the image
  std::vector<size_t> tiles;  ///< with a TileSource: the tiles this render did, in order done
  double build_seconds = 0;   ///< acceleration structure
  std::string bvh_quality;    ///< the build quality used: "low", "medium" or "high"
  double render_seconds = 0;  ///< tracing and shading (wall clock)
  /// Thread-seconds inside Embree (tracing: the shadow rays' occlusion queries and the camera
  /// and mirror rays' closest hits), and in the rest of the render (estimating: the
  /// integrator's bookkeeping and closed forms, shading): the balance between the rays and
  /// what decides them.
  double trace_thread_seconds = 0, estimate_thread_seconds = 0;
  double shadow_thread_seconds = 0;  ///< the occlusion queries' part of tracing
  /// The occlusion queries by width (1, 4, 8, 16), those that were issued.
  std::vector<QueryWidthStats> query_widths;
  /// Occlusion-query thread-seconds per visibility test, in nanoseconds: what a test costs.
  double ns_per_visibility_test() const {
    return visibility_tests ? 1e9 * shadow_thread_seconds / double(visibility_tests) : 0;
  }
  /// The integrator's parameters as used (defaults included), in its table's order.
  std::vector<ParameterSetting> parameters;
  /// The integrator's own counters by name (the adaptive one: patches visited, subdivisions,
  /// coherent and split packets, interpolated, classified and fallback points).
  std::vector<std::pair<std::string, uint64_t>> counters;
  /// The quality pilot, when a goal was given.
  std::optional<QualityPilotStats> pilot;
  /// Settings that had no effect (a parameter of another integrator), one sentence each.
  std::vector<std::string> warnings;

  /// The counter called `name`, 0 when there is none.
  uint64_t counter(const std::string& name) const {
    for (const auto& c : counters)
      if (c.first == name) return c.second;
    return 0;
  }
};

/// The rendered image and its statistics.
struct RenderResult {
  /// Channels: R, G, B, A (linear scene-referred Rec.709), visibility.tests (occlusion queries
  /// per pixel, all bounces), visibility.fraction (unoccluded-weighted visible fraction of the
  /// lights at the primary hit; 1 where nothing was hit), visibility.noise (the adaptive
  /// integrator's largest noise measure at the primary hit; 0 for the others).
  Image image;
  RenderStats stats;
};

/// A tile's pixels: its top-left corner and size.
struct TileRect {
  int x0 = 0, y0 = 0, width = 0, height = 0;
};
/// The order tiles go in (indices in rows of tiles_x), every stretch of it spread evenly over
/// the image, so that the tiles done at any moment, a process's share of them, or a budget's
/// wave are a fair sample of it all: the first quarter holds one tile of every 2 x 2 block, the
/// first sixteenth one of every 4 x 4, and so on (a scrambled bit-reversed Morton order; the
/// scramble varies which tile of a block comes first).
std::vector<size_t> tile_order(int tiles_x, int tiles_y);
/// The pixels of tile `index` of a render of `stats` (tiles in rows of stats.tile_size).
TileRect tile_rect(const RenderStats& stats, size_t index);

/// The warning for an image whose R, G and B are all zero, or none.
std::optional<std::string> black_image_warning(const Image& image);

/// Checks `settings` as a render would, before any work: the integrator's name and every value
/// against its parameter table (InputError naming where a bad value was given). Returns what
/// would have no effect (a parameter of another integrator), one sentence each.
std::vector<std::string> check_settings(const IntegratorSettings& settings);

/// Renders `scene`. Throws InputError for parameters out of range, CancelledError on cancel.
RenderResult render(const Scene& scene, const RenderParams& params = {});

}  // namespace penumbra
