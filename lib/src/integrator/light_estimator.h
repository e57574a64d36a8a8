#pragma once
// What an estimator supplies to the light-set framework (light_set_estimator.h): the light of
// given lights at given points, at a given effort, and the sky's light by its hemisphere method.
// The framework owns everything else: the light models, which lights each point solves (the
// many-lights selection, light_selection.h), the clusters' and the tail's share, the order in
// which the parts are summed, the sky's place after the lights, and the statistics of the
// selection. An estimator written against this interface gets many lights and the sky without
// writing either (docs/DESIGN.md §6.2).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "../lights/light_model.h"
#include "direct_light_estimator.h"

namespace penumbra::integrator {

/// The scene's lights as the estimators see them, in the scene's order.
using LightModels = std::vector<std::unique_ptr<lights::LightModel>>;

/// One light to solve at one point.
struct LightTask {
  uint32_t light = 0;  ///< its index in the scene (and in LightModels)
  /// At the estimator's coarsest setting: a minor light of the selection, or a cluster's
  /// representative. Otherwise in full.
  bool coarse = false;
  /// A cluster's representative: only its visible share is wanted (LightEstimate::seen).
  bool representative = false;
  /// The light's unoccluded factor at the point (LightModel::factor of the whole light), when the
  /// selection computed it already (has_factor); an estimator that needs it need not again.
  bool has_factor = false;
  double factor = 0;
};

/// What an estimator found for one task. For a representative only `seen` is read.
struct LightEstimate {
  Vec3 irradiance;
  Vec3 specular;         ///< the radiance the point's specular lobe reflects (glossy points)
  float unoccluded = 0;  ///< luminance of the light's unoccluded irradiance
  float visible = 0;     ///< luminance of its estimated visible irradiance
  float noise = 0;       ///< the largest noise measure a decision saw (adaptive)
  double seen = 1;       ///< a representative's visible share of its light, in [0, 1]
};

/// The lights first .. end - 1 of a grid's points: the tasks of point i are
/// tasks[offset[i] .. offset[i + 1]), ascending by light. An estimator fills the estimate of every
/// task (estimates[k] for tasks[k]) and adds each point's visibility tests to tests[i].
struct LightJob {
  const PointGrid& grid;
  uint64_t seed;  ///< the render seed
  EstimatorCounters& counters;
  size_t first = 0, end = 0;
  const uint32_t* offset = nullptr;
  const LightTask* tasks = nullptr;
  LightEstimate* estimates = nullptr;
  uint32_t* tests = nullptr;
};

class LightEstimator {
 public:
  virtual ~LightEstimator() = default;
  /// Solves every task of the job. The result must depend only on the seed, the scene and the
  /// grid's pixel coordinates; it may stop early when the grid is cancelled.
  virtual void solve(const LightJob& job) const = 0;
  /// Adds the sky's light at grid point i to `out`, which holds the lights' already (so that an
  /// estimator may spend less where they outshine the sky).
  virtual void solve_sky(const PointGrid& grid, int i, uint64_t seed,
                         const lights::Environment& sky, EstimatorCounters& counters,
                         DirectLight& out) const = 0;
  /// As DirectLightEstimator's: the framework adds the selection's.
  virtual int tile_alignment() const { return 1; }
  virtual std::vector<std::string> counter_names() const { return {}; }
  virtual std::vector<ParameterSetting> parameters() const { return {}; }
};

}  // namespace penumbra::integrator
