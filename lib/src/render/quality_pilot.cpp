#include "quality_pilot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "../integrator/sampler.h"

namespace penumbra::renderer {
namespace {

constexpr int kMaxTrials = 4;
constexpr size_t kTilesPerCell = 64, kMinCells = 16, kMaxShare = 16;  // at most 1/16 of the tiles
constexpr double kErrorTolerance = 0.12;
// A budget's pilot needs only a start: the render's waves make up its misjudgement
// (budget_waves.h), so it keeps its first layer of tiles and stops within 10%.
constexpr double kTestsTolerance = 0.1;
// After the last trial: the closest trial within this, else the value the last two point to.
constexpr double kCloseEnough = 0.25;
// Else a trial under the target error, down to this share of it.
constexpr double kMeetsTarget = 0.5;
constexpr size_t kWantedPenumbraPixels = 1000;
constexpr double kWantedErrorPrecision = 0.12;
// Fewer penumbra pixels than this in the whole pilot: no error to measure.
constexpr size_t kMinPenumbraPixels = 16;
// The reference is this many times more accurate than the trial it was made for.
constexpr double kReferenceGain = 3;
// Another scramble for the reference: its errors must not repeat the trials'.
constexpr uint64_t kReferenceSeed = 0x5851f42d4c957f2dull;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// Appends b's rows below a's (same width and channels).
void append_rows(Image& a, const Image& b) {
  if (a.channels.empty()) {
    a = b;
    return;
  }
  for (ImageChannel& c : a.channels) {
    const std::vector<float>& more = b.at(c.name).values;
    c.values.insert(c.values.end(), more.begin(), more.end());
  }
  a.height += b.height;
}

bool in_penumbra(float alpha, float fraction) {
  return alpha > 0 && fraction > 0.01f && fraction < 0.99f;
}

// The pilot's state: its tiles, their pixels, and the trials so far.
class Search {
 public:
  Search(const integrator::QualityKnob& knob, const PilotRender& render, int width, int height,
         QualityChoice& choice)
      : knob_(knob), render_(render), width_(width), height_(height), choice_(choice) {
    tiles_x_ = (width + kPilotTile - 1) / kPilotTile;
    tiles_y_ = (height + kPilotTile - 1) / kPilotTile;
    add_layer();
  }

  double clamp(double v) const {
    v = std::clamp(v, knob_.min, knob_.max);
    return knob_.integer ? std::round(v) : v;
  }

  // v moved for `ratio` of the measured quantity (error or tests) with the local exponent, at
  // most a factor 8 a step.
  double step(double v, double ratio, double exponent) const {
    return clamp(v * std::clamp(std::pow(ratio, 1 / exponent), 1.0 / 8, 8.0));
  }

  // The local exponent from two trials where they tell one: of the knob's sign, between a
  // quarter and three times the knob's; else the knob's.
  static double exponent(double value_a, double value_b, double measured_a, double measured_b,
                         double prior) {
    if (value_a == value_b || !(measured_a > 0) || !(measured_b > 0) || measured_a == measured_b)
      return prior;
    const double e = std::log(measured_b / measured_a) / std::log(value_b / value_a);
    if (e * prior <= 0) return prior;
    const double mag = std::clamp(std::fabs(e), std::fabs(prior) / 4, std::fabs(prior) * 3);
    return prior > 0 ? mag : -mag;
  }

  // Another stratified layer of tiles (none already taken); false when the pilot may not grow.
  bool add_layer() {
    const size_t total = size_t(tiles_x_) * size_t(tiles_y_);
    if (!tiles_.empty() && tiles_.size() * kMaxShare >= total) return false;
    std::set<size_t> taken(tiles_.begin(), tiles_.end());
    const size_t before = tiles_.size();
    for (size_t t : pilot_tiles(width_, height_, layers_++))
      if (taken.insert(t).second) tiles_.push_back(t);
    for (size_t k = before; k < tiles_.size(); ++k) {
      const int x0 = int(tiles_[k] % size_t(tiles_x_)) * kPilotTile;
      const int y0 = int(tiles_[k] / size_t(tiles_x_)) * kPilotTile;
      pixels_.push_back(uint64_t(std::min(kPilotTile, width_ - x0)) *
                        uint64_t(std::min(kPilotTile, height_ - y0)));
    }
    return tiles_.size() > before;
  }

  // Renders tiles [from, end) at `value`; their tests are counted as the pilot's.
  PilotImage render(double value, uint64_t seed, bool reference = false, size_t from = 0) {
    const std::vector<size_t> some(tiles_.begin() + std::ptrdiff_t(from), tiles_.end());
    PilotImage p = render_(value, seed, reference, some);
    for (uint64_t t : p.tile_tests) choice_.pilot_tests += t;
    return p;
  }

