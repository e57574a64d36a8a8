// The render driver: resolves parameters, builds the backend, splits the image into tiles and
// runs them on TBB's threads (a tile's work is tile_renderer.h's). Tiles are aligned to a multiple
// of 8 pixels, so that estimators that work on pixel blocks see the same blocks whatever the tile
// size and thread count.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>

#include "../backend/ray_queries.h"
#include "../integrator/direct_light_estimator.h"
#include "../integrator/sampler.h"
#include "../lights/light_model.h"
#include "budget_waves.h"
#include "penumbra/error.h"
#include "penumbra/input_file.h"
#include "penumbra/irradiance.h"
#include "penumbra/render.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"
#include "quality_pilot.h"
#include "tile_renderer.h"
#include "tile_run.h"

namespace penumbra {
namespace {

struct Resolved {
  const integrator::Integrator* integrator;
  uint64_t seed;
  int reflection_depth;
  IntegratorSettings settings;  // the command line's over the scene's
  renderer::TileSettings tile;
  int threads;
  std::vector<std::string> warnings;
};

void check(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

Resolved resolve(const Scene& scene, const RenderParams& p) {
  Resolved r;
  r.settings = p.settings.over(scene.integrator);
  r.warnings = check_settings(r.settings);
  r.integrator = integrator::find_integrator(r.settings.type.value_or(kDefaultIntegrator));
  r.seed = r.settings.seed.value_or(0);
  r.reflection_depth = r.settings.reflection_depth.value_or(1);
  Camera& camera = r.tile.camera;
  camera = scene.camera;
  // One side given: the other keeps the camera's aspect ratio (as pbrt and Cycles scale).
  const double aspect = double(scene.camera.width) / double(std::max(1, scene.camera.height));
  if (p.width) camera.width = *p.width;
  if (p.height) camera.height = *p.height;
  if (p.width && !p.height) camera.height = std::max(1, int(std::lround(*p.width / aspect)));
  if (p.height && !p.width) camera.width = std::max(1, int(std::lround(*p.height * aspect)));
  r.tile.seed = r.seed;
  r.tile.reflection_depth = r.reflection_depth;
  r.tile.pixel_samples = p.pixel_samples;
  r.tile.terminator_offset = p.terminator_offset;
  r.threads = p.threads > 0 ? p.threads : int(std::max(1u, std::thread::hardware_concurrency()));

  const RenderLimits& limits = p.limits;
  const int max_res = limits.max_resolution;
  check(camera.width >= 1 && camera.width <= max_res && camera.height >= 1 &&
            camera.height <= max_res,
        "resolution " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
            " out of range (1.." + std::to_string(max_res) + " per side)");
  check(r.reflection_depth >= 0 && r.reflection_depth <= limits.max_reflection_depth,
        "reflection depth " + std::to_string(r.reflection_depth) + " out of range (0.." +
            std::to_string(limits.max_reflection_depth) + ")");
  const uint64_t triangles = scene.triangle_count();
  check(limits.max_triangles == 0 || triangles <= limits.max_triangles,
        "the scene has " + std::to_string(triangles) + " triangles, more than the limit of " +
            std::to_string(limits.max_triangles));
  if (limits.max_memory_fraction > 0) {
    // Embree's BVH and its copies of the vertices and indices take about 150 bytes a triangle;
    // the framebuffer 7 float channels a pixel, twice while it is written out.
    const double need =
        150.0 * double(triangles) + 2.0 * 7 * 4 * double(camera.width) * double(camera.height);
    require_memory(need, limits.max_memory_fraction, "",
                   "the render (" + std::to_string(triangles) + " triangles, " +
                       std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                       " pixels)");
  }
  check(p.pixel_samples >= 1 && p.pixel_samples <= RenderParams::kMaxPixelSamples,
        "pixel samples " + std::to_string(p.pixel_samples) + " out of range (1.." +
            std::to_string(RenderParams::kMaxPixelSamples) + ")");
  check(p.tile_size >= 1 && p.tile_size <= 1024, "tile size out of range (1..1024)");
  check(p.threads >= 0 && p.threads <= RenderParams::kMaxThreads,
        "thread count out of range (0.." + std::to_string(RenderParams::kMaxThreads) + ")");
  check(!scene.lights.empty() || scene.has_sky(), "the scene has no lights and no sky");
  // A framed camera is as far from the scene as its size asks: a scene near the coordinate
  // limit framed from afar puts it where no ray can start.
  if (!is_within(camera.position, kMaxCameraCoordinate) ||
      !is_within(camera.look_at, kMaxCameraCoordinate) || !is_finite(camera.up))
    throw InputError(scene.files.empty() ? std::string("the scene") : scene.files.front(), "camera",
                     "the camera is at (" + shortest_text(camera.position.x) + ", " +
                         shortest_text(camera.position.y) + ", " +
                         shortest_text(camera.position.z) +
                         "), beyond +-1e18 where rays can "
                         "start: the scene is too large to frame from there (a smaller --fit or "
                         "--distance, or scale the scene down)");
  if (const std::optional<QualityGoal>& goal = r.settings.goal) {
    const std::string& knob = r.integrator->quality.parameter;
    if (knob.empty())
      throw InputError("", goal->origin,
                       "the " + r.integrator->name + " integrator takes no quality goal");
    if (const auto given = r.settings.parameters.find(knob); given != r.settings.parameters.end())
      throw InputError(
          "", goal->origin,
          std::string(goal->key()) + " sets " + knob + ", which " +
              (given->second.file.empty() ? given->second.element
                                          : given->second.file + ": " + given->second.element) +
              " gives too: give one of them");
    const bool budget = goal->kind == QualityGoal::Kind::budget;
    const double lo = budget ? QualityGoal::kMinBudget : QualityGoal::kMinError,
                 hi = budget ? QualityGoal::kMaxBudget : QualityGoal::kMaxError;
    if (!(goal->value >= lo && goal->value <= hi))
      throw InputError("", goal->origin,
                       "value " + parameter_text(goal->value) + " out of range [" +
                           parameter_text(lo) + ", " + parameter_text(hi) + "]");
  }
  return r;
}

// The integrator's estimator with the given parameters; with a goal's, its quality parameter at
// `value` (the pilot's trials, a budget's waves), and the knob's reference parameters for the
// pilot's reference.
std::unique_ptr<integrator::DirectLightEstimator> make_estimator(
    const Resolved& r, const integrator::EstimatorContext& context, std::optional<double> value,
    bool reference = false) {
  const integrator::QualityKnob& knob = r.integrator->quality;
  integrator::GivenParameters given = r.settings.parameters;
  if (value)
    given[knob.parameter] = {
        knob.integer ? ParameterValue(int64_t(std::llround(*value))) : ParameterValue(*value), "",
        r.settings.goal->origin, ""};
  if (reference)
    for (const auto& [key, v] : knob.reference) given[key] = {v, "", "the pilot's reference", ""};
  return r.integrator->make(context, given);
}

// The quality pilot's trials (quality_pilot.h): tiles rendered with the quality parameter at
// a value, packed one below the other.
struct Pilot {
  const Scene& scene;
  const backend::RayQueries& rays;
  const Resolved& r;
  const integrator::EstimatorContext& context;
  renderer::TileSettings tile_settings;
  tbb::task_arena& arena;
  const std::atomic<bool>* cancel;
  const std::function<void(const std::string&)>& status;

  renderer::PilotImage operator()(double value, uint64_t seed, bool reference,
                                  const std::vector<size_t>& tiles) const {
    const Stopwatch clock;
    const integrator::QualityKnob& knob = r.integrator->quality;
    const std::unique_ptr<integrator::DirectLightEstimator> estimator =
        make_estimator(r, context, value, reference);
    renderer::TileSettings settings = tile_settings;
    settings.seed = seed;
    const renderer::TileRenderer renderer(scene, rays, *estimator, settings, cancel);
    constexpr int T = renderer::kPilotTile;
    const Camera& camera = settings.camera;
    const size_t tiles_x = size_t((camera.width + T - 1) / T);
    std::vector<TileRect> rects(tiles.size());
    uint64_t pixels = 0;
    for (size_t k = 0; k < tiles.size(); ++k) {
      TileRect& t = rects[k];
      t.x0 = int(tiles[k] % tiles_x) * T, t.y0 = int(tiles[k] / tiles_x) * T;
      t.width = std::min(T, camera.width - t.x0), t.height = std::min(T, camera.height - t.y0);
      pixels += uint64_t(t.width) * uint64_t(t.height);
    }
    renderer::PilotImage pilot;
    Image& img = pilot.image;
    img = Image(T, T * int(tiles.size()));
    const renderer::TileRenderer::Output packed = renderer::TileRenderer::Output::channels_of(img);
    pilot.tile_tests.assign(tiles.size(), 0);
    arena.execute([&] {
      tbb::parallel_for(size_t(0), tiles.size(), [&](size_t k) {
        backend::enable_fast_float_mode();
        const TileRect& t = rects[k];
        renderer::TileCounters counters;
        renderer.render(t.x0, t.y0, t.width, t.height, packed.window(k * T * T, T, t.x0, t.y0),
                        counters);
        pilot.tile_tests[k] = counters.estimator.queries.visibility_tests;
      });
    });
    if (cancel && cancel->load()) throw CancelledError();
    if (status) {
      uint64_t sum = 0;
      for (uint64_t tests : pilot.tile_tests) sum += tests;
      char line[200];
      std::snprintf(line, sizeof line,
                    "quality pilot: %s at %s %.4g, %zu tiles: %.2f tests/pixel, %.2f s",
                    reference ? "reference" : "trial", knob.parameter.c_str(), value, tiles.size(),
                    double(sum) / double(std::max<uint64_t>(1, pixels)), clock.seconds());
      status(line);
    }
    return pilot;
  }
};

// Area lights that face away from every corner of the scene's bounds light nothing the camera
// can see: almost always edges given in the wrong order. Said, not silently rendered black.
std::vector<bool> warn_lights_facing_away(const Scene& scene, std::vector<std::string>& warnings) {
  std::vector<bool> said(scene.lights.size(), false);
  const Bounds3 b = scene.bounds();
  if (b.empty()) return said;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    // One-sided lights have a front normal; lines shine all around.
    const std::unique_ptr<lights::LightModel> model = lights::make_light_model(scene.lights[l]);
    const Vec3 front = model->normal();
    if (max_abs_component(front) == 0) continue;
    const std::optional<std::pair<Vec3, Vec3>> plane{{model->hull().front(), front}};
    bool any_in_front = false;
    for (int c = 0; c < 8 && !any_in_front; ++c) {
      const Vec3 corner{c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z};
      any_in_front = dot(plane->second, corner - plane->first) > 0;
    }
    if (!any_in_front) {
      warnings.push_back(std::string(light_type_name(scene.lights[l])) + " light " +
                         std::to_string(l + 1) +
                         " faces away from the whole scene, so it lights nothing (are its "
                         "edges or vertices in the opposite order?)");
      said[l] = true;
    }
  }
  return said;
}

// Lights that reach none of the surfaces the camera sees (a 32 x 32 grid of its rays): behind
// them, below their horizon, or shining at their unseen side. Unoccluded light only, so a light
// that is merely shadowed everywhere is not said; scenes of more than 64 lights are not checked
// (the check is to cost milliseconds).
void warn_lights_reaching_nothing_seen(const Scene& scene, const backend::RayQueries& rays,
                                       const Camera& camera, std::vector<std::string>& warnings,
                                       const std::vector<bool>& said) {
  if (scene.lights.empty() || scene.lights.size() > 64) return;
  constexpr int kGrid = 32;
  std::vector<std::pair<Vec3, Vec3>> seen;  // points and their normals, facing the camera
  backend::QueryCounters counters;
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const Vec3 d = camera.ray_direction((i + 0.5f) * float(camera.width) / kGrid,
                                          (j + 0.5f) * float(camera.height) / kGrid);
      const auto hit = rays.intersect(backend::Ray{camera.position, d, 0, INFINITY}, counters);
      if (!hit) continue;
      const Vec3 n = dot(hit->shading_normal, d) > 0 ? -hit->shading_normal : hit->shading_normal;
      seen.emplace_back(hit->position, n);
    }
  if (seen.empty()) return;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    if (said[l]) continue;
    bool reaches = false;
    for (size_t k = 0; k < seen.size() && !reaches; ++k)
      reaches =
          max_component(unoccluded_irradiance(scene.lights[l], seen[k].first, seen[k].second)) > 0;
    if (!reaches)
      warnings.push_back(std::string(light_type_name(scene.lights[l])) + " light " +
                         std::to_string(l + 1) +
                         " reaches none of the surfaces the camera sees (it is behind or below "
                         "them, or shines at their far side)");
  }
}

