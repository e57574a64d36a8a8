// The exact integrator: each light's visible part from each point in closed form
// (exact_visibility.h), from the triangles the point's shaft to the light may hold (shaft.h,
// through the occluder tree); where they are more than max_candidates, or their shadows cut the
// light into more than kMaxExactPieces pieces, the ratio estimator with fallback_samples samples.
// Its error is the fallback's alone: zero where every point is solved (and no noise, so no
// bands). The cost grows with the triangles in a point's shaft, so it suits scenes of few large
// occluders (boxes, grilles, architecture) and is a reference for them; dense meshes fall back.

#include <cmath>

#include "../shading/glossy_lobe.h"
#include "exact_visibility.h"
#include "light_set_estimator.h"
#include "parameter_table.h"
#include "penumbra/irradiance.h"
#include "pointwise_estimator.h"
#include "sampled_visibility.h"
#include "shaft.h"

namespace penumbra::integrator {
namespace {

struct ExactParams : LightSelectionParams {
  ExactParams() { light_selection = false; }  // a reference: every light at every point
  int max_candidates = 256;   ///< triangles a point's shaft may hold for the exact solve
  int fallback_samples = 64;  ///< the ratio estimator's samples where it is not solved
  int sky_samples = 64;       ///< cosine-weighted sky directions per point, where there is a sky
};

const ParameterTable<ExactParams>& exact_parameters() {
  static const ParameterTable<ExactParams> table =
      add_light_selection_rows(ParameterTable<ExactParams>())
          .integer("max_candidates", &ExactParams::max_candidates, 0, 65536,
                   "the most triangles a point's shaft to a light may hold to be solved exactly "
                   "(0: never, the ratio estimator everywhere)")
          .integer("fallback_samples", &ExactParams::fallback_samples, 1,
                   RenderLimits::kMaxSamplesPerPixel,
                   "the ratio estimator's light samples where a point is not solved exactly")
          .integer("sky_samples", &ExactParams::sky_samples, 1, RenderLimits::kMaxSamplesPerPixel,
                   "sky: cosine-weighted directions per point")
          .needing_sky();
  return table;
}

enum Counter {
  kSolvedTasks,      // lights solved exactly at a point
  kSampledTasks,     // lights left to the ratio estimator at a point
  kCandidates,       // triangles the solved points' shafts held
  kShadowTriangles,  // of those, the ones whose shadow fell on the light
  kPieces,           // the visible pieces the solved lights ended in
  kOccluderNodes,    // occluder-tree nodes the shafts visited
  kCounters
};

class ExactEstimator final : public PointwiseEstimator {
 public:
  ExactEstimator(const Scene& scene, const LightModels& models, const backend::RayQueries& rays,
                 const ExactParams& params, EstimatorCache* cache)
      : PointwiseEstimator(rays, params.sky_samples), models_(models), params_(params) {
    auto build = [&] { return std::make_unique<backend::OccluderTree>(scene); };
    occluders_ = cache ? cache->get<backend::OccluderTree>("occluder tree", build)
                       : std::shared_ptr<const backend::OccluderTree>(build());
    for (const auto& model : models) hulls_.push_back(model->hull());
  }

  std::vector<std::string> counter_names() const override {
    return {"exact_tasks",      "sampled_tasks",  "candidate_triangles",
            "shadow_triangles", "visible_pieces", "occluder_nodes"};
  }
  std::vector<ParameterSetting> parameters() const override {
    return exact_parameters().values(params_);
  }

