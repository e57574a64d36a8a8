// Brute-force direct lighting: the baseline every other estimator is measured against.
// Each light gets `samples` scrambled-Sobol' points (2-D on rects, 1-D on lines); the points a
// shading point sees (above its horizon, in front of the light) go into 16-wide shadow packets.

#include "../lights/light_sampling.h"
#include "direct_light_estimator.h"
#include "sampler.h"

namespace penumbra::integrator {
namespace {

class BruteForceEstimator final : public DirectLightEstimator {
 public:
  BruteForceEstimator(const Scene& scene, const backend::RayQueries& rays, int samples)
      : lights_(scene.lights), rays_(rays), samples_(samples) {}

  DirectLight estimate(const ShadingPoint& p, uint64_t seed,
                       backend::QueryCounters& counters) const override {
    DirectLight out;
    for (size_t l = 0; l < lights_.size(); ++l) {
      const Light& light = lights_[l];
      const Vec3 emission = lights::emission(light);
      const float weight = luminance(emission);
      const uint64_t light_seed = mix64(seed ^ (0x51ed27u + l));
      const auto* rect = std::get_if<RectLight>(&light);
      float sum_geometry = 0, sum_visible = 0;

      backend::ShadowPacket<16> packet;
      float lane_geometry[16];
      int lanes = 0;
      auto flush = [&]() {
        rays_.occluded(packet, counters);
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
          // Stop just short of the light: it is not geometry, but the surface it sits on may be.
          packet.set(lanes, p.shadow_origin, d / dist, dist * (1 - 1e-4f));
        }
        if (++lanes == 16) flush();
      }
      if (lanes) flush();
      const float inv_n = 1.0f / float(samples_);
      out.irradiance += emission * (sum_visible * inv_n);
      out.unoccluded += weight * sum_geometry * inv_n;
      out.visible += weight * sum_visible * inv_n;
    }
    return out;
  }

 private:
  const std::vector<Light>& lights_;
  const backend::RayQueries& rays_;
  int samples_;
};

}  // namespace

std::unique_ptr<DirectLightEstimator> make_brute_force_estimator(const Scene& scene,
                                                                 const backend::RayQueries& rays,
                                                                 int samples) {
  return std::make_unique<BruteForceEstimator>(scene, rays, samples);
}

}  // namespace penumbra::integrator
