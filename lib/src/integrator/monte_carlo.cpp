// The Monte Carlo baselines: brute force and the ratio estimator (Heitz, Hill & McGuire 2018).
// Each light gets `samples` scrambled-Sobol' points (2-D on areas, 1-D on lines); the points a
// shading point sees (above its horizon, in front of the light) go through the same RayBatch as
// the adaptive estimator's rays, one point x up to 16 light samples per packet.

#include <cmath>

#include "light_set_estimator.h"
#include "parameter_table.h"
#include "penumbra/error.h"
#include "penumbra/irradiance.h"
#include "pointwise_estimator.h"
#include "sampled_visibility.h"

namespace penumbra::integrator {
namespace {

// Light selection is off by default: brute force is the baseline and makes the references; on, it
// is brute force with the adaptive integrator's choice of lights.
struct MonteCarloParams : LightSelectionParams {
  MonteCarloParams() { light_selection = false; }
  int samples = 100;     ///< light samples per point and light
  int sky_samples = 64;  ///< cosine-weighted sky directions per point, where there is a sky
  bool mis = true;       ///< brute force, glossy points: lobe samples too, by MIS
};

const ParameterTable<MonteCarloParams>& monte_carlo_parameters() {
  static const ParameterTable<MonteCarloParams> table =
      add_light_selection_rows(ParameterTable<MonteCarloParams>())
          .integer("light_samples", &MonteCarloParams::samples, 1,
                   RenderLimits::kMaxSamplesPerPixel, "light samples per point per light")
          .integer("sky_samples", &MonteCarloParams::sky_samples, 1,
                   RenderLimits::kMaxSamplesPerPixel, "sky: cosine-weighted directions per point")
          .boolean(
              "mis", &MonteCarloParams::mis,
              "glossy surfaces, brute force only: as many samples of the specular lobe as of the "
              "light, weighed by multiple importance sampling (off: the light's alone)")
          .needing_sky();
  return table;
}

class MonteCarloEstimator final : public PointwiseEstimator {
 public:
  MonteCarloEstimator(const Scene& scene, const LightModels& models,
                      const backend::RayQueries& rays, const MonteCarloParams& params, bool ratio)
      : PointwiseEstimator(rays, params.sky_samples),
        lights_(scene.lights),
        models_(models),
        params_(params),
        ratio_(ratio) {}

  std::vector<ParameterSetting> parameters() const override {
    return monte_carlo_parameters().values(params_);
  }

 private:
  // Minor lights and representatives at the coarsest setting: an eighth of the samples.
  LightEstimate estimate(const ShadingPoint& p, const shading::GlossyLobe* lobe, uint64_t seed,
                         const LightTask& task, EstimatorCounters& counters,
                         uint32_t& tests) const override {
    LightEstimate out;
    const size_t l = task.light;
    const int samples = task.coarse ? std::max(1, params_.samples / 8) : params_.samples;
    const lights::LightModel& model = *models_[l];
    const uint64_t light_seed = mix64(seed ^ (0x51ed27u + l));
    if (task.representative) {
      if (task.factor > 0)
        out.seen = sample_visibility(model, p, light_seed, samples, rays_, counters.queries, &tests)
                       .fraction();
      return out;
    }
    // Brute force on a glossy point: as many lobe samples as light samples, weighed against
    // them by the power heuristic, where the light has an area to hit.
    const int lobe_samples = lobe && !ratio_ && params_.mis && model.is_area() ? samples : 0;
    const SampledVisibility sum = sample_visibility(model, p, light_seed, samples, rays_,
                                                    counters.queries, &tests, lobe, lobe_samples);
    if (ratio_) {
      // Analytic unoccluded irradiance times the weighted visible fraction: noise only where
      // the point is partly shadowed.
      const Vec3 exact = unoccluded_irradiance(lights_[l], p.position, p.normal);
      const double f = sum.fraction();
      out.irradiance = exact * float(f);
      out.unoccluded = luminance(exact);
      out.visible = float(luminance(exact) * f);
      // The lobe's closed form times its own weighting of the same samples' visibility.
      if (lobe)
        out.specular =
            model.emission() * lobe->weight() *
            float(model.lobe_share(*lobe, p.position, lights::ParamRect{}) * sum.lobe_fraction());
    } else {
      const Vec3 emission = model.emission();
      const float weight = luminance(emission);
      const double inv_n = 1.0 / samples;
      out.irradiance = emission * float(sum.visible * inv_n);
      out.unoccluded = float(weight * sum.geometry * inv_n);
      out.visible = float(weight * sum.visible * inv_n);
      out.specular = emission * sum.specular * float(inv_n);
      if (lobe_samples > 0)
        out.specular += emission *
                        sample_lobe(model, p, *lobe, mix64(light_seed ^ 0x6c0beull), lobe_samples,
                                    samples, rays_, counters.queries, &tests) *
                        float(1.0 / lobe_samples);
    }
    return out;
  }

  const std::vector<Light>& lights_;
  const LightModels& models_;
  MonteCarloParams params_;
  bool ratio_;
};

Integrator monte_carlo_integrator(const char* name, const char* summary, bool ratio) {
  return {name,
          summary,
          monte_carlo_parameters().info(),
          [ratio](const EstimatorContext& c, const GivenParameters& given) {
            const MonteCarloParams p = monte_carlo_parameters().read(given);
            if (p.samples > c.limits.max_samples_per_pixel)
              throw InputError(given.at("light_samples").file, given.at("light_samples").element,
                               "value " + std::to_string(p.samples) + " is above the limit of " +
                                   std::to_string(c.limits.max_samples_per_pixel));
            return make_light_set_estimator(c, p, [&](const LightModels& models) {
              return std::make_unique<MonteCarloEstimator>(c.scene, models, c.rays, p, ratio);
            });
          },
          // Scrambled Sobol' on an area light: error ~ N^-3/4, 2% of the penumbra at 100
          // samples on the bench's dragon; tests ~ N.
          {"light_samples",
           1,
           4096,
           -0.75,
           1,
           100,
           [](double e) { return 100 * std::pow(0.02 / e, 4.0 / 3.0); },
           true,
           {}},
          ratio};
}

}  // namespace

const Integrator& brute_integrator() {
  static const Integrator i = monte_carlo_integrator(
      "brute", "Monte Carlo: light_samples samples per point and light", false);
  return i;
}

const Integrator& ratio_integrator() {
  static const Integrator i = monte_carlo_integrator(
      "ratio", "analytic unoccluded light x the visible fraction of light_samples samples", true);
  return i;
}

}  // namespace penumbra::integrator