// Chooses the quality parameter's value for the goal; its trials' figures for the statistics.
QualityPilotStats run_pilot(const Scene& scene, const backend::RayQueries& rays, const Resolved& r,
                            const integrator::EstimatorContext& context,
                            const lights::Environment* sky, tbb::task_arena& arena,
                            const RenderParams& params, std::vector<std::string>& warnings) {
  const Stopwatch clock;
  Pilot pilot{scene, rays, r, context, r.tile, arena, params.cancel, params.status};
  pilot.tile_settings.sky = sky;
  const QualityGoal& goal = *r.settings.goal;
  const Camera& camera = r.tile.camera;
  const renderer::QualityChoice choice = renderer::choose_quality(
      r.integrator->quality, goal, std::cref(pilot), r.seed, camera.width, camera.height);
  QualityPilotStats s;
  s.goal = goal.key();
  s.goal_value = goal.value;
  s.parameter = r.integrator->quality.parameter;
  s.value = r.integrator->quality.integer ? std::round(choice.value) : choice.value;
  s.predicted = choice.predicted;
  for (const renderer::PilotTrial& t : choice.trials)
    s.trials.push_back({t.value, t.tests_per_pixel, t.error});
  s.tiles = choice.tiles;
  s.pixels = choice.pixels;
  s.visibility_tests = choice.pilot_tests;
  s.seconds = clock.seconds();
  for (const std::string& w : choice.warnings) warnings.push_back(goal.origin + ": " + w);
  return s;
}

}  // namespace