  // Renders the tiles added since `image` was rendered, and appends them to it.
  void extend(PilotImage& image, double value, uint64_t seed, bool reference = false) {
    const size_t have = image.tile_tests.size();
    if (have == tiles_.size()) return;
    PilotImage more = render(value, seed, reference, have);
    append_rows(image.image, more.image);
    image.tile_tests.insert(image.tile_tests.end(), more.tile_tests.begin(), more.tile_tests.end());
  }

  uint64_t pixels() const {
    uint64_t n = 0;
    for (uint64_t p : pixels_) n += p;
    return n;
  }
  double tests_per_pixel(const PilotImage& p) const {
    uint64_t tests = 0;
    for (uint64_t t : p.tile_tests) tests += t;
    return double(tests) / double(std::max<uint64_t>(1, pixels()));
  }
  void finish() {
    choice_.tiles = tiles_.size();
    choice_.pixels = pixels();
  }

 private:
  const integrator::QualityKnob& knob_;
  const PilotRender& render_;
  int width_, height_, tiles_x_ = 0, tiles_y_ = 0, layers_ = 0;
  std::vector<size_t> tiles_;
  std::vector<uint64_t> pixels_;
  QualityChoice& choice_;
};

// What a trial measured: the error or the tests per pixel at a value.
struct Point {
  double value, measured;
};

// The trial whose measure is closest to `target` (in ratio), or none.
const Point* closest_to(const std::vector<Point>& points, double target) {
  const Point* best = nullptr;
  for (const Point& p : points)
    if (p.measured > 0 && (!best || std::fabs(std::log(p.measured / target)) <
                                        std::fabs(std::log(best->measured / target))))
      best = &p;
  return best;
}

// The next value to try for `target`: between the closest points on either side of it (in
// log-log), else stepped from the closest point with the exponent of the closest two (or the
// knob's), at most a factor 8 a step.
double next_value(const std::vector<Point>& points, double target, double prior,
                  const Search& search) {
  const Point *below = nullptr, *above = nullptr, *closest = closest_to(points, target);
  for (const Point& p : points) {
    if (!(p.measured > 0)) continue;
    if (p.measured <= target && (!below || p.measured > below->measured)) below = &p;
    if (p.measured >= target && (!above || p.measured < above->measured)) above = &p;
  }
  if (!closest) return search.clamp(points.back().value * 8);
  if (below && above && below->value != above->value) {
    if (below->measured == above->measured) return std::sqrt(below->value * above->value);
    const double t =
        std::log(target / below->measured) / std::log(above->measured / below->measured);
    return search.clamp(below->value * std::pow(above->value / below->value, t));
  }
  // One side only: the exponent from the closest and the next closest in value.
  const Point* second = nullptr;
  for (const Point& p : points)
    if (&p != closest && p.measured > 0 &&
        (!second || std::fabs(std::log(p.value / closest->value)) <
                        std::fabs(std::log(second->value / closest->value))))
      second = &p;
  const double exponent = second ? Search::exponent(second->value, closest->value, second->measured,
                                                    closest->measured, prior)
                                 : prior;
  return search.step(closest->value, target / closest->measured, exponent);
}

// After the last trial, none within the tolerance: the trial closest to the target when within
// `close` of it; else, when `below` is given, the closest trial under the target and above
// `below` times it (a target error: a measured value that meets it over a guess); else
// `untried`, the value the trials point to (predicted: -1, unmeasured).
void settle(const std::vector<Point>& points, double target, double close, double untried,
            QualityChoice& c, double below = 0) {
  const Point* best = closest_to(points, target);
  const Point* under = nullptr;
  for (const Point& p : points)
    if (below > 0 && p.measured < target && p.measured >= below * target &&
        (!under || p.measured > under->measured))
      under = &p;
  if (best && std::fabs(best->measured / target - 1) <= close)
    c.value = best->value, c.predicted = best->measured;
  else if (under)
    c.value = under->value, c.predicted = under->measured;
  else
    c.value = untried, c.predicted = -1;
}

// Out of reach at the finest setting (the target error under every trial's): said, and the
// coarsest trial whose error is within kErrorTolerance of the lowest measured is taken. Where
// the measured error stops falling (the grille's at 0.85% from a tolerance of 0.002 to 1e-4,
// the reference's own floor) a finer value costs many times the tests for nothing the pilot
// can see.
void out_of_reach_at_finest(const integrator::QualityKnob& knob, const std::vector<Point>& points,
                            double target, QualityChoice& c) {
  double lowest = INFINITY;
  for (const Point& p : points)
    if (p.measured > 0) lowest = std::min(lowest, p.measured);
  if (!(lowest < INFINITY)) return;
  c.warnings.push_back("the target error " + number(target) +
                       " is out of reach: finer settings measure about " + number(lowest));
  for (const Point& p : points) {
    const bool cheaper = (p.value - c.value) * knob.tests_exponent < 0;
    if (p.measured > 0 && p.measured <= lowest * (1 + kErrorTolerance) && cheaper)
      c.value = p.value, c.predicted = p.measured;
  }
}

// Whether the measured error has stopped falling above the target: a trial that cost at least
// twice another's tests measured within kErrorTolerance of it. Where the error follows the knob
// (about the tests' -2 power on the bench), twice the tests buy a fall of three quarters; where
// it stalls (the grille's fallback at 0.85% from a tolerance of 0.0017 to 1e-4), the search
// would go on to the finest value for nothing the pilot can see.
bool error_stalled(const std::vector<Point>& points, const std::vector<PilotTrial>& trials,
                   double target) {
  auto tests = [&](double value) {
    for (const PilotTrial& t : trials)
      if (t.value == value && t.error >= 0) return t.tests_per_pixel;
    return 0.0;
  };
  for (const Point& fine : points)
    for (const Point& coarse : points)
      if (fine.measured > target && coarse.measured > 0 &&
          tests(fine.value) >= 2 * tests(coarse.value) && tests(coarse.value) > 0 &&
          fine.measured >= (1 - kErrorTolerance) * coarse.measured)
        return true;
  return false;
}

void choose_for_budget(const integrator::QualityKnob& knob, const QualityGoal& goal, Search& search,
                       uint64_t seed, QualityChoice& c) {
  const double target = goal.value;
  std::vector<Point> points;
  double v = search.clamp(knob.tests_exponent < 0 ? INFINITY : -INFINITY);  // the coarsest
  for (int k = 0; k < kMaxTrials; ++k) {
    const PilotImage p = search.render(v, seed);
    const PilotTrial t{v, search.tests_per_pixel(p), -1};
    c.trials.push_back(t);
    points.push_back({v, t.tests_per_pixel});
    c.value = v, c.predicted = t.tests_per_pixel;
    if (std::fabs(t.tests_per_pixel / target - 1) <= kTestsTolerance) return;
    // The first trial is the coarsest setting, the cheapest one: a budget below its cost is out
    // of reach at once (the office's tests hardly fall with the knob: four trials once learnt
    // it, and the pilot cost more than the render), and one above it is bracketed from below.
    if (k == 0 && t.tests_per_pixel < target) {
      v = search.clamp(knob.start);
      if (v != points.back().value) continue;
    }
    const double next = next_value(points, target, knob.tests_exponent, search);
    if (next == v) {
      c.warnings.push_back("the budget of " + number(target) +
                           " tests per pixel is out of reach: the render costs about " +
                           number(t.tests_per_pixel) + " at the " +
                           (target < t.tests_per_pixel ? "coarsest" : "finest") + " setting");
      return;
    }
    v = next;
  }
  settle(points, target, kCloseEnough, v, c);
}

// The target error's references and trials, measured against the current reference.
class ErrorSearch {
  struct Trial {
    double value;
    PilotImage image;
    double measured;
  };

