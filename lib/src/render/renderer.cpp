// The render driver: resolves parameters, builds the backend, splits the image into tiles, runs
// them on TBB's threads, and traces camera rays and one level of mirror reflections. Shading of
// each hit is delegated to a DirectLightEstimator.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "../backend/ray_queries.h"
#include "../integrator/direct_light_estimator.h"
#include "../integrator/sampler.h"
#include "penumbra/error.h"
#include "penumbra/render.h"

namespace penumbra {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Resolved {
  IntegratorType integrator;
  int spp;
  uint64_t seed;
  int reflection_depth;
  Camera camera;
  int threads;
};

Resolved resolve(const Scene& scene, const RenderParams& p) {
  Resolved r;
  r.integrator = p.integrator.value_or(scene.integrator.type.value_or(IntegratorType::brute));
  r.spp = p.samples_per_pixel.value_or(scene.integrator.samples_per_pixel.value_or(100));
  r.seed = p.seed.value_or(scene.integrator.seed.value_or(0));
  r.reflection_depth = p.reflection_depth.value_or(scene.integrator.reflection_depth.value_or(1));
  r.camera = scene.camera;
  if (p.width) r.camera.width = *p.width;
  if (p.height) r.camera.height = *p.height;
  r.threads = p.threads > 0 ? p.threads : int(std::max(1u, std::thread::hardware_concurrency()));

  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw InputError(what);
  };
  const int max_res = RenderLimits::max_resolution;
  check(r.camera.width >= 1 && r.camera.width <= max_res && r.camera.height >= 1 &&
            r.camera.height <= max_res,
        "resolution " + std::to_string(r.camera.width) + "x" + std::to_string(r.camera.height) +
            " out of range (1.." + std::to_string(max_res) + " per side)");
  check(r.spp >= 1 && r.spp <= RenderLimits::max_samples_per_pixel,
        "samples per pixel " + std::to_string(r.spp) + " out of range (1.." +
            std::to_string(RenderLimits::max_samples_per_pixel) + ")");
  check(r.reflection_depth >= 0 && r.reflection_depth <= RenderLimits::max_reflection_depth,
        "reflection depth " + std::to_string(r.reflection_depth) + " out of range (0.." +
            std::to_string(RenderLimits::max_reflection_depth) + ")");
  check(p.tile_size >= 1 && p.tile_size <= 1024, "tile size out of range (1..1024)");
  check(p.threads >= 0 && p.threads <= 1024, "thread count out of range (0..1024)");
  check(!scene.lights.empty(), "the scene has no lights");
  return r;
}

// What one camera path gives a pixel.
struct PixelResult {
  Vec3 radiance;
  float alpha = 0;
  float visible_fraction = 1;
};

class PathTracer {
 public:
  PathTracer(const Scene& scene, const backend::RayQueries& rays,
             const integrator::DirectLightEstimator& estimator, int max_depth)
      : scene_(scene), rays_(rays), estimator_(estimator), max_depth_(max_depth) {}

  // Radiance along `ray`; depth 0 is the camera ray.
  PixelResult trace(const backend::Ray& ray, uint64_t pixel_seed, int depth,
                    backend::QueryCounters& counters, uint64_t& reflection_rays) const {
    PixelResult out;
    std::optional<backend::SurfaceHit> hit = rays_.intersect(ray, counters);
    if (!hit) {
      out.radiance = scene_.background;
      return out;
    }
    out.alpha = 1;
    integrator::ShadingPoint sp;
    sp.position = hit->position;
    // Two-sided surfaces: shade the side the ray sees.
    sp.geometric_normal = dot(hit->geometric_normal, ray.direction) > 0 ? -hit->geometric_normal
                                                                        : hit->geometric_normal;
    sp.normal = dot(hit->shading_normal, sp.geometric_normal) < 0 ? -hit->shading_normal
                                                                  : hit->shading_normal;
    sp.shadow_origin = sp.position + sp.geometric_normal * rays_.origin_offset(sp.position);

    const Material& mat = scene_.materials[hit->material];
    integrator::DirectLight direct =
        estimator_.estimate(sp, integrator::mix64(pixel_seed + uint64_t(depth)), counters);
    out.radiance = mat.albedo * direct.irradiance * float(1.0 / kPi);
    out.visible_fraction = direct.unoccluded > 0 ? direct.visible / direct.unoccluded : 1.0f;

    if (depth < max_depth_ && max_component(mat.mirror) > 0) {
      backend::Ray reflected;
      reflected.origin = sp.shadow_origin;
      reflected.direction =
          normalize(ray.direction - sp.normal * (2 * dot(ray.direction, sp.normal)));
      if (dot(reflected.direction, sp.geometric_normal) > 0) {
        ++reflection_rays;
        PixelResult r = trace(reflected, pixel_seed, depth + 1, counters, reflection_rays);
        out.radiance += mat.mirror * r.radiance;
      }
    }
    return out;
  }

