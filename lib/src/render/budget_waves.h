#pragma once
// A budget kept by the render itself (--budget). The quality pilot measures a sample of tiles,
// and where the cost varies from tile to tile (a penumbra in few places) its mean misses the
// image's by up to a third. So a budget's render goes in waves of tiles, each spread over the
// whole image (a stretch of tile_order, stratified at every scale): the first at the
// pilot's value, each next at the value that spends what is left of the budget on the tiles
// that are left, as the waves so far measured it. Only the last wave's misjudgement remains,
// a quarter of the image's.
//
// Every process of a distributed render sees the same waves' totals and so chooses the same
// values: the image depends on the scene, the seed and the budget alone.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../integrator/direct_light_estimator.h"

namespace penumbra::renderer {

/// Where the waves end, as places in tile_order: an eighth, a quarter, a half,
/// three quarters and all of them (fewer and larger waves when there are few tiles).
std::vector<size_t> budget_wave_ends(size_t tiles);

/// Chooses each wave's value of the quality parameter for a budget of tests per pixel.
class BudgetWaves {
 public:
  struct Wave {
    double value = 0;
    uint64_t pixels = 0, tests = 0;
  };

  /// `first` is the pilot's value; `tests_exponent` the local exponent of tests per pixel in
  /// the value that its trials measured (else the knob's).
  BudgetWaves(const integrator::QualityKnob& knob, double budget, uint64_t image_pixels,
              double first, double tests_exponent);

  /// The value for the next wave.
  double value() const { return value_; }
  /// The wave just rendered at value(): its pixels and tests (all processes'). Chooses the next.
  void record(uint64_t pixels, uint64_t tests);
  const std::vector<Wave>& waves() const { return waves_; }

 private:
  // The tests per pixel the waves so far predict at `value`, each moved to it along the exponent.
  double predicted(double value) const;

  const integrator::QualityKnob& knob_;
  double budget_;
  uint64_t image_pixels_;
  double exponent_, value_;
  std::vector<Wave> waves_;
};

}  // namespace penumbra::renderer