 public:
  ErrorSearch(const integrator::QualityKnob& knob, Search& search, uint64_t seed, QualityChoice& c)
      : knob_(knob), search_(search), seed_(seed), c_(c) {}

  // The reference for trials about `value`; false when the pilot holds no penumbra.
  bool make_reference(double value, bool grow) {
    ref_value_ = search_.clamp(value * std::pow(1 / kReferenceGain, 1 / knob_.error_exponent));
    ref_ = search_.render(ref_value_, seed_ ^ kReferenceSeed, true);
    while (grow && penumbra() < kWantedPenumbraPixels && search_.add_layer())
      search_.extend(ref_, ref_value_, seed_ ^ kReferenceSeed, true);
    c_.trials.push_back({ref_value_, search_.tests_per_pixel(ref_), -1});
    ref_error_ = -1;
    // Trials made against an earlier reference are measured again against this one.
    for (Trial& t : trials_) {
      search_.extend(t.image, t.value, seed_);
      t.measured = measure(t.image);
    }
    return penumbra() >= kMinPenumbraPixels;
  }
  size_t penumbra() const {
    const std::vector<float>& f = ref_.image.at("visibility.fraction").values;
    const std::vector<float>& a = ref_.image.at("A").values;
    size_t n = 0;
    for (size_t i = 0; i < f.size(); ++i) n += in_penumbra(a[i], f[i]);
    return n;
  }
  // Whether the reference can judge errors at `value`: still about kReferenceGain times finer.
  bool reference_judges(double value) const {
    return std::pow(ref_value_ / value, knob_.error_exponent) <= 1.5 / kReferenceGain;
  }

