#pragma once
// The base of estimators that solve each point's lights on their own, sharing nothing between
// neighbouring points: the Monte Carlo baselines (monte_carlo.cpp) and the exact one
// (exact.cpp). It walks a job's points and tasks, seeds each point by its pixel (so images do
// not depend on threads or tiles), and lights the sky by cosine-weighted directions.

#include <optional>

#include "../shading/glossy_lobe.h"
#include "light_estimator.h"
#include "sampler.h"
#include "sky.h"

namespace penumbra::integrator {

class PointwiseEstimator : public LightEstimator {
 public:
  void solve(const LightJob& job) const final {
    const PointGrid& grid = job.grid;
    for (int y = 0; y < grid.height; ++y)
      for (int x = 0; x < grid.width; ++x) {
        if (grid.cancelled()) return;
        const size_t i = size_t(y) * size_t(grid.width) + size_t(x);
        const uint64_t seed = seed_of(grid, x, y, job.seed);
        const ShadingPoint& p = grid.points[i];
        // The point's lobe, made once for all its lights.
        std::optional<shading::GlossyLobe> lobe;
        if (p.glossy() && job.offset[i] < job.offset[i + 1])
          lobe.emplace(p.normal, p.to_viewer, p.roughness, p.specular_f0);
        for (uint32_t k = job.offset[i]; k < job.offset[i + 1]; ++k)
          job.estimates[k] =
              estimate(p, lobe ? &*lobe : nullptr, seed, job.tasks[k], job.counters, job.tests[i]);
      }
  }

  void solve_sky(const PointGrid& grid, int i, uint64_t seed, const lights::Environment& sky,
                 EstimatorCounters& counters, DirectLight& out) const final {
    // Its unoccluded part, pi times the radiance, is exact: the sampled directions give the
    // visible share, as the ratio estimator's would.
    const uint64_t point_seed = seed_of(grid, i % grid.width, i / grid.width, seed);
    sampled_sky(grid.points[i], sky, sky_samples_, mix64(point_seed ^ 0x5c1e5c1eu), rays_,
                counters.queries, out);
  }

 protected:
  PointwiseEstimator(const backend::RayQueries& rays, int sky_samples)
      : rays_(rays), sky_samples_(sky_samples) {}
  /// One task of one point; `lobe` is its specular lobe (null where it has none), `seed` the
  /// point's, `tests` its visibility tests.
  virtual LightEstimate estimate(const ShadingPoint& p, const shading::GlossyLobe* lobe,
                                 uint64_t seed, const LightTask& task, EstimatorCounters& counters,
                                 uint32_t& tests) const = 0;

  const backend::RayQueries& rays_;

 private:
  static uint64_t seed_of(const PointGrid& grid, int x, int y, uint64_t seed) {
    return pixel_seed(seed, uint32_t(grid.x0 + x), uint32_t(grid.y0 + y), grid.seed_stream());
  }

  int sky_samples_;
};

}  // namespace penumbra::integrator
