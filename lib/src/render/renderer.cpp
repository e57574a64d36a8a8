// The render driver: resolves parameters, builds the backend, splits the image into tiles and
// runs them on TBB's threads. A tile traces its camera rays, hands the grid of hits to the
// estimator, then traces mirror reflections and shades their hits the same way, one bounce at a
// time. Tiles are aligned to a multiple of 8 pixels, so that estimators that work on pixel blocks
// see the same blocks whatever the tile size and thread count.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <x86intrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>

#include "../backend/ray_queries.h"
#include "../integrator/direct_light_estimator.h"
#include "../integrator/sampler.h"
#include "penumbra/error.h"
#include "penumbra/input_file.h"
#include "penumbra/render.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"

namespace penumbra {
namespace {

struct Resolved {
  const integrator::Integrator* integrator;
  uint64_t seed;
  int reflection_depth;
  IntegratorSettings settings;  // the command line's over the scene's
  Camera camera;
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
  r.camera = scene.camera;
  // One side given: the other keeps the camera's aspect ratio (as pbrt and Cycles scale).
  const double aspect = double(scene.camera.width) / double(std::max(1, scene.camera.height));
  if (p.width) r.camera.width = *p.width;
  if (p.height) r.camera.height = *p.height;
  if (p.width && !p.height) r.camera.height = std::max(1, int(std::lround(*p.width / aspect)));
  if (p.height && !p.width) r.camera.width = std::max(1, int(std::lround(*p.height * aspect)));
  r.threads = p.threads > 0 ? p.threads : int(std::max(1u, std::thread::hardware_concurrency()));

  const RenderLimits& limits = p.limits;
  const int max_res = limits.max_resolution;
  check(r.camera.width >= 1 && r.camera.width <= max_res && r.camera.height >= 1 &&
            r.camera.height <= max_res,
        "resolution " + std::to_string(r.camera.width) + "x" + std::to_string(r.camera.height) +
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
        150.0 * double(triangles) + 2.0 * 7 * 4 * double(r.camera.width) * double(r.camera.height);
    require_memory(need, limits.max_memory_fraction, "",
                   "the render (" + std::to_string(triangles) + " triangles, " +
                       std::to_string(r.camera.width) + "x" + std::to_string(r.camera.height) +
                       " pixels)");
  }
  check(p.tile_size >= 1 && p.tile_size <= 1024, "tile size out of range (1..1024)");
  check(p.threads >= 0 && p.threads <= RenderParams::kMaxThreads,
        "thread count out of range (0.." + std::to_string(RenderParams::kMaxThreads) + ")");
  check(!scene.lights.empty(), "the scene has no lights");
  return r;
}

// TSC cycles per second, measured once, to report cycle counts as seconds.
double tsc_per_second() {
  static const double rate = [] {
    Stopwatch clock;
    uint64_t c0 = __rdtsc();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return double(__rdtsc() - c0) / clock.seconds();
  }();
  return rate;
}

// Shades one tile: camera rays, then each bounce's hits through the estimator.
class TileRenderer {
 public:
  TileRenderer(const Scene& scene, const backend::RayQueries& rays,
               const integrator::DirectLightEstimator& estimator, const Resolved& r,
               const std::atomic<bool>* cancel)
      : scene_(scene), rays_(rays), estimator_(estimator), r_(r), cancel_(cancel) {}

  struct Output {
    float *R, *G, *B, *A, *tests, *fraction, *noise;
  };

  void render(int x0, int y0, int w, int h, const Output& out,
              integrator::EstimatorCounters& counters, uint64_t& reflection_rays) const {
    const size_t n = size_t(w) * size_t(h);
    std::vector<integrator::ShadingPoint> points(n);
    std::vector<integrator::DirectLight> light(n);
    std::vector<Vec3> radiance(n), throughput(n, Vec3{1, 1, 1}), direction(n);
    std::vector<uint32_t> material(n), tests(n, 0);
    std::vector<float> alpha(n, 0), fraction(n, 1), noise(n, 0);

    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        direction[i] = r_.camera.ray_direction(float(x0 + x) + 0.5f, float(y0 + y) + 0.5f);
        if (trace(backend::Ray{r_.camera.position, direction[i], 0, INFINITY}, points[i],
                  material[i], counters))
          alpha[i] = 1;
        else
          radiance[i] = scene_.background;
      }