  // A trial at `value`: its error, less the reference's part. The first decides the pilot's
  // size: grown until the error is known to kWantedErrorPrecision.
  PilotTrial trial(double value) {
    Trial t{value, search_.render(value, seed_), 0};
    double precision = 0;
    t.measured = measure(t.image, &precision);
    while (trials_.empty() && precision > kWantedErrorPrecision && search_.add_layer()) {
      search_.extend(ref_, ref_value_, seed_ ^ kReferenceSeed, true);
      search_.extend(t.image, value, seed_);
      t.measured = measure(t.image, &precision);
    }
    PilotTrial out{value, search_.tests_per_pixel(t.image), error_of(t)};
    trials_.push_back(std::move(t));
    return out;
  }
  double error_of(const Trial& t) {
    // Trial and reference err independently, so the difference holds both; the reference's
    // share is the knob's exponent's, judged from the first trial against it.
    if (ref_error_ < 0) {
      const double share = std::pow(ref_value_ / t.value, knob_.error_exponent);
      ref_error_ = t.measured / std::sqrt(1 + share * share) * share;
    }
    return std::sqrt(std::max(t.measured * t.measured - ref_error_ * ref_error_,
                              0.25 * t.measured * t.measured));
  }
  double reference_error() const { return ref_error_; }
  // Every trial's error against the current reference.
  std::vector<Point> remeasured() {
    std::vector<Point> points;
    for (const Trial& t : trials_) points.push_back({t.value, error_of(t)});
    return points;
  }

 private:
  // The relative RMSE over the reference's penumbra, as compare_images measures it: the root
  // of the squared differences' sum over the reference's squares' sum. With `precision`, its
  // relative standard error, from the tiles' sums (the ratio's linearisation, neighbouring
  // strata's differences for the variance).
  double measure(const PilotImage& p, double* precision = nullptr) const {
    const size_t tile = size_t(kPilotTile) * kPilotTile, n = p.tile_tests.size();
    const std::vector<float>& f = ref_.image.at("visibility.fraction").values;
    const std::vector<float>& alpha = ref_.image.at("A").values;
    std::vector<double> d2(n, 0), r2(n, 0);
    for (const char* name : {"R", "G", "B"}) {
      const std::vector<float>& a = p.image.at(name).values;
      const std::vector<float>& b = ref_.image.at(name).values;
      for (size_t i = 0; i < a.size(); ++i)
        if (in_penumbra(alpha[i], f[i])) {
          const double d = double(a[i]) - b[i];
          d2[i / tile] += d * d;
          r2[i / tile] += double(b[i]) * b[i];
        }
    }
    double sum_d = 0, sum_r = 0;
    for (size_t k = 0; k < n; ++k) sum_d += d2[k], sum_r += r2[k];
    if (!(sum_r > 0)) return 0;
    const double ratio = sum_d / sum_r;
    if (precision) {
      double sum = 0;
      for (size_t k = 1; k < n; ++k) {
        const double e = (d2[k] - ratio * r2[k]) - (d2[k - 1] - ratio * r2[k - 1]);
        sum += e * e;
      }
      // var(ratio) ~ n var(d - ratio r) / (sum r)^2; the root's relative error is half.
      const double var = n > 1 ? sum / (2.0 * double(n - 1)) * double(n) / (sum_r * sum_r) : 0;
      *precision = ratio > 0 ? 0.5 * std::sqrt(var) / ratio : 0;
    }
    return std::sqrt(ratio);
  }

