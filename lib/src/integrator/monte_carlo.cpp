// The Monte Carlo baselines: brute force and the ratio estimator (Heitz, Hill & McGuire 2018).
// Each light gets `samples` scrambled-Sobol' points (2-D on areas, 1-D on lines); the points a
// shading point sees (above its horizon, in front of the light) go through the same RayBatch as
// the adaptive estimator's rays, one point x up to 16 light samples per packet.

#include "../lights/light_sampling.h"
#include "direct_light_estimator.h"
#include "penumbra/irradiance.h"
#include "ray_batch.h"
#include "sampler.h"

namespace penumbra::integrator {
namespace {

class MonteCarloEstimator final : public DirectLightEstimator {
 public:
  MonteCarloEstimator(const Scene& scene, const backend::RayQueries& rays, int samples, bool ratio)
      : lights_(scene.lights), rays_(rays), samples_(samples), ratio_(ratio) {
    for (const Light& l : lights_) samplers_.emplace_back(l);
  }

  void estimate(const PointGrid& grid, uint64_t seed, EstimatorCounters& counters,
                DirectLight* out) const override {
    for (int y = 0; y < grid.height; ++y)
      for (int x = 0; x < grid.width; ++x) {
        const ShadingPoint& p = grid.points[y * grid.width + x];
        if (!p.valid) continue;
        out[y * grid.width + x] = estimate_point(
            p,
            pixel_seed(seed, uint32_t(grid.x0 + x), uint32_t(grid.y0 + y), uint32_t(grid.bounce)),
            counters);
      }
  }

 private:
  DirectLight estimate_point(const ShadingPoint& p, uint64_t seed,
                             EstimatorCounters& counters) const {
    DirectLight out;
    for (size_t l = 0; l < lights_.size(); ++l) {
      const Light& light = lights_[l];
      const lights::LightSampler& sampler = samplers_[l];
      const Vec3 emission = sampler.emission();
      const float weight = luminance(emission);
      const uint64_t light_seed = mix64(seed ^ (0x51ed27u + l));
      double sum_geometry = 0, sum_visible = 0;

      // Chunks of 16 samples: each sample's ray sets its bit of the chunk's mask when unblocked.
      RayBatch batch(rays_, counters.queries);
      float chunk_geometry[16];
      for (int chunk = 0; chunk < samples_; chunk += 16) {
        const int count = std::min(16, samples_ - chunk);
        LaneMask visible = 0;
        for (int i = 0; i < count; ++i) {
          const uint32_t s = uint32_t(chunk + i);
          const Sample2 u =
              sampler.two_dimensional() ? sobol2(s, light_seed) : Sample2{sobol1(s, light_seed), 0};
          const lights::LightSample ls = sampler.sample(p.position, p.normal, u.u, u.v);
          chunk_geometry[i] = ls.geometry;
          sum_geometry += ls.geometry;
          if (ls.geometry > 0)
            batch.add(p.shadow_origin, ls.point, &visible, LaneMask(1u << i),
                      &out.visibility_tests);
        }
        batch.flush();
        for (LaneMask m = visible; m; m &= LaneMask(m - 1))
          sum_visible += chunk_geometry[__builtin_ctz(m)];
      }

      Vec3 irradiance;
      if (ratio_) {
        // Analytic unoccluded irradiance times the weighted visible fraction: noise only where
        // the point is partly shadowed.
        const Vec3 exact = unoccluded_irradiance(light, p.position, p.normal);
        const double f = sum_geometry > 0 ? sum_visible / sum_geometry : 1.0;
        irradiance = exact * float(f);
        out.unoccluded += luminance(exact);
        out.visible += float(luminance(exact) * f);
      } else {
        const double inv_n = 1.0 / samples_;
        irradiance = emission * float(sum_visible * inv_n);
        out.unoccluded += float(weight * sum_geometry * inv_n);
        out.visible += float(weight * sum_visible * inv_n);
      }
      out.irradiance += irradiance;
    }
    return out;
  }

  const std::vector<Light>& lights_;
  std::vector<lights::LightSampler> samplers_;
  const backend::RayQueries& rays_;
  int samples_;
  bool ratio_;
};

}  // namespace

std::unique_ptr<DirectLightEstimator> make_monte_carlo_estimator(const Scene& scene,
                                                                 const backend::RayQueries& rays,
                                                                 int samples, bool ratio) {
  return std::make_unique<MonteCarloEstimator>(scene, rays, samples, ratio);
}

}  // namespace penumbra::integrator
