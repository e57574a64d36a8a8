#pragma once
// Monte Carlo visibility of one light from one point: `samples` scrambled-Sobol' points on the
// light (2-D on areas, 1-D on lines), their rays traced 16 at a time through a RayBatch. The
// brute-force and ratio estimators are built on it, and so is the adaptive estimator's fallback
// for occluders its patch corners can miss.

#include "../lights/light_model.h"
#include "../shading/glossy_lobe.h"
#include "direct_light_estimator.h"
#include "ray_batch.h"
#include "sampler.h"

namespace penumbra::integrator {

/// Sums over the samples of the geometric factor g, and of g for the visible ones: emission *
/// geometry / N estimates the unoccluded irradiance, visible / geometry the visible fraction.
struct SampledVisibility {
  double geometry = 0;
  double visible = 0;
  /// The ratio estimate of the visible fraction (1 when no sample had any weight).
  double fraction() const { return geometry > 0 ? visible / geometry : 1.0; }
  /// With a glossy lobe: the sum of g * brdf over the visible samples (emission * specular / N
  /// estimates the reflected radiance), and of g * luminance(brdf) over all and the visible
  /// ones (their ratio is the lobe-weighted visible fraction, Heitz et al. 2018).
  Vec3 specular;
  double lobe_all = 0, lobe_visible = 0;
  double lobe_fraction() const { return lobe_all > 0 ? lobe_visible / lobe_all : 1.0; }
};

/// The power heuristic's weight (Veach) of a sample drawn by a strategy of density `pdf`
/// (times its sample count) beside another of density `other`.
inline double power_heuristic(double pdf, double other) {
  return pdf * pdf / (pdf * pdf + other * other);
}

/// Samples `light` from `p`; `seed` selects the scramble (the caller makes it depend
/// only on the pixel, bounce and light, so images do not depend on threads). Adds the rays
/// traced to *tests.
inline SampledVisibility sample_visibility(const lights::LightModel& light, const ShadingPoint& p,
                                           uint64_t seed, int samples,
                                           const backend::RayQueries& rays,
                                           backend::QueryCounters& counters, uint32_t* tests,
                                           const shading::GlossyLobe* lobe = nullptr,
                                           int bsdf_samples = 0) {
  SampledVisibility sum;
  RayBatch batch(rays, counters);
  const bool area = light.is_area();
  float u[16], v[16];
  lights::LightSample ls[16];
  for (int chunk = 0; chunk < samples; chunk += 16) {
    const int count = std::min(16, samples - chunk);
    for (int i = 0; i < count; ++i) {
      const uint32_t s = uint32_t(chunk + i);
      const Sample2 q = area ? sobol2(s, seed) : Sample2{sobol1(s, seed), 0};
      u[i] = q.u, v[i] = q.v;
    }
    // One call for the chunk: the light's own loop, not a virtual call per sample.
    light.sample(p.position, p.normal, u, v, count, ls);
    LaneMask visible = 0;
    for (int i = 0; i < count; ++i) {
      sum.geometry += ls[i].geometry;
      if (ls[i].geometry > 0)
        batch.add_from_surface(p.shadow_origin, p.horizon_point, p.horizon_normal, ls[i].point,
                               &visible, LaneMask(1u << i), tests);
    }
    batch.flush();
    for (LaneMask m = visible; m; m &= LaneMask(m - 1))
      sum.visible += ls[__builtin_ctz(m)].geometry;
    if (lobe)
      for (int i = 0; i < count; ++i) {
        if (!(ls[i].geometry > 0)) continue;
        const Vec3 wi = normalize(ls[i].point - p.position);
        const Vec3 f = lobe->brdf(wi) * ls[i].geometry;
        sum.lobe_all += luminance(f);
        if (!(visible >> i & 1)) continue;
        sum.lobe_visible += luminance(f);
        // With BSDF samples beside (lobe_samples), the power heuristic's share; the light's
        // density per solid angle is cos_x / g for a sample picked uniformly by area.
        double w = 1;
        if (bsdf_samples > 0 && area) {
          const double light_pdf = samples * double(dot(p.normal, wi)) / ls[i].geometry;
          w = power_heuristic(light_pdf, bsdf_samples * lobe->pdf(wi));
        }
        sum.specular += f * float(w);
      }
  }
  return sum;
}

/// The lobe's half of brute force's multiple importance sampling: `samples` directions drawn
/// from the lobe's visible normals (scrambled Sobol' from `seed`); those that meet the light
/// and are visible add brdf * cos / pdf times the power heuristic's share against the
/// `light_samples` light samples. Returns the sum over the samples of the reflected radiance
/// over the emission (emission * result / samples is the estimate).
inline Vec3 sample_lobe(const lights::LightModel& light, const ShadingPoint& p,
                        const shading::GlossyLobe& lobe, uint64_t seed, int samples,
                        int light_samples, const backend::RayQueries& rays,
                        backend::QueryCounters& counters, uint32_t* tests) {
  Vec3 sum;
  RayBatch batch(rays, counters);
  Vec3 weight[16];
  for (int chunk = 0; chunk < samples; chunk += 16) {
    const int count = std::min(16, samples - chunk);
    LaneMask visible = 0;
    for (int i = 0; i < count; ++i) {
      weight[i] = {};
      const Sample2 q = sobol2(uint32_t(chunk + i), seed);
      const Vec3 wi = normalize(lobe.sample(q.u, q.v));
      const float cos_x = dot(p.normal, wi);
      Vec3 y;
      double light_pdf = 0;
      if (!(cos_x > 0) || !light.intersect(p.position, wi, y, light_pdf)) continue;
      const double lobe_pdf = samples * lobe.pdf(wi);
      if (!(lobe_pdf > 0)) continue;
      const double w = power_heuristic(lobe_pdf, light_samples * light_pdf);
      weight[i] = lobe.brdf(wi) * float(cos_x * w * samples / lobe_pdf);
      batch.add_from_surface(p.shadow_origin, p.horizon_point, p.horizon_normal, y, &visible,
                             LaneMask(1u << i), tests);
    }
    batch.flush();
    for (LaneMask m = visible; m; m &= LaneMask(m - 1)) sum += weight[__builtin_ctz(m)];
  }
  return sum;
}

}  // namespace penumbra::integrator