    for (int bounce = 0;; ++bounce) {
      integrator::PointGrid grid{x0, y0, w, h, bounce, points.data(), cancel_};
      std::fill(light.begin(), light.end(), integrator::DirectLight{});
      estimator_.estimate(grid, r_.seed, counters, light.data());
      bool any_reflection = false;
      for (size_t i = 0; i < n; ++i) {
        if (!points[i].valid) continue;
        const Material& mat = scene_.materials[material[i]];
        radiance[i] += throughput[i] * mat.albedo * light[i].irradiance * float(1.0 / kPi);
        tests[i] += light[i].visibility_tests;
        if (bounce == 0) {
          fraction[i] = light[i].unoccluded > 0 ? light[i].visible / light[i].unoccluded : 1.0f;
          noise[i] = light[i].noise;
        }
        any_reflection |= bounce < r_.reflection_depth && max_component(mat.mirror) > 0;
      }
      if (!any_reflection) break;

      for (size_t i = 0; i < n; ++i) {
        integrator::ShadingPoint& p = points[i];
        if (!p.valid) continue;
        const Material& mat = scene_.materials[material[i]];
        p.valid = false;
        if (bounce >= r_.reflection_depth || max_component(mat.mirror) <= 0) continue;
        Vec3 d = direction[i];
        Vec3 reflected = normalize(d - p.normal * (2 * dot(d, p.normal)));
        if (dot(reflected, p.geometric_normal) <= 0) continue;  // shading normal bent too far
        ++reflection_rays;
        throughput[i] = throughput[i] * mat.mirror;
        direction[i] = reflected;
        if (!trace(backend::Ray{p.shadow_origin, reflected, 0, INFINITY}, p, material[i], counters))
          radiance[i] += throughput[i] * scene_.background;
      }
    }

    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        const size_t o = size_t(y0 + y) * size_t(r_.camera.width) + size_t(x0 + x);
        out.R[o] = radiance[i].x, out.G[o] = radiance[i].y, out.B[o] = radiance[i].z;
        out.A[o] = alpha[i];
        out.tests[o] = float(tests[i]);
        out.fraction[o] = fraction[i];
        out.noise[o] = noise[i];
      }
  }

 private:
  // Closest hit along `ray`; fills the shading point (normals facing the ray) on a hit.
  bool trace(const backend::Ray& ray, integrator::ShadingPoint& sp, uint32_t& material,
             integrator::EstimatorCounters& counters) const {
    std::optional<backend::SurfaceHit> hit = rays_.intersect(ray, counters.queries);
    sp.valid = bool(hit);
    if (!hit) return false;
    sp.position = hit->position;
    // Two-sided surfaces: shade the side the ray sees.
    sp.geometric_normal = dot(hit->geometric_normal, ray.direction) > 0 ? -hit->geometric_normal
                                                                        : hit->geometric_normal;
    sp.normal = dot(hit->shading_normal, sp.geometric_normal) < 0 ? -hit->shading_normal
                                                                  : hit->shading_normal;
    sp.shadow_origin = sp.position + sp.geometric_normal * rays_.origin_offset(sp.position);
    sp.mesh = hit->mesh;
    material = hit->material;
    return true;
  }

  const Scene& scene_;
  const backend::RayQueries& rays_;
  const integrator::DirectLightEstimator& estimator_;
  const Resolved& r_;
  const std::atomic<bool>* cancel_;
};

// Area lights that face away from every corner of the scene's bounds light nothing the camera
// can see: almost always edges given in the wrong order. Said, not silently rendered black.
void warn_lights_facing_away(const Scene& scene, std::vector<std::string>& warnings) {
  const Bounds3 b = scene.bounds();
  if (b.empty()) return;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    std::optional<std::pair<Vec3, Vec3>> plane;  // a point of the light and its front normal
    if (const auto* r = std::get_if<RectLight>(&scene.lights[l]))
      plane = {{r->corner, r->normal()}};
    if (const auto* p = std::get_if<PolygonLight>(&scene.lights[l]))
      plane = {{p->centroid(), p->normal()}};
    if (!plane) continue;  // lines shine all around
    bool any_in_front = false;
    for (int c = 0; c < 8 && !any_in_front; ++c) {
      const Vec3 corner{c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z};
      any_in_front = dot(plane->second, corner - plane->first) > 0;
    }
    if (!any_in_front)
      warnings.push_back(std::string(light_type_name(scene.lights[l])) + " light " +
                         std::to_string(l + 1) +
                         " faces away from the whole scene, so it lights nothing (are its "
                         "edges or vertices in the opposite order?)");
  }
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