 private:
  // The light's visible factor at p: exact where the shaft's triangles are few enough, else
  // the ratio estimator's.
  // The visible factor; with `lobe`, `lobe_visible` gets the visible share of it.
  double visible_factor(const ShadingPoint& p, uint64_t seed, const LightTask& task, double whole,
                        EstimatorCounters& counters, uint32_t& tests,
                        const shading::GlossyLobe* lobe, double& lobe_visible) const {
    const lights::LightModel& model = *models_[task.light];
    thread_local backend::TriangleList candidates;
    thread_local std::vector<const ShadingPoint*> point(1);
    point[0] = &p;
    const size_t cap = size_t(params_.max_candidates);
    if (cap > 0 && collect_shaft_triangles(*occluders_, point, hulls_[task.light], cap, 64 * cap,
                                           candidates, &counters.named[kOccluderNodes])) {
      const ExactVisibility v = exact_visibility(model, hulls_[task.light], p, candidates, lobe);
      if (v.solved) {
        lobe_visible = v.lobe;
        ++counters.named[kSolvedTasks];
        counters.named[kCandidates] += candidates.size();
        counters.named[kShadowTriangles] += uint64_t(v.shadows);
        counters.named[kPieces] += uint64_t(v.pieces);
        return v.factor;
      }
    }
    ++counters.named[kSampledTasks];
    const int samples =
        task.coarse ? std::max(1, params_.fallback_samples / 8) : params_.fallback_samples;
    const SampledVisibility v = sample_visibility(model, p, mix64(seed ^ (0x51ed27u + task.light)),
                                                  samples, rays_, counters.queries, &tests, lobe);
    if (lobe) lobe_visible = model.lobe_share(*lobe, p.position, {}) * v.lobe_fraction();
    return whole * v.fraction();
  }

  LightEstimate estimate(const ShadingPoint& p, const shading::GlossyLobe* point_lobe,
                         uint64_t seed, const LightTask& task, EstimatorCounters& counters,
                         uint32_t& tests) const override {
    LightEstimate out;
    const lights::LightModel& model = *models_[task.light];
    const double whole = task.has_factor ? task.factor : model.factor(p.position, p.normal, {});
    if (!(whole > 0)) return out;
    const shading::GlossyLobe* lobe = task.representative ? nullptr : point_lobe;
    double lobe_visible = -1;
    const double visible =
        visible_factor(p, seed, task, whole, counters, tests, lobe, lobe_visible);
    if (task.representative) {
      out.seen = std::min(1.0, visible / whole);
      return out;
    }
    const Vec3 scale = model.irradiance_scale();
    out.irradiance = scale * float(visible);
    out.unoccluded = float(luminance(scale) * whole);
    out.visible = float(luminance(scale) * visible);
    // The lobe: each visible piece's closed form (the fallback: the lobe-weighted fraction).
    if (lobe) {
      if (lobe_visible < 0)
        lobe_visible = model.lobe_share(*lobe, p.position, {}) * std::min(1.0, visible / whole);
      out.specular = model.emission() * lobe->weight() * float(lobe_visible);
    }
    return out;
  }

  const LightModels& models_;
  ExactParams params_;
  std::shared_ptr<const backend::OccluderTree> occluders_;
  std::vector<std::vector<Vec3>> hulls_;
};

}  // namespace

const Integrator& exact_integrator() {
  static const Integrator i = {
      "exact",
      "closed-form visibility: each light's visible part from the triangles in a point's shaft "
      "(the ratio estimator where they are too many)",
      exact_parameters().info(),
      [](const EstimatorContext& c, const GivenParameters& given) {
        const ExactParams p = exact_parameters().read(given);
        return make_light_set_estimator(c, p, [&](const LightModels& models) {
          return std::make_unique<ExactEstimator>(c.scene, models, c.rays, p, c.cache);
        });
      },
      // Its only error is the fallback's (and the sky's samples): a goal turns the fallback's
      // samples, scrambled Sobol' as the ratio estimator's (error ~ N^-3/4).
      {"fallback_samples",
       1,
       4096,
       -0.75,
       1,
       64,
       [](double e) { return 64 * std::pow(0.02 / e, 4.0 / 3.0); },
       true,
       {}},
      true};
  return i;
}

}  // namespace penumbra::integrator