 private:
  const Scene& scene_;
  const backend::RayQueries& rays_;
  const integrator::DirectLightEstimator& estimator_;
  int max_depth_;
};

}  // namespace

RenderResult render(const Scene& scene, const RenderParams& params) {
  const Resolved r = resolve(scene, params);
  RenderResult result;
  RenderStats& stats = result.stats;
  stats.integrator = integrator_name(r.integrator);
  stats.width = r.camera.width;
  stats.height = r.camera.height;
  stats.samples_per_pixel = r.spp;
  stats.seed = r.seed;
  stats.reflection_depth = r.reflection_depth;
  stats.threads = r.threads;
  stats.triangles = scene.triangle_count();

  tbb::task_arena arena(r.threads);
  std::unique_ptr<backend::RayQueries> rays;
  auto t0 = Clock::now();
  arena.execute([&] { rays = std::make_unique<backend::RayQueries>(scene); });
  stats.build_seconds = seconds_since(t0);

  std::unique_ptr<integrator::DirectLightEstimator> estimator =
      integrator::make_brute_force_estimator(scene, *rays, r.spp);
  PathTracer tracer(scene, *rays, *estimator, r.reflection_depth);

  const int W = r.camera.width, H = r.camera.height, T = params.tile_size;
  Image& img = result.image;
  img = Image(W, H);
  float* R = img.add_channel("R").values.data();
  float* G = img.add_channel("G").values.data();
  float* B = img.add_channel("B").values.data();
  float* A = img.add_channel("A").values.data();
  float* tests = img.add_channel("visibility.tests").values.data();
  float* fraction = img.add_channel("visibility.fraction", 1.0f).values.data();

  const int tiles_x = (W + T - 1) / T, tiles_y = (H + T - 1) / T;
  const size_t tile_count = size_t(tiles_x) * size_t(tiles_y);
  std::atomic<size_t> tiles_done{0};
  std::atomic<bool> cancelled{false};
  std::mutex totals_mutex;
  backend::QueryCounters totals;
  uint64_t reflection_total = 0;

  t0 = Clock::now();
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, tile_count, 1), [&](const tbb::blocked_range<size_t>& range) {
          backend::enable_fast_float_mode();
          backend::QueryCounters counters;
          uint64_t reflections = 0;
          for (size_t tile = range.begin(); tile != range.end(); ++tile) {
            if (cancelled.load(std::memory_order_relaxed) ||
                (params.cancel && params.cancel->load(std::memory_order_relaxed))) {
              cancelled = true;
              break;
            }
            const int x0 = int(tile % size_t(tiles_x)) * T, y0 = int(tile / size_t(tiles_x)) * T;
            for (int y = y0; y < std::min(y0 + T, H); ++y)
              for (int x = x0; x < std::min(x0 + T, W); ++x) {
                const size_t i = size_t(y) * size_t(W) + size_t(x);
                const uint64_t before = counters.visibility_tests;
                backend::Ray ray{r.camera.position, r.camera.ray_direction(x + 0.5f, y + 0.5f), 0,
                                 INFINITY};
                PixelResult px =
                    tracer.trace(ray, integrator::pixel_seed(r.seed, uint32_t(x), uint32_t(y), 0),
                                 0, counters, reflections);
                R[i] = px.radiance.x, G[i] = px.radiance.y, B[i] = px.radiance.z, A[i] = px.alpha;
                tests[i] = float(counters.visibility_tests - before);
                fraction[i] = px.visible_fraction;
              }
            size_t done = ++tiles_done;
            if (params.progress) params.progress(done, tile_count);
          }
          std::lock_guard<std::mutex> lock(totals_mutex);
          totals.visibility_tests += counters.visibility_tests;
          totals.closest_hit_queries += counters.closest_hit_queries;
          reflection_total += reflections;
        });
  });
  stats.render_seconds = seconds_since(t0);
  if (cancelled) throw CancelledError();

  stats.visibility_tests = totals.visibility_tests;
  stats.reflection_rays = reflection_total;
  stats.camera_rays = totals.closest_hit_queries - reflection_total;
  return result;
}

}  // namespace penumbra