RenderResult render(const Scene& scene, const RenderParams& params) {
  const Resolved r = resolve(scene, params);
  RenderResult result;
  RenderStats& stats = result.stats;
  stats.integrator = r.integrator->name;
  stats.width = r.camera.width;
  stats.height = r.camera.height;
  stats.seed = r.seed;
  stats.reflection_depth = r.reflection_depth;
  stats.threads = r.threads;
  stats.triangles = scene.triangle_count();
  stats.warnings = r.warnings;
  warn_lights_facing_away(scene, stats.warnings);

  tbb::task_arena arena(r.threads);
  std::unique_ptr<backend::RayQueries> rays;
  Stopwatch build;
  const BvhQuality quality =
      params.bvh_quality != BvhQuality::automatic
          ? params.bvh_quality
          : choose_bvh_quality(stats.triangles, uint64_t(stats.width) * uint64_t(stats.height),
                               scene.lights.size());
  stats.bvh_quality = bvh_quality_name(quality);
  arena.execute([&] { rays = std::make_unique<backend::RayQueries>(scene, quality); });
  // The estimator's own structures (the adaptive one's occluder tree) count as build time.
  const std::unique_ptr<integrator::DirectLightEstimator> estimator =
      r.integrator->make({scene, *rays, params.limits}, r.settings.parameters);
  stats.build_seconds = build.seconds();
  stats.parameters = estimator->parameters();
  const std::vector<std::string> counter_names = estimator->counter_names();
  // Tiles are a multiple of 8 pixels and of the estimator's blocks.
  const int align = estimator->tile_alignment();
  const int tile = ((params.tile_size + 7) / 8 * 8 + align - 1) / align * align;
  TileRenderer tiles(scene, *rays, *estimator, r, params.cancel);

  const int W = r.camera.width, H = r.camera.height, T = tile;
  Image& img = result.image;
  img = Image(W, H);
  TileRenderer::Output out{img.add_channel("R").values.data(),
                           img.add_channel("G").values.data(),
                           img.add_channel("B").values.data(),
                           img.add_channel("A").values.data(),
                           img.add_channel("visibility.tests").values.data(),
                           img.add_channel("visibility.fraction", 1.0f).values.data(),
                           img.add_channel("visibility.noise").values.data()};

  const int tiles_x = (W + T - 1) / T, tiles_y = (H + T - 1) / T;
  const size_t tile_count = size_t(tiles_x) * size_t(tiles_y);
  std::atomic<size_t> tiles_done{0};
  std::atomic<bool> cancelled{false};
  std::mutex totals_mutex;
  integrator::EstimatorCounters totals;
  uint64_t reflection_total = 0;
  double busy_seconds = 0;

  Stopwatch rendering;
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, tile_count, 1), [&](const tbb::blocked_range<size_t>& range) {
          backend::enable_fast_float_mode();
          Stopwatch busy;
          integrator::EstimatorCounters counters;
          uint64_t reflections = 0;
          for (size_t tile = range.begin(); tile != range.end(); ++tile) {
            if (cancelled.load(std::memory_order_relaxed) ||
                (params.cancel && params.cancel->load(std::memory_order_relaxed))) {
              cancelled = true;
              break;
            }
            const int x0 = int(tile % size_t(tiles_x)) * T, y0 = int(tile / size_t(tiles_x)) * T;
            tiles.render(x0, y0, std::min(T, W - x0), std::min(T, H - y0), out, counters,
                         reflections);
            size_t done = ++tiles_done;
            if (params.progress) params.progress(done, tile_count);
          }
          std::lock_guard<std::mutex> lock(totals_mutex);
          totals.queries.add(counters.queries);
          for (int c = 0; c < integrator::EstimatorCounters::kMaxNamed; ++c)
            totals.named[c] += counters.named[c];
          reflection_total += reflections;
          busy_seconds += busy.seconds();
        });
  });
  stats.render_seconds = rendering.seconds();
  // A cancel during the last tiles left them unfinished: the image is not returned.
  if (cancelled || (params.cancel && params.cancel->load())) throw CancelledError();

  stats.visibility_tests = totals.queries.visibility_tests;
  stats.reflection_rays = reflection_total;
  stats.camera_rays = totals.queries.closest_hit_queries - reflection_total;
  for (size_t c = 0; c < counter_names.size(); ++c)
    stats.counters.emplace_back(counter_names[c], totals.named[c]);
  stats.shadow_thread_seconds = double(totals.queries.occlusion_cycles) / tsc_per_second();
  stats.trace_thread_seconds =
      stats.shadow_thread_seconds + double(totals.queries.intersect_cycles) / tsc_per_second();
  for (int w = 0; w < 4; ++w)
    if (totals.queries.queries_by_width[w])
      stats.query_widths.push_back({backend::QueryCounters::kWidths[w],
                                    totals.queries.queries_by_width[w],
                                    totals.queries.active_by_width[w]});
  stats.estimate_thread_seconds = std::max(0.0, busy_seconds - stats.trace_thread_seconds);
  // An all-black picture is never what was meant: say so (lights, camera, materials).
  bool black = true;
  for (const char* c : {"R", "G", "B"})
    for (float v : img.at(c).values) black = black && v == 0;
  if (black)
    stats.warnings.push_back(
        "the image is black: no light reaches what the camera sees (check the lights' "
        "positions and facing, the camera, and the materials' albedo)");
  return result;
}

}  // namespace penumbra
