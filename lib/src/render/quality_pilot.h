#pragma once
// Quality as the one knob (--target-error, --budget): a pilot chooses the value of the
// integrator's quality parameter (integrator::QualityKnob) that reaches the goal on this scene,
// before the render proper.
//
// The pilot renders a sample of the image's 32 x 32 tiles at trial values and measures them.
// The sample is stratified (pilot_tiles: one tile from each cell of a grid over the image, a
// 64th of the tiles, at least 16).
//  - A budget: the render's tests per pixel (the pilot's own tests come on top, reported
//    apart). The pilot needs only a start, as the render keeps the budget itself, in waves
//    (budget_waves.h): it keeps its first layer of tiles and stops within 10%.
//  - A target error: the sample grows by further such layers, to at most a sixteenth of the
//    image, until the error is known to 12% (and 1,000 penumbra pixels; standard errors from
//    neighbouring strata's differences). A reference three times more accurate than the first
//    trial is rendered with another seed and the knob's reference parameters (the adaptive
//    one's: a shifted lattice), so that its errors do not repeat the trials'; a trial's error
//    is its relative RMSE over the reference's penumbra (visible fraction in (0.01, 0.99), as
//    the bench measures it) less the part the reference's own error explains. Where the
//    search goes finer than the reference can judge, the reference is rendered finer once.
// Each step goes between the closest trials on either side of the goal once there are such,
// else along the local exponent (log-log). The search stops within 12% (error) or 10% (tests)
// of the goal; after kMaxTrials trials it takes the closest trial within 25%, else (a target
// error) the closest trial under the target down to half of it, else the value the trials
// point to, untried. A target error out of reach at the finest value takes the coarsest trial
// within 12% of the lowest error measured: where the measured error stops falling, finer
// values cost more for nothing the pilot can see. Images depend on the scene, seed and goal
// only: the pilot's tiles are fixed and their results do not depend on threads.

#include <functional>
#include <string>
#include <vector>

#include "../integrator/direct_light_estimator.h"
#include "penumbra/image.h"
#include "penumbra/integrator_settings.h"

namespace penumbra::renderer {

/// The pilot's tiles are this many pixels a side: a multiple of every estimator's alignment.
constexpr int kPilotTile = 32;

/// What a trial gave for a list of tiles: their pixels packed one tile below the other in an
/// image kPilotTile wide (R G B A and the visibility AOVs; a partial tile's slot is padded
/// with empty pixels), and the visibility tests of each.
struct PilotImage {
  Image image;
  std::vector<uint64_t> tile_tests;
};

/// Renders `tiles` (indices in rows of tiles across the image) with the quality parameter at
/// `value`, with the render seed `seed`; as the reference (with QualityKnob::reference's
/// parameters) when `reference` is set.
using PilotRender = std::function<PilotImage(double value, uint64_t seed, bool reference,
                                             const std::vector<size_t>& tiles)>;

/// One trial of the pilot.
struct PilotTrial {
  double value = 0;
  double tests_per_pixel = 0;
  double error = -1;  ///< estimated relative RMSE of the penumbra (target error only)
};

/// What the pilot chose.
struct QualityChoice {
  double value = 0;                ///< the quality parameter's value for the render
  std::vector<PilotTrial> trials;  ///< in order; a target error's references are among them
  uint64_t pilot_tests = 0;        ///< every trial's tests, the references' included
  size_t tiles = 0;                ///< the pilot's tiles in the end
  uint64_t pixels = 0;             ///< their pixels
  double predicted = 0;            ///< the chosen value's measured or extrapolated error / tests
  std::vector<std::string> warnings;
};

/// Layer `layer` of the pilot's tiles over a width x height image: one tile from each cell of
/// a grid of about max(16, tiles / 64) cells, at a place a hash of the cell and layer picks.
std::vector<size_t> pilot_tiles(int width, int height, int layer);

/// Searches the knob's value for `goal` on a width x height image.
QualityChoice choose_quality(const integrator::QualityKnob& knob, const QualityGoal& goal,
                             const PilotRender& render, uint64_t seed, int width, int height);

}  // namespace penumbra::renderer