const char* bvh_quality_name(BvhQuality quality) {
  switch (quality) {
    case BvhQuality::low:
      return "low";
    case BvhQuality::medium:
      return "medium";
    case BvhQuality::high:
      return "high";
    default:
      return "auto";
  }
}

std::optional<BvhQuality> bvh_quality_named(const std::string& name) {
  for (BvhQuality q :
       {BvhQuality::automatic, BvhQuality::low, BvhQuality::medium, BvhQuality::high})
    if (name == bvh_quality_name(q)) return q;
  return std::nullopt;
}

BvhQuality choose_bvh_quality(uint64_t triangles, uint64_t pixels, size_t lights) {
  return 2 * triangles > pixels * std::max<uint64_t>(1, lights) ? BvhQuality::low
                                                                : BvhQuality::medium;
}

namespace {

// What the parameters decide, before any work.
void start_stats(const Scene& scene, const Resolved& r, RenderStats& stats) {
  stats.integrator = r.integrator->name;
  stats.width = r.tile.camera.width;
  stats.height = r.tile.camera.height;
  stats.pixel_samples = r.tile.pixel_samples;
  stats.seed = r.seed;
  stats.reflection_depth = r.reflection_depth;
  stats.threads = r.threads;
  stats.triangles = scene.triangle_count();
  stats.warnings = r.warnings;
}

// The BVH at the quality asked for, or at the one the scene and image pay for.
std::unique_ptr<backend::RayQueries> build_rays(const Scene& scene, const RenderParams& params,
                                                tbb::task_arena& arena, RenderStats& stats) {
  const BvhQuality quality =
      params.bvh_quality != BvhQuality::automatic
          ? params.bvh_quality
          : choose_bvh_quality(stats.triangles, uint64_t(stats.width) * uint64_t(stats.height),
                               scene.lights.size());
  stats.bvh_quality = bvh_quality_name(quality);
  std::unique_ptr<backend::RayQueries> rays;
  arena.execute([&] { rays = std::make_unique<backend::RayQueries>(scene, quality); });
  return rays;
}

// A budget's waves (budget_waves.h), from the pilot's trials.
std::optional<renderer::BudgetWaves> budget_waves(const Resolved& r, const RenderStats& stats) {
  if (!r.settings.goal || r.settings.goal->kind != QualityGoal::Kind::budget) return std::nullopt;
  std::vector<renderer::BudgetWaves::Trial> trials;
  for (const QualityPilotStats::Trial& t : stats.pilot->trials)
    trials.push_back({t.value, t.tests_per_pixel});
  return renderer::BudgetWaves(r.integrator->quality, r.settings.goal->value,
                               uint64_t(stats.width) * uint64_t(stats.height), stats.pilot->value,
                               std::move(trials), stats.pilot->pixels);
}

// Tiles are a multiple of 8 pixels and of the estimator's blocks.
int aligned_tile_size(int asked, int alignment) {
  return ((asked + 7) / 8 * 8 + alignment - 1) / alignment * alignment;
}

}  // namespace

