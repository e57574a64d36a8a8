// The Monte Carlo baselines: brute force and the ratio estimator (Heitz, Hill & McGuire 2018).
// Each light gets `samples` scrambled-Sobol' points (2-D on areas, 1-D on lines); the points a
// shading point sees (above its horizon, in front of the light) go through the same RayBatch as
// the adaptive estimator's rays, one point x up to 16 light samples per packet.

#include <cmath>

#include "light_selection.h"
#include "parameter_table.h"
#include "penumbra/error.h"
#include "penumbra/irradiance.h"
#include "sampled_visibility.h"
#include "sky.h"

namespace penumbra::integrator {
namespace {

// Light selection is off by default: brute force is the baseline and makes the references; on, it
// is brute force with the adaptive integrator's choice of lights.
struct MonteCarloParams : LightSelectionParams {
  MonteCarloParams() { light_selection = false; }
  int samples = 100;     ///< light samples per point and light
  int sky_samples = 64;  ///< cosine-weighted sky directions per point, where there is a sky
};

const ParameterTable<MonteCarloParams>& monte_carlo_parameters() {
  static const ParameterTable<MonteCarloParams> table =
      add_light_selection_rows(ParameterTable<MonteCarloParams>())
          .integer("light_samples", &MonteCarloParams::samples, 1,
                   RenderLimits::kMaxSamplesPerPixel, "light samples per point per light")
          .integer("sky_samples", &MonteCarloParams::sky_samples, 1,
                   RenderLimits::kMaxSamplesPerPixel, "sky: cosine-weighted directions per point");
  return table;
}

class MonteCarloEstimator final : public DirectLightEstimator {
 public:
  MonteCarloEstimator(const Scene& scene, const backend::RayQueries& rays,
                      const MonteCarloParams& params, bool ratio, const lights::Environment* sky)
      : lights_(scene.lights), rays_(rays), params_(params), ratio_(ratio), sky_(sky) {
    for (const Light& l : lights_) models_.push_back(lights::make_light_model(l));
    selector_ = std::make_unique<LightSelector>(models_, params_);
    for (uint32_t l = 0; l < lights_.size(); ++l) all_lights_.push_back(l);
  }

  void estimate(const PointGrid& grid, uint64_t seed, EstimatorCounters& counters,
                DirectLight* out) const override {
    thread_local Selection selection;  // reused: its lists keep their capacity
    const bool select = selector_->active();
    if (select) selector_->select(grid, seed, counters.named, selection);
    for (int y = 0; y < grid.height; ++y)
      for (int x = 0; x < grid.width; ++x) {
        if (grid.cancelled()) return;
        const size_t i = size_t(y) * size_t(grid.width) + size_t(x);
        const ShadingPoint& p = grid.points[i];
        if (!p.valid) continue;
        const uint32_t* lights = all_lights_.data();
        size_t count = all_lights_.size();
        if (select) {
          lights = selection.light.data() + selection.offset[i];
          count = selection.offset[i + 1] - selection.offset[i];
        }
        DirectLight& d = out[i];
        const uint64_t point_seed =
            pixel_seed(seed, uint32_t(grid.x0 + x), uint32_t(grid.y0 + y), grid.seed_stream());
        d = estimate_point(p, point_seed, lights, count, params_.samples, counters);
        if (select && selection.minor_offset[i + 1] > selection.minor_offset[i]) {
          // Minor lights at the coarsest setting: an eighth of the samples.
          const DirectLight minor =
              estimate_point(p, point_seed, selection.minor.data() + selection.minor_offset[i],
                             selection.minor_offset[i + 1] - selection.minor_offset[i],
                             std::max(1, params_.samples / 8), counters);
          d.irradiance += minor.irradiance;
          d.unoccluded += minor.unoccluded;
          d.visible += minor.visible;
          d.visibility_tests += minor.visibility_tests;
        }
        if (select)
          for (uint32_t k = selection.rep_offset[i]; k < selection.rep_offset[i + 1]; ++k) {
            double seen = 1;
            if (selection.rep_factor[k] > 0) {
              const uint32_t r = selection.rep[k];
              seen = sample_visibility(*models_[r], p, mix64(point_seed ^ (0x51ed27u + r)),
                                       std::max(1, params_.samples / 8), rays_, counters.queries,
                                       &d.visibility_tests)
                         .fraction();
            }
            add_cluster(selection.rep_unoccluded[k], seen, d);
          }
        if (select)
          selector_->add_tail(p, i, selection, rays_, counters.queries, counters.named, d);
      }
  }

  // The selection cuts the light tree per 4x4 block: tiles hold whole blocks.
  int tile_alignment() const override { return selector_->active() ? 4 : 1; }
  std::vector<std::string> counter_names() const override {
    if (!selector_->active()) return {};
    return {std::begin(kSelectionCounterNames), std::end(kSelectionCounterNames)};
  }

  std::vector<ParameterSetting> parameters() const override {
    return monte_carlo_parameters().values(params_);
  }

 private:
  DirectLight estimate_point(const ShadingPoint& p, uint64_t seed, const uint32_t* lights,
                             size_t count, int samples, EstimatorCounters& counters) const {
    DirectLight out;
    for (size_t k = 0; k < count; ++k) {
      const size_t l = lights[k];
      const Light& light = lights_[l];
      const lights::LightModel& model = *models_[l];
      const Vec3 emission = model.emission();
      const float weight = luminance(emission);
      const uint64_t light_seed = mix64(seed ^ (0x51ed27u + l));
      const SampledVisibility sum = sample_visibility(model, p, light_seed, samples, rays_,
                                                      counters.queries, &out.visibility_tests);
      const double sum_geometry = sum.geometry, sum_visible = sum.visible;

      Vec3 irradiance;
      if (ratio_) {
        // Analytic unoccluded irradiance times the weighted visible fraction: noise only where
        // the point is partly shadowed.
        const Vec3 exact = unoccluded_irradiance(light, p.position, p.normal);
        const double f = sum.fraction();
        irradiance = exact * float(f);
        out.unoccluded += luminance(exact);
        out.visible += float(luminance(exact) * f);
      } else {
        const double inv_n = 1.0 / samples;
        irradiance = emission * float(sum_visible * inv_n);
        out.unoccluded += float(weight * sum_geometry * inv_n);
        out.visible += float(weight * sum_visible * inv_n);
      }
      out.irradiance += irradiance;
    }
    // The ratio estimator's sky is the same: its unoccluded part, pi times the radiance, is
    // exact for both.
    if (sky_)
      sampled_sky(p, *sky_, params_.sky_samples, mix64(seed ^ 0x5c1e5c1eu), rays_, counters.queries,
                  out);
    return out;
  }

  const std::vector<Light>& lights_;
  std::vector<std::unique_ptr<lights::LightModel>> models_;
  std::unique_ptr<LightSelector> selector_;
  std::vector<uint32_t> all_lights_;
  const backend::RayQueries& rays_;
  MonteCarloParams params_;
  bool ratio_;
  const lights::Environment* sky_;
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
            return std::make_unique<MonteCarloEstimator>(c.scene, c.rays, p, ratio, c.sky);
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
           {}}};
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
