#include "budget_waves.h"

#include <algorithm>
#include <cmath>

namespace penumbra::renderer {
namespace {

// A wave holds at least this many tiles (smaller ones join the next): a wave of one or two
// tiles says more about them than about the image.
constexpr size_t kMinWaveTiles = 16;
// A wave's value is at most this factor from the last one's: the pilot's shape is local.
constexpr double kMaxStep = 4;
// Values tried for the next wave, over the knob's range in log steps.
constexpr int kSearchSteps = 512;
// Every wave's tiles lie beside every other's, so after the first kFreeWaves (a 16th of the
// image, where the pilot's misjudgement is found) a wave's value is within kSmallStep of the
// last (1.4: 1.6 let stippled tiles show again), or else its error (the knob's at that value,
// relative to the light: QualityKnob::for_error) within kSeamless of every wave's so far. Where the
// error is small a wave may then take any value within kMaxStep, where it is large only a near one:
// values 18x apart at --budget 1.2 on the default scene (errors of 5% and more) put smooth tiles
// beside stippled ones, while 4x at a tolerance of 0.001 (errors of 0.1% and 0.3%) is invisible
// even with the levels stretched (docs/BENCHMARKS_HISTORY.md).
constexpr size_t kFreeWaves = 2;
constexpr double kSmallStep = 1.4;
constexpr double kSeamless = 0.01;

// The error the knob's for_error maps to `value` (it is monotonic), or NaN without a mapping.
double error_at(const integrator::QualityKnob& knob, double value) {
  if (!knob.for_error) return NAN;
  double lo = std::log(1e-7), hi = std::log(10.0);
  const bool rising = knob.for_error(1e-3) < knob.for_error(1e-2);
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2;
    if ((knob.for_error(std::exp(mid)) < value) == rising)
      lo = mid;
    else
      hi = mid;
  }
  return std::exp((lo + hi) / 2);
}

}  // namespace

std::vector<size_t> budget_wave_ends(size_t tiles) {
  std::vector<size_t> ends;
  for (double share : {1.0 / 32, 1.0 / 16, 0.125, 0.25, 0.5, 0.75, 0.875}) {
    const size_t end = size_t(std::llround(share * double(tiles)));
    if (end >= (ends.empty() ? 0 : ends.back()) + kMinWaveTiles && tiles >= end + kMinWaveTiles)
      ends.push_back(end);
  }
  ends.push_back(tiles);
  return ends;
}

BudgetWaves::BudgetWaves(const integrator::QualityKnob& knob, double budget, uint64_t image_pixels,
                         double first, std::vector<Trial> trials, uint64_t pilot_pixels)
    : knob_(knob),
      budget_(budget),
      image_pixels_(image_pixels),
      pilot_pixels_(pilot_pixels),
      value_(first) {
  std::sort(trials.begin(), trials.end(),
            [](const Trial& a, const Trial& b) { return a.value < b.value; });
  for (const Trial& t : trials)
    if (t.value > 0 && t.tests_per_pixel > 0 && (trials_.empty() || t.value > trials_.back().value))
      trials_.push_back(t);
}

double BudgetWaves::pilot_cost(double value) const {
  if (trials_.empty()) return 0;
  if (trials_.size() == 1)
    return trials_[0].tests_per_pixel * std::pow(value / trials_[0].value, knob_.tests_exponent);
  // The segment that holds the value, else the end one; beyond the ends its exponent of the
  // knob's sign, from a quarter to three times the knob's (a flat end would say nothing).
  size_t k = 1;
  while (k + 1 < trials_.size() && value > trials_[k].value) ++k;
  const Trial &a = trials_[k - 1], &b = trials_[k];
  double exponent = std::log(b.tests_per_pixel / a.tests_per_pixel) / std::log(b.value / a.value);
  if (value < trials_.front().value || value > trials_.back().value) {
    const double prior = knob_.tests_exponent;
    const double mag = exponent * prior > 0 ? std::fabs(exponent) : std::fabs(prior);
    exponent = std::copysign(std::clamp(mag, std::fabs(prior) / 4, std::fabs(prior) * 3), prior);
  }
  return a.tests_per_pixel * std::pow(value / a.value, exponent);
}

void BudgetWaves::record(uint64_t pixels, uint64_t tests) {
  waves_.push_back({value_, pixels, tests});
  // The image's cost over the pilot's, as the waves so far measured it: the geometric mean of
  // their ratios (measured over the pilot's curve) and the pilot's own (1), weighted by their
  // pixels, so that the first small waves move it only as far as they weigh against the pilot.
  // Geometric, not a ratio of sums: where a few tiles cost several times the rest (the bunny's
  // self-shadowed facets under a line light), a wave that holds them made the ratio of sums
  // take the image for dearer than it was, the waves after it went coarse, and the last ones
  // reached the knob's finest value with a tenth of the budget unspent (docs/BENCHMARKS_HISTORY.md).
  double log_ratios = 0, weight = double(pilot_pixels_);
  uint64_t done_pixels = 0, done_tests = 0;
  for (const Wave& w : waves_) {
    const double expected = pilot_cost(w.value) * double(w.pixels);
    if (expected > 0 && w.tests > 0) {
      log_ratios += double(w.pixels) * std::log(double(w.tests) / expected);
      weight += double(w.pixels);
    }
    done_pixels += w.pixels, done_tests += w.tests;
  }
  if (done_pixels >= image_pixels_ || !(weight > 0)) return;
  const double factor = std::exp(log_ratios / weight);
  // What is left of the budget, per pixel that is left, in the pilot's tests.
  const double want = (budget_ * double(image_pixels_) - double(done_tests)) /
                      double(image_pixels_ - done_pixels) / factor;
  // The value within a step (and, after the free waves, a small one or one whose error is
  // within kSeamless of every wave's) whose pilot cost is closest to it; of equals, the nearest.
  double least_error = INFINITY, most_error = -INFINITY;
  for (const Wave& w : waves_) {
    const double e = error_at(knob_, w.value);
    least_error = std::min(least_error, e), most_error = std::max(most_error, e);
  }
  const double lo = std::max(knob_.min, value_ / kMaxStep),
               hi = std::min(knob_.max, value_ * kMaxStep);
  double best = value_, best_miss = INFINITY;
  for (int i = 0; i <= kSearchSteps; ++i) {
    const double v = lo * std::pow(hi / lo, double(i) / kSearchSteps);
    if (waves_.size() >= kFreeWaves && std::fabs(std::log(v / value_)) > std::log(kSmallStep)) {
      const double e = error_at(knob_, v);  // a bisection: only for the steps that need it
      if (std::max(most_error, e) - std::min(least_error, e) > kSeamless) continue;
    }
    const double cost = pilot_cost(v);
    const double miss = want > 0 ? std::fabs(std::log(cost / want)) : cost;
    const bool nearer = std::fabs(std::log(v / value_)) < std::fabs(std::log(best / value_));
    if (miss < best_miss - 1e-9 || (miss < best_miss + 1e-9 && nearer)) best = v, best_miss = miss;
  }
  value_ = knob_.integer ? std::max(std::round(best), knob_.min) : best;
}

}  // namespace penumbra::renderer