  const integrator::QualityKnob& knob_;
  Search& search_;
  uint64_t seed_;
  QualityChoice& c_;
  PilotImage ref_;
  double ref_value_ = 0, ref_error_ = -1;
  std::vector<Trial> trials_;
};

void choose_for_error(const integrator::QualityKnob& knob, const QualityGoal& goal, Search& search,
                      uint64_t seed, QualityChoice& c) {
  const double E = goal.value, prior = knob.error_exponent;
  double v = search.clamp(knob.for_error(E));
  c.value = v;
  ErrorSearch errors(knob, search, seed, c);
  if (!errors.make_reference(v, true)) {
    c.warnings.push_back("the pilot found no penumbra to measure (" +
                         std::to_string(errors.penumbra()) +
                         " pixels): the render takes the first value for the target error, "
                         "unmeasured");
    return;
  }
  bool refined = false;
  std::vector<Point> points;
  for (int k = 0; k < kMaxTrials; ++k) {
    PilotTrial t = errors.trial(v);
    c.trials.push_back(t);
    points.push_back({v, t.error});
    c.value = v, c.predicted = t.error;
    if (std::fabs(t.error / E - 1) <= kErrorTolerance || !(t.error > 0)) return;
    double next = next_value(points, E, prior, search);
    if (!refined && !errors.reference_judges(next)) {
      // Finer than the reference can judge: a finer one, against which the trials so far are
      // measured again.
      refined = true;
      errors.make_reference(next, false);
      points = errors.remeasured();
      c.predicted = points.back().measured;
      if (std::fabs(points.back().measured / E - 1) <= kErrorTolerance) return;
      next = next_value(points, E, prior, search);
    }
    if (E < c.predicted && error_stalled(points, c.trials, E))
      return out_of_reach_at_finest(knob, points, E, c);
    if (next == v) {
      if (E < c.predicted)
        out_of_reach_at_finest(knob, points, E, c);
      else
        c.warnings.push_back("the target error " + number(E) + " is out of reach: about " +
                             number(c.predicted) + " at the coarsest setting");
      return;
    }
    v = next;
  }
  // (The error can step where the initial patches change: a tried value over an untried one.)
  settle(points, E, kCloseEnough, v, c, kMeetsTarget);
  // The trials point past the finest value, none met the target: out of reach, as above.
  // (Within a few percent of the finest: the trials' local exponent rarely lands on it.)
  const double finest = knob.tests_exponent < 0 ? knob.min : knob.max;
  if (c.predicted < 0 && std::fabs(std::log(c.value / finest)) < 0.1 &&
      std::all_of(points.begin(), points.end(), [&](const Point& p) { return p.measured > E; })) {
    out_of_reach_at_finest(knob, points, E, c);
    return;
  }
  if (c.predicted > 0 && c.predicted < 2 * errors.reference_error())
    c.warnings.push_back("the target error " + number(E) +
                         " is close to what the pilot's reference can tell (about " +
                         number(errors.reference_error()) + ")");
}

}  // namespace

std::vector<size_t> pilot_tiles(int width, int height, int layer) {
  const int tiles_x = (width + kPilotTile - 1) / kPilotTile;
  const int tiles_y = (height + kPilotTile - 1) / kPilotTile;
  const size_t total = size_t(tiles_x) * size_t(tiles_y);
  const size_t wanted = std::min(total, std::max(kMinCells, total / kTilesPerCell));
  // A grid of cells as square as the image allows, one tile from each at a place a hash of the
  // cell and layer picks (not a fixed corner, which would repeat a pattern of the image).
  const int sx =
      std::clamp(int(std::lround(std::sqrt(double(wanted) * tiles_x / tiles_y))), 1, tiles_x);
  const int sy = std::clamp(int((wanted + size_t(sx) - 1) / size_t(sx)), 1, tiles_y);
  std::vector<size_t> tiles;
  for (int cy = 0; cy < sy; ++cy)
    for (int cx = 0; cx < sx; ++cx) {
      const int x0 = cx * tiles_x / sx, x1 = (cx + 1) * tiles_x / sx;
      const int y0 = cy * tiles_y / sy, y1 = (cy + 1) * tiles_y / sy;
      if (x1 <= x0 || y1 <= y0) continue;
      const uint64_t h = integrator::mix64((uint64_t(layer) << 40) ^
                                           (uint64_t(cy) * 0x9e3779b97f4a7c15ull + uint64_t(cx)));
      const int x = x0 + int(h % uint64_t(x1 - x0)), y = y0 + int((h >> 32) % uint64_t(y1 - y0));
      tiles.push_back(size_t(y) * size_t(tiles_x) + size_t(x));
    }
  return tiles;
}

QualityChoice choose_quality(const integrator::QualityKnob& knob, const QualityGoal& goal,
                             const PilotRender& render, uint64_t seed, int width, int height) {
  QualityChoice choice;
  Search search(knob, render, width, height, choice);
  if (goal.kind == QualityGoal::Kind::budget)
    choose_for_budget(knob, goal, search, seed, choice);
  else
    choose_for_error(knob, goal, search, seed, choice);
  search.finish();
  return choice;
}

}  // namespace penumbra::renderer
