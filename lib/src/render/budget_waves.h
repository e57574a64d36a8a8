#pragma once
// A budget kept by the render itself (--budget). The quality pilot measures a sample of tiles,
// and where the cost varies from tile to tile (a penumbra in few places) its mean misses the
// image's by up to a third. So a budget's render goes in waves of tiles, each spread over the
// whole image (a stretch of tile_order, stratified at every scale): the first at the pilot's
// value, each next at the value that spends what is left of the budget on the tiles that are
// left. The pilot's trials, all on the same tiles, give the shape of the cost against the value
// (steps and all: the initial patches and the fallback's samples change with it); the waves
// give the factor between the pilot's tiles and the image's. Only the last wave's misjudgement
// remains, an eighth of the image's.
//
// Every process of a distributed render sees the same waves' totals and so chooses the same
// values: the image depends on the scene, the seed and the budget alone.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../integrator/direct_light_estimator.h"

namespace penumbra::renderer {

/// Where the waves end, as places in tile_order: a 32nd, a 16th, an eighth, a quarter, a half,
/// three quarters, seven eighths and all of the tiles, each wave of at least 16 tiles (fewer and
/// larger waves when there are few tiles; one below 32). The first waves are small, as the pilot's
/// value may be far off and a wave's tiles keep it.
std::vector<size_t> budget_wave_ends(size_t tiles);

/// Chooses each wave's value of the quality parameter for a budget of tests per pixel.
class BudgetWaves {
 public:
  struct Wave {
    double value = 0;
    uint64_t pixels = 0, tests = 0;
  };
  /// A pilot trial: a value and the tests per pixel it cost on the pilot's tiles.
  struct Trial {
    double value = 0, tests_per_pixel = 0;
  };

  /// `first` is the pilot's value, `trials` what it measured (at least one) on its
  /// `pilot_pixels`.
  BudgetWaves(const integrator::QualityKnob& knob, double budget, uint64_t image_pixels,
              double first, std::vector<Trial> trials, uint64_t pilot_pixels);

  /// The value for the next wave.
  double value() const { return value_; }
  /// The wave just rendered at value(): its pixels and tests (all processes'). Chooses the next.
  void record(uint64_t pixels, uint64_t tests);
  const std::vector<Wave>& waves() const { return waves_; }

 private:
  // The pilot's tests per pixel at `value`: between its trials in log-log, beyond them along
  // the nearest two's exponent (the knob's with one trial).
  double pilot_cost(double value) const;

  const integrator::QualityKnob& knob_;
  double budget_;
  uint64_t image_pixels_, pilot_pixels_;
  double value_;
  std::vector<Trial> trials_;  // by value, one per value
  std::vector<Wave> waves_;
};

}  // namespace penumbra::renderer
