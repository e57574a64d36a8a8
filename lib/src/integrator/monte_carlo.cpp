// The Monte Carlo baselines: brute force and the ratio estimator (Heitz, Hill & McGuire 2018).
// Each light gets `samples` scrambled-Sobol' points (2-D on rects, 1-D on lines); the points a
// shading point sees (above its horizon, in front of the light) go into 16-wide shadow packets,
// one point x 16 light samples each.

#include "../lights/light_sampling.h"
#include "direct_light_estimator.h"
#include "penumbra/irradiance.h"
#include "sampler.h"

namespace penumbra::integrator {
namespace {

class MonteCarloEstimator final : public DirectLightEstimator {
 public:
  MonteCarloEstimator(const Scene& scene, const backend::RayQueries& rays, int samples, bool ratio)
      : lights_(scene.lights), rays_(rays), samples_(samples), ratio_(ratio) {}

  void estimate(const PointGrid& grid, uint64_t seed, EstimatorCounters& counters,
                DirectLight* out) const override {
    for (int y = 0; y < grid.height; ++y)
      for (int x = 0; x < grid.width; ++x) {
        const ShadingPoint& p = grid.points[y * grid.width + x];
        if (!p.valid) continue;
        const uint64_t before = counters.queries.visibility_tests;
        out[y * grid.width + x] = estimate_point(
            p,
            pixel_seed(seed, uint32_t(grid.x0 + x), uint32_t(grid.y0 + y), uint32_t(grid.bounce)),
            counters);
        out[y * grid.width + x].visibility_tests =
            uint32_t(counters.queries.visibility_tests - before);
      }
  }

 private:
  DirectLight estimate_point(const ShadingPoint& p, uint64_t seed,
                             EstimatorCounters& counters) const {
    DirectLight out;
    for (size_t l = 0; l < lights_.size(); ++l) {
      const Light& light = lights_[l];
      const Vec3 emission = lights::emission(light);
      const float weight = luminance(emission);
      const uint64_t light_seed = mix64(seed ^ (0x51ed27u + l));
      const auto* rect = std::get_if<RectLight>(&light);
      double sum_geometry = 0, sum_visible = 0;

      backend::ShadowPacket<16> packet;
      float lane_geometry[16];
      int lanes = 0;
      auto flush = [&]() {
        rays_.occluded(packet, counters.queries);
        for (int i = 0; i < lanes; ++i)
          if (packet.valid[i] && !packet.occluded[i]) sum_visible += lane_geometry[i];
        lanes = 0;
      };
      for (int s = 0; s < samples_; ++s) {
        lights::LightSample ls;
        if (rect) {
          Sample2 u = sobol2(uint32_t(s), light_seed);
          ls = lights::sample_rect(*rect, p.position, p.normal, u.u, u.v);
        } else {
          ls = lights::sample_linear(std::get<LinearLight>(light), p.position, p.normal,
                                     sobol1(uint32_t(s), light_seed));
        }
        if (lanes == 0) packet.clear();
        lane_geometry[lanes] = ls.geometry;
        sum_geometry += ls.geometry;
        if (ls.geometry > 0) {
          Vec3 d = ls.point - p.shadow_origin;
          float dist = length(d);
          // Stop just short of the light: it is not geometry, but a surface it lies on may be.
          packet.set(lanes, p.shadow_origin, d / dist, dist * (1 - 1e-4f));
        }
        if (++lanes == 16) flush();
      }
      if (lanes) flush();

      double visible_fraction_of_estimate;
      Vec3 irradiance;
      if (ratio_) {
        // Analytic unoccluded irradiance times the weighted visible fraction: noise only where
        // the point is partly shadowed.
        Vec3 exact = unoccluded_irradiance(light, p.position, p.normal);
        double f = sum_geometry > 0 ? sum_visible / sum_geometry : 1.0;
        irradiance = exact * float(f);
        out.unoccluded += luminance(exact);
        visible_fraction_of_estimate = f;
        out.visible += float(luminance(exact) * visible_fraction_of_estimate);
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
