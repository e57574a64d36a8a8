// The adaptive estimator's light job and its sky (adaptive_estimator.h has the method): the
// tasks a job asks for opened, the shafts' proofs first, then block by block; the sky's patches
// scaled by its share of what reaches the point.

#include "adaptive_estimator.h"

#include "light_set_estimator.h"
#include "penumbra/stopwatch.h"

namespace penumbra::integrator::adaptive {

AdaptiveEstimator::AdaptiveEstimator(const Scene& scene, const LightModels& lights,
                                     const backend::RayQueries& rays, const AdaptiveParams& p,
                                     EstimatorCache* cache)
    : rays_(rays), params_(p), lights_(lights) {
  // Minor lights: four initial patches, two splits, no thin-occluder guard. One patch and one
  // split left a minor light's penumbra (up to tail_share of a point's light) in blotches that
  // HDR-FLIP weighed at 2.2-3.7x brute-100's on every many-light scene (grid-4, grid-16, the
  // corridor, the office); four and two bring them to 0.65-1.8x for 1.0-1.3x the time
  // (docs/BENCHMARKS_HISTORY.md, "Minor lights").
  coarse_ = params_;
  coarse_.initial_patches = kMinorInitialPatches;
  coarse_.illumination_threshold = 0;
  coarse_.max_depth = kMinorMaxDepth;
  coarse_.noise_extra_depth = 0;
  coarse_.complex_samples = 0;
  coarse_.split_tolerance = 0;
  const bool exact = params_.complex_samples > 0 && params_.complex_exact > 0 && params_.exact_tree;
  if (params_.shaft_culling == ShaftCulling::on || exact) {
    auto build = [&] { return std::make_unique<backend::OccluderTree>(scene); };
    std::shared_ptr<const backend::OccluderTree> tree =
        cache ? cache->get<backend::OccluderTree>("occluder tree", build)
              : std::shared_ptr<const backend::OccluderTree>(build());
    if (params_.shaft_culling == ShaftCulling::on) occluders_ = tree;
    if (exact) exact_occluders_ = tree;
    for (const auto& light : lights_) hulls_.push_back(light->hull());
  }
}

void AdaptiveEstimator::solve(const LightJob& job) const {
  const PointGrid& grid = job.grid;
  Workspace ws(grid, job.first, job.end - job.first, job.seed, job.counters);
  open_tasks(ws, job);
  // Only the pixels' centres: reflected points scatter, so their shafts are wide and rarely
  // empty, and an anti-aliased pixel's other surfaces are few to a region, along edges
  // (measured on the default scene: 0.013 thread-seconds for 0.03 tests a pixel).
  if (shafts() && grid.bounce == 0 && grid.layer == 0) {
    const Stopwatch clock;
    prove_lit_regions(ws);
    job.counters.named[kShaftNanoseconds] += uint64_t(clock.seconds() * 1e9);
  }
  const int B = params_.block_size > 0 ? params_.block_size : 4;
  for (int by = 0; by < grid.height; by += B)
    for (int bx = 0; bx < grid.width; bx += B) {
      if (grid.cancelled()) return;
      solve_block(ws, bx, by, std::min(B, grid.width - bx), std::min(B, grid.height - by));
    }
  const int points = grid.width * grid.height;
  for (int i = 0; i < points; ++i) {
    for (uint32_t k = job.offset[i]; k < job.offset[i + 1]; ++k) {
      const size_t l = job.tasks[k].light;
      const LightResult& r = ws.result(i, l);
      LightEstimate& e = job.estimates[k];
      if (job.tasks[k].representative) {
        e.seen = r.total > 0 ? float(std::clamp(r.visible / r.total, 0.0, 1.0)) : 1;
        continue;
      }
      const Vec3 scale = lights_[l]->irradiance_scale();
      e.irradiance = scale * float(r.visible);
      e.unoccluded = luminance(scale) * float(r.total);
      e.visible = luminance(scale) * float(r.visible);
      e.noise = r.noise;
      if (const shading::GlossyLobe* lobe = ws.lobe(i)) {
        // Found with the visible part (packets, exact solves, the fallback), or the light's
        // whole share times the visible fraction; none for a point in its umbra.
        double share = r.lobe_visible;
        if (share < 0) {
          const double f = fraction(r);
          share = f > 0 ? lights_[l]->lobe_share(*lobe, ws.point(i).position, {}) * f : 0.0;
        }
        e.specular = lights_[l]->emission() * lobe->weight() * float(share);
      }
    }
    job.tests[i] += ws.tests[size_t(i)];
  }
}

// The sky, after the lights: where they outshine it, its error weighs less in the pixel, so
// the point gets fewer patches (sky_scaling): rings and sectors by the square root of the
// sky's share of what reaches the point. A ratio of two estimates, so it does not depend on
// absolute intensity.
void AdaptiveEstimator::solve_sky(const PointGrid& grid, int i, uint64_t seed,
                                  const lights::Environment& sky, EstimatorCounters& counters,
                                  DirectLight& out) const {
  const uint64_t point_seed =
      pixel_seed(seed, uint32_t(grid.x0 + i % grid.width), uint32_t(grid.y0 + i / grid.width),
                 uint32_t(grid.seed_stream() * 64)) ^
      0x5c1e5c1eu;
  const ShadingPoint& p = grid.points[i];
  double share = 1;
  if (params_.sky_scaling) {
    const double open = luminance(sky.irradiance(p.normal));
    share = open / (open + std::max(0.0f, out.visible));
  }
  if (params_.sky_sampled(sky.uniform())) {
    // Samples in proportion to the sky's share: the variance it adds, weighed.
    const int n = std::max(16, int(std::lround(params_.sky_samples * share)));
    sampled_sky(p, sky, n, point_seed, rays_, counters.queries, out);
    return;
  }
  const SkyPatches full = params_.sky();
  SkyPatches patches = full;
  if (params_.sky_scaling) {
    const double scale = std::sqrt(share);
    patches.rings = std::max(2, int(std::lround(full.rings * scale)));
    patches.sectors = std::max(4, int(std::lround(full.sectors * scale)));
  }
  adaptive_sky(p, sky, patches, point_seed, rays_, counters.queries, out);
}

// Shaft culling's regions are 32x32 in image coordinates: tiles hold them whole.
int AdaptiveEstimator::tile_alignment() const {
  return std::max({4, params_.block_size, shafts() ? kShaftRegion : 0});
}

std::vector<std::string> AdaptiveEstimator::counter_names() const {
  return {std::begin(kCounterNames), std::end(kCounterNames)};
}

std::vector<ParameterSetting> AdaptiveEstimator::parameters() const {
  return adaptive_parameters().values(params_);
}

// Opens the job's tasks for solving; the factors the selection computed are taken as they
// are.
void AdaptiveEstimator::open_tasks(Workspace& ws, const LightJob& job) {
  const int points = ws.grid.width * ws.grid.height;
  ws.lobes.clear();
  for (int i = 0; i < points; ++i) {
    const ShadingPoint& p = ws.point(i);
    if (!p.valid || !p.glossy() || job.offset[i] == job.offset[i + 1]) continue;
    if (ws.lobes.empty()) ws.lobes.resize(size_t(points));
    ws.lobes[size_t(i)].emplace(p.normal, p.to_viewer, p.roughness, p.specular_f0);
  }
  for (int i = 0; i < points; ++i)
    for (uint32_t k = job.offset[i]; k < job.offset[i + 1]; ++k) {
      const LightTask& task = job.tasks[k];
      LightResult& r = ws.result(i, task.light);
      // Minor lights and representatives at the coarsest setting: solving representatives in
      // full measured no better, the representative's view standing for the cluster's is the
      // larger error.
      r.coarse = task.coarse;
      // A representative below the horizon stays solved: its cluster counts as seen.
      r.solved = task.representative && !(task.factor > 0);
      r.preset = task.has_factor;
      if (task.has_factor) r.total = std::max(0.0, task.factor);
    }
}

}  // namespace penumbra::integrator::adaptive