RenderResult render(const Scene& scene, const RenderParams& params) {
  const Resolved r = resolve(scene, params);
  RenderResult result;
  RenderStats& stats = result.stats;
  start_stats(scene, r, stats);
  const std::vector<bool> facing_away = warn_lights_facing_away(scene, stats.warnings);

  tbb::task_arena arena(r.threads);
  Stopwatch build;
  const std::unique_ptr<backend::RayQueries> rays = build_rays(scene, params, arena, stats);
  // The sky's model (a map's pyramid and harmonics), once for the estimator and the tiles.
  std::optional<lights::Environment> sky;
  if (scene.has_sky()) sky.emplace(scene.sky, scene.sky_map);
  integrator::EstimatorCache cache;  // the pilot's trials and the waves share the occluder tree
  const integrator::EstimatorContext context{
      scene,
      *rays,
      params.limits,
      sky ? &*sky : nullptr,
      uint64_t(stats.width) * uint64_t(stats.height),
      &cache,
      r.settings.goal && r.settings.goal->kind == QualityGoal::Kind::budget};
  if (r.settings.goal) {
    stats.build_seconds = build.seconds();
    stats.pilot =
        run_pilot(scene, *rays, r, context, sky ? &*sky : nullptr, arena, params, stats.warnings);
    build = Stopwatch();
  }
  std::optional<renderer::BudgetWaves> waves = budget_waves(r, stats);
  // The estimator's own structures (the adaptive one's occluder tree) count as build time.
  std::unique_ptr<integrator::DirectLightEstimator> estimator = make_estimator(
      r, context, stats.pilot ? std::optional<double>(stats.pilot->value) : std::nullopt);
  stats.build_seconds += build.seconds();
  warn_lights_reaching_nothing_seen(scene, *rays, r.tile.camera, stats.warnings, facing_away);
  stats.parameters = estimator->parameters();
  stats.tile_size = aligned_tile_size(params.tile_size, estimator->tile_alignment());
  renderer::TileSettings tile_settings = r.tile;
  tile_settings.sky = sky ? &*sky : nullptr;

  result.image = Image(stats.width, stats.height);
  renderer::TileRun run(params, arena, r.threads, stats, result.image);
  const std::vector<size_t> wave_ends =
      waves ? renderer::budget_wave_ends(run.tile_count()) : std::vector<size_t>{run.tile_count()};
  if (params.tile_source) params.tile_source->start();
  Stopwatch rendering;
  if (params.progress && !params.tile_source) params.progress(0, run.tile_count());
  for (size_t wave = 0, begin = 0; wave < wave_ends.size() && !run.stopped(); ++wave) {
    const size_t end = wave_ends[wave];
    if (wave > 0) estimator = make_estimator(r, context, waves->value());
    const renderer::TileRenderer tiles(scene, *rays, *estimator, tile_settings, params.cancel);
    const uint64_t tests = run.render_wave(tiles, begin, end);
    if (waves && !run.stopped()) {
      // Every process's tests of the wave choose the next one's value, the same everywhere.
      const uint64_t all = params.tile_source ? params.tile_source->end_wave(tests) : tests;
      const uint64_t pixels = run.pixels(begin, end);
      stats.pilot->waves.push_back({waves->value(), pixels, all});
      waves->record(pixels, all);
    }
    begin = end;
  }
  stats.render_seconds = rendering.seconds();
  // A cancel during the last tiles left them unfinished: the image is not returned.
  if (run.stopped() || (params.cancel && params.cancel->load())) throw CancelledError();
  run.report(estimator->counter_names());
  if (!params.tile_source)
    if (auto black = black_image_warning(result.image)) stats.warnings.push_back(*black);
  require_finite_image(result.image,
                       scene.files.empty() ? std::string("the scene") : scene.files.front());
  return result;
}

