// A ratio estimator written against the light-set framework alone, to show what a new
// estimator is (docs/DESIGN.md §6.2): this file and one registration. Each light's closed-form
// unoccluded irradiance times the weighted visible fraction of `light_samples` independent
// uniform samples (Heitz, Hill & McGuire 2018, with plain pseudo-random numbers instead of the
// built-in ratio estimator's scrambled Sobol'). Many lights and the sky come from the framework:
// nothing here knows the selection, the clusters or the tail, and the sky is the shared
// cosine-weighted sampler.

#include "estimators/plain_ratio.h"

#include <random>

#include "integrator/light_set_estimator.h"
#include "integrator/parameter_table.h"
#include "integrator/ray_batch.h"
#include "integrator/sampler.h"
#include "integrator/sky.h"

namespace penumbra::test {
namespace {

using namespace integrator;

struct PlainRatioParams : LightSelectionParams {
  int samples = 32;  ///< light samples per point and light
};

const ParameterTable<PlainRatioParams>& plain_ratio_parameters() {
  static const ParameterTable<PlainRatioParams> table =
      add_light_selection_rows(ParameterTable<PlainRatioParams>())
          .integer("light_samples", &PlainRatioParams::samples, 1,
                   RenderLimits::kMaxSamplesPerPixel, "light samples per point per light");
  return table;
}

class PlainRatioEstimator final : public LightEstimator {
 public:
  PlainRatioEstimator(const LightModels& lights, const backend::RayQueries& rays,
                      const PlainRatioParams& params)
      : lights_(lights), rays_(rays), params_(params) {}

  void solve(const LightJob& job) const override {
    const PointGrid& g = job.grid;
    for (int i = 0; i < g.width * g.height; ++i)
      for (uint32_t k = job.offset[i]; k < job.offset[i + 1]; ++k)
        job.estimates[k] = estimate(g.points[i], seed_of(g, i, job.seed), job.tasks[k],
                                    job.counters, job.tests[i]);
  }

  void solve_sky(const PointGrid& g, int i, uint64_t seed, const lights::Environment& sky,
                 EstimatorCounters& counters, DirectLight& out) const override {
    sampled_sky(g.points[i], sky, params_.samples, mix64(seed_of(g, i, seed) ^ 0x5c1e5c1eu), rays_,
                counters.queries, out);
  }

  std::vector<ParameterSetting> parameters() const override {
    return plain_ratio_parameters().values(params_);
  }

 private:
  static uint64_t seed_of(const PointGrid& g, int i, uint64_t seed) {
    return pixel_seed(seed, uint32_t(g.x0 + i % g.width), uint32_t(g.y0 + i / g.width),
                      g.seed_stream());
  }

  LightEstimate estimate(const ShadingPoint& p, uint64_t seed, const LightTask& task,
                         EstimatorCounters& counters, uint32_t& tests) const {
    const lights::LightModel& light = *lights_[task.light];
    std::mt19937_64 random(mix64(seed ^ task.light));
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    const int n = task.coarse ? std::max(1, params_.samples / 4) : params_.samples;
    std::vector<lights::LightSample> samples(static_cast<size_t>(n));
    std::vector<LaneMask> seen(static_cast<size_t>(n), 0);
    RayBatch batch(rays_, counters.queries);
    for (int s = 0; s < n; ++s) {
      samples[size_t(s)] = light.sample(p.position, p.normal, uniform(random), uniform(random));
      if (samples[size_t(s)].geometry > 0)
        batch.add_from_surface(p.shadow_origin, p.horizon_point, p.horizon_normal,
                               samples[size_t(s)].point, &seen[size_t(s)], 1, &tests);
    }
    batch.flush();
    double geometry = 0, visible = 0;
    for (int s = 0; s < n; ++s) {
      geometry += samples[size_t(s)].geometry;
      if (seen[size_t(s)]) visible += samples[size_t(s)].geometry;
    }
    LightEstimate out;
    const double fraction = geometry > 0 ? visible / geometry : 1.0;
    if (task.representative) {
      out.seen = fraction;
      return out;
    }
    const double factor = task.has_factor ? task.factor : light.factor(p.position, p.normal, {});
    const Vec3 exact = light.irradiance_scale() * float(std::max(0.0, factor));
    out.irradiance = exact * float(fraction);
    out.unoccluded = luminance(exact);
    out.visible = float(luminance(exact) * fraction);
    return out;
  }

  const LightModels& lights_;
  const backend::RayQueries& rays_;
  PlainRatioParams params_;
};

}  // namespace

const integrator::Integrator& plain_ratio_integrator() {
  static const integrator::Integrator i = {
      "plain-ratio",
      "test: closed-form light x the visible fraction of uniform pseudo-random samples",
      plain_ratio_parameters().info(),
      [](const EstimatorContext& c, const GivenParameters& given) {
        const PlainRatioParams p = plain_ratio_parameters().read(given);
        return make_light_set_estimator(c, p, [&](const LightModels& models) {
          return std::make_unique<PlainRatioEstimator>(models, c.rays, p);
        });
      },
      // Independent samples: error ~ N^-1/2, tests ~ N.
      {"light_samples",
       1,
       4096,
       -0.5,
       1,
       32,
       [](double e) { return 32 * std::pow(0.02 / e, 2.0); },
       true,
       {}}};
  return i;
}

}  // namespace penumbra::test