namespace penumbra::integrator {

const Integrator& adaptive_integrator() {
  static const Integrator i = {
      "adaptive",
      "adaptive patch subdivision: a few shadow rays per patch, analytic patch illumination",
      adaptive_parameters().info(),
      [](const EstimatorContext& c, const GivenParameters& given) {
        AdaptiveParams p = adaptive_parameters().read(given);
        // Decided once per render from the scene and the image, never per tile or rank.
        if (p.shaft_effort == 0) p.shaft_effort = AdaptiveParams::shaft_effort_for(c.budget);
        const bool tree_pays =
            AdaptiveParams::shafts_pay(c.scene.triangle_count(), c.pixels, c.scene.lights.size());
        if (p.shaft_culling == ShaftCulling::automatic)
          p.shaft_culling = tree_pays ? ShaftCulling::on : ShaftCulling::off;
        p.exact_tree = tree_pays || p.shaft_culling == ShaftCulling::on;
        if (p.exact_first == ExactFirst::automatic)
          p.exact_first = c.scene.triangle_count() <= uint64_t(p.complex_exact) &&
                                  !given.count("split_tolerance")
                              ? ExactFirst::on
                              : ExactFirst::off;
        return make_light_set_estimator(c, p, [&](const LightModels& models) {
          return std::make_unique<adaptive::AdaptiveEstimator>(c.scene, models, c.rays, p, c.cache);
        });
      },
      // Tolerance mode's share of the light; the default's (max_depth 4 below 9 patches) is
      // 1/144. Bench fits (docs/BENCHMARKS_HISTORY.md): error about the tolerance, falling as its
      // 3/4 power; tests as its -0.35 power.
      {"split_tolerance",
       AdaptiveParams::kFinestTolerance,
       1,
       0.75,
       -0.35,
       1.0 / 144,
       [](double e) { return e; },
       false,
       // Not a dyadic share: no corner of the shifted lattice is one of the trials' at any
       // depth (a half patch is a corner one bisection down).
       {{"lattice_offset", 0.3819660113}}}};
  return i;
}

}  // namespace penumbra::integrator