std::vector<size_t> tile_order(int tiles_x, int tiles_y) {
  // The key's leading 2-bit digit is a tile's place in its 2 x 2 block, the next its block's
  // place in its 4 x 4 block, and so on; each digit is scrambled by a hash of the block it is
  // in, a bijection within the block. Sorted by key, each prefix is stratified at every scale.
  int levels = 0;
  while ((1 << levels) < std::max(tiles_x, tiles_y)) ++levels;
  std::vector<std::pair<uint64_t, size_t>> keyed;
  keyed.reserve(size_t(std::max(0, tiles_x)) * size_t(std::max(0, tiles_y)));
  for (int y = 0; y < tiles_y; ++y)
    for (int x = 0; x < tiles_x; ++x) {
      uint64_t key = 0;
      for (int l = 0; l < levels; ++l) {
        const uint64_t digit = uint64_t((x >> l) & 1) | uint64_t((y >> l) & 1) << 1;
        const uint64_t block = (uint64_t(x >> (l + 1)) << 32) | uint64_t(y >> (l + 1));
        key = key << 2 | (digit ^ (integrator::mix64(block * 64 + uint64_t(l)) & 3));
      }
      keyed.emplace_back(key, size_t(y) * size_t(tiles_x) + size_t(x));
    }
  std::sort(keyed.begin(), keyed.end());
  std::vector<size_t> order(keyed.size());
  for (size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

TileRect tile_rect(const RenderStats& stats, size_t index) {
  const int T = std::max(1, stats.tile_size), tiles_x = (stats.width + T - 1) / T;
  TileRect r;
  r.x0 = int(index % size_t(tiles_x)) * T, r.y0 = int(index / size_t(tiles_x)) * T;
  r.width = std::min(T, stats.width - r.x0), r.height = std::min(T, stats.height - r.y0);
  return r;
}

std::optional<std::string> black_image_warning(const Image& image) {
  // An all-black picture is never what was meant: say so (lights, camera, materials).
  for (const char* c : {"R", "G", "B"})
    for (float v : image.at(c).values)
      if (v != 0) return std::nullopt;
  return "the image is black: no light reaches what the camera sees (check the lights' "
         "positions and facing, the camera, and the materials' albedo)";
}

}  // namespace penumbra
