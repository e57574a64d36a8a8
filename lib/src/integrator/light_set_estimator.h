#pragma once
// The light-set protocol, written once for every estimator: per grid, the many-lights selection
// chooses each point's major lights, its minor lights and its clusters' representatives
// (light_selection.h); the estimator solves them, a chunk of lights at a time; the results are
// summed per point in light order, the tail's estimate is added, and last the sky's
// (light_estimator.h has what the estimator supplies).

#include <functional>
#include <memory>

#include "light_estimator.h"
#include "light_selection.h"

namespace penumbra::integrator {

/// Makes the estimator from the scene's light models, which the framework owns and keeps alive
/// as long as the estimator.
using MakeLightEstimator = std::function<std::unique_ptr<LightEstimator>(const LightModels&)>;

/// A DirectLightEstimator for `context`'s scene: the selection by `selection`, the lights and the
/// sky by the estimator `make` returns.
std::unique_ptr<DirectLightEstimator> make_light_set_estimator(
    const EstimatorContext& context, const LightSelectionParams& selection,
    const MakeLightEstimator& make);

}  // namespace penumbra::integrator
