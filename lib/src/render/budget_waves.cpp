#include "budget_waves.h"

#include <algorithm>
#include <cmath>

namespace penumbra::renderer {
namespace {

// Below this many tiles an image is one wave: the pilot's sample is most of it.
constexpr size_t kMinTilesForWaves = 8;
// A wave's value is at most this factor from the last one's: the exponent is local.
constexpr double kMaxStep = 8;

}  // namespace

std::vector<size_t> budget_wave_ends(size_t tiles) {
  if (tiles < kMinTilesForWaves) return {tiles};
  std::vector<size_t> ends;
  for (double share : {0.125, 0.25, 0.5, 0.75}) {
    const size_t end = size_t(std::llround(share * double(tiles)));
    if (end > 0 && (ends.empty() || end > ends.back())) ends.push_back(end);
  }
  ends.push_back(tiles);
  return ends;
}

BudgetWaves::BudgetWaves(const integrator::QualityKnob& knob, double budget, uint64_t image_pixels,
                         double first, double tests_exponent)
    : knob_(knob),
      budget_(budget),
      image_pixels_(image_pixels),
      exponent_(tests_exponent),
      value_(first) {}

double BudgetWaves::predicted(double value) const {
  // Tests ~ value^exponent locally: each wave's tests as if rendered at `value`.
  double tests = 0;
  uint64_t pixels = 0;
  for (const Wave& w : waves_) {
    tests += double(w.tests) * std::pow(value / w.value, exponent_);
    pixels += w.pixels;
  }
  return tests / double(std::max<uint64_t>(1, pixels));
}

void BudgetWaves::record(uint64_t pixels, uint64_t tests) {
  waves_.push_back({value_, pixels, tests});
  uint64_t done_pixels = 0, done_tests = 0;
  for (const Wave& w : waves_) done_pixels += w.pixels, done_tests += w.tests;
  if (done_pixels >= image_pixels_ || exponent_ == 0) return;
  // What is left of the budget, per pixel that is left.
  const double want =
      (budget_ * double(image_pixels_) - double(done_tests)) / double(image_pixels_ - done_pixels);
  const double lo = std::max(knob_.min, value_ / kMaxStep),
               hi = std::min(knob_.max, value_ * kMaxStep);
  double v;
  if (want <= 0) {
    v = exponent_ < 0 ? hi : lo;  // overspent: the cheapest step
  } else {
    // predicted(v) = predicted(value_) (v / value_)^exponent, solved for want.
    const double now = predicted(value_);
    v = now > 0 ? value_ * std::pow(want / now, 1 / exponent_) : value_;
    v = std::clamp(v, lo, hi);
  }
  value_ = knob_.integer ? std::max(std::round(v), knob_.min) : v;
}

}  // namespace penumbra::renderer
