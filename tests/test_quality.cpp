// Quality as the one knob: the pilot's search (render/quality_pilot.h) on a made-up knob whose
// error and cost are known exactly, then --target-error and --budget on a real scene against a
// brute-force reference, and how a goal given wrongly is said.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "ground_scene.h"
#include "integrator/sampler.h"
#include "penumbra/error.h"
#include "penumbra/metrics.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "render/budget_waves.h"
#include "render/quality_pilot.h"
#include "test_util.h"

using namespace penumbra;

namespace {

// A knob whose trial at value v has relative error kScale * v^0.75 on every pixel (half of the
// pixels in the penumbra), in independent noise per seed, and costs kCost * v^-0.35 tests a
// pixel, more in some tiles than others.
constexpr double kScale = 0.5, kCost = 10;

integrator::QualityKnob made_up_knob() {
  return {"tolerance", 1e-4, 1, 0.75, -0.35, 0.01, [](double e) { return e; }, false, {}};
}

double true_error(double v) {
  return kScale * std::pow(v, 0.75);
}

renderer::PilotImage made_up_trial(double v, uint64_t seed, bool,
                                   const std::vector<size_t>& tiles) {
  constexpr int T = renderer::kPilotTile;
  renderer::PilotImage p;
  p.image = Image(T, T * int(tiles.size()));
  auto& R = p.image.add_channel("R").values;
  auto& G = p.image.add_channel("G").values;
  auto& B = p.image.add_channel("B").values;
  p.image.add_channel("A", 1.0f);
  auto& fraction = p.image.add_channel("visibility.fraction", 1.0f).values;
  for (size_t i = 0; i < R.size(); ++i) {
    // Errors of +-e on a pixel value of 1: an RMS of e, in a pattern the seed scrambles.
    const uint64_t h = integrator::mix64(seed * 0x9e3779b97f4a7c15ull + i);
    const float e = float(true_error(v)) * ((h & 1) ? 1.0f : -1.0f);
    R[i] = G[i] = B[i] = 1 + e;
    if (i % 2 == 0) fraction[i] = 0.5f;
  }
  for (size_t k = 0; k < tiles.size(); ++k)
    p.tile_tests.push_back(
        uint64_t(kCost * std::pow(v, -0.35) * T * T * (1 + 0.5 * double(tiles[k] % 3))));
  return p;
}

RenderParams adaptive_with(const std::function<void(IntegratorSettings&)>& edit) {
  RenderParams p;
  p.settings.type = "adaptive";
  p.pixel_samples = 1;
  edit(p.settings);
  return p;
}

QualityGoal goal(QualityGoal::Kind kind, double value) {
  return {kind, value, kind == QualityGoal::Kind::budget ? "--budget" : "--target-error"};
}

double penumbra_error(const Image& image, const Image& reference) {
  const ImageMetrics m =
      compare_images(image, reference, &reference.at("visibility.fraction").values);
  return m.penumbra_relative_rmse.value();
}

}  // namespace

TEST_CASE("the pilot finds the value of a known knob that reaches the target error", "[quality]") {
  const integrator::QualityKnob knob = made_up_knob();
  for (double E : {0.003, 0.01, 0.05}) {
    const renderer::QualityChoice c = renderer::choose_quality(
        knob, goal(QualityGoal::Kind::target_error, E), made_up_trial, 7, 1024, 1024);
    INFO("target " << E << ": value " << c.value << ", its error " << true_error(c.value)
                   << ", trials " << c.trials.size());
    CHECK(std::fabs(true_error(c.value) / E - 1) < 0.1);
    CHECK(c.warnings.empty());
    // A 64th of the tiles (16 of 1024), the made-up image being all penumbra.
    CHECK(c.tiles == 16);
    CHECK(c.trials.size() <= 5);  // the reference and at most four trials
  }
}

TEST_CASE("a target error between two steps of the error takes a measured value under it",
          "[quality]") {
  // The error triples at v = 0.05 (from 0.053 to 0.158): 0.08 is reached by no value. The
  // value chosen is a trial's, whose error is under the target, not a guess between the steps.
  auto stepped_error = [](double v) { return v < 0.05 ? v : v * std::pow(3.0, 1 / 0.75); };
  auto stepped_trial = [&](double v, uint64_t seed, bool reference,
                           const std::vector<size_t>& tiles) {
    return made_up_trial(stepped_error(v), seed, reference, tiles);
  };
  const renderer::QualityChoice c = renderer::choose_quality(
      made_up_knob(), goal(QualityGoal::Kind::target_error, 0.08), stepped_trial, 7, 1024, 1024);
  const double error = true_error(stepped_error(c.value));
  INFO("value " << c.value << ", its error " << error << ", predicted " << c.predicted);
  CHECK(error < 0.08);
  CHECK(error > 0.04);
  CHECK(c.predicted > 0);  // measured
  bool tried = false;
  for (const renderer::PilotTrial& t : c.trials) tried = tried || t.value == c.value;
  CHECK(tried);
}

TEST_CASE("a target error under the error's floor takes the cheapest value as good as the finest",
          "[quality]") {
  // The error stops falling at 0.008 (as a pilot's reference limits what it can see): 0.002
  // is out of reach, and values finer than where the floor begins only cost more.
  constexpr double kFloor = 0.008;
  auto floored_error = [](double v) { return std::hypot(true_error(v), kFloor); };
  auto floored_trial = [&](double v, uint64_t seed, bool reference,
                           const std::vector<size_t>& tiles) {
    // made_up_trial's error is true_error of its value: the value whose error is the floored.
    return made_up_trial(std::pow(floored_error(v) / kScale, 1 / 0.75), seed, reference, tiles);
  };
  const integrator::QualityKnob knob = made_up_knob();
  const renderer::QualityChoice c = renderer::choose_quality(
      knob, goal(QualityGoal::Kind::target_error, 0.002), floored_trial, 7, 1024, 1024);
  INFO("value " << c.value << ", its error " << floored_error(c.value) << ", predicted "
                << c.predicted << ", trials " << c.trials.size());
  REQUIRE(c.warnings.size() >= 1);
  CHECK(c.warnings[0].find("out of reach") != std::string::npos);
  bool finest_tried = false, chosen_tried = false;
  for (const renderer::PilotTrial& t : c.trials) {
    finest_tried = finest_tried || t.value == knob.min;
    chosen_tried = chosen_tried || t.value == c.value;
  }
  CHECK(finest_tried);             // it looked
  CHECK(chosen_tried);             // and took a measured value
  CHECK(c.value >= 2 * knob.min);  // not the finest, which costs more for the same error
  CHECK(floored_error(c.value) <= 1.25 * floored_error(knob.min));  // about as good
}

TEST_CASE("the pilot finds the value that spends a budget", "[quality]") {
  const integrator::QualityKnob knob = made_up_knob();
  for (double budget : {20.0, 40.0, 80.0}) {
    const renderer::QualityChoice c = renderer::choose_quality(
        knob, goal(QualityGoal::Kind::budget, budget), made_up_trial, 7, 1024, 1024);
    // The whole image at the chosen value, by the made-up cost: tiles cost 1, 1.5 and 2 times
    // the base in turn, 1.5 on average.
    const double render = kCost * std::pow(c.value, -0.35) * 1.5;
    INFO("budget " << budget << ": value " << c.value << ", render " << render << ", pilot tiles "
                   << c.tiles << ", trials " << c.trials.size());
    CHECK(std::fabs(render / budget - 1) < 0.15);  // the render's waves do the rest
    CHECK(c.warnings.empty());
    CHECK(c.tiles == 16);  // its first layer only
  }
  // Out of reach: the coarsest value costs kCost * 1.5 = 15 tests a pixel.
  const renderer::QualityChoice c = renderer::choose_quality(
      knob, goal(QualityGoal::Kind::budget, 5), made_up_trial, 7, 1024, 1024);
  CHECK(c.value == knob.max);
  REQUIRE(c.warnings.size() == 1);
  CHECK(c.warnings[0].find("out of reach") != std::string::npos);
}

TEST_CASE("a budget's waves end at growing stretches of the tiles, the last at all of them",
          "[quality]") {
  for (size_t tiles : {size_t(1), size_t(7), size_t(8), size_t(24), size_t(64), size_t(100),
                       size_t(4096), size_t(4099)}) {
    const std::vector<size_t> ends = renderer::budget_wave_ends(tiles);
    INFO(tiles << " tiles");
    REQUIRE(!ends.empty());
    CHECK(ends.back() == tiles);
    CHECK(ends.front() > 0);
    for (size_t k = 1; k < ends.size(); ++k) CHECK(ends[k] > ends[k - 1]);
    // Waves of at least 16 tiles; the last at most a quarter of the image, when there are
    // waves.
    for (size_t k = 0; k < ends.size(); ++k)
      if (ends.size() > 1) CHECK(ends[k] - (k ? ends[k - 1] : 0) >= 16);
    if (ends.size() > 1) CHECK(4 * (ends.back() - ends[ends.size() - 2]) <= tiles + 3);
  }
  // Enough tiles: the last wave is an eighth of them, as its misjudgement is what remains.
  CHECK(renderer::budget_wave_ends(4096).size() == 8);
  CHECK(renderer::budget_wave_ends(4096) ==
        std::vector<size_t>{128, 256, 512, 1024, 2048, 3072, 3584, 4096});
  CHECK(renderer::budget_wave_ends(4096).front() == 128);
  CHECK(renderer::budget_wave_ends(7).size() == 1);
  CHECK(renderer::budget_wave_ends(31).size() == 1);  // waves of at least 16 tiles
  CHECK(renderer::budget_wave_ends(64) == std::vector<size_t>{16, 32, 48, 64});
}

TEST_CASE("a budget's waves correct the pilot's misjudged cost", "[quality]") {
  // Tests per pixel of a wave: 10 v^-0.35 times the waves' own factor (tiles differ), while
  // the pilot measured 0.7 of it: the first wave overspends; the rest must make up for it. The
  // knob's errors are small here (a value of 0.2 is 0.2% of the light), so the waves may take
  // any value they need (the test below holds them where the errors are large).
  integrator::QualityKnob knob = made_up_knob();
  knob.for_error = [](double e) { return 100 * e; };
  const double budget = 12;
  const uint64_t image = 1 << 20, wave_pixels[] = {1 << 17, 1 << 17, 1 << 18, 1 << 18, 1 << 18};
  const double factor[] = {1.0, 1.1, 0.95, 1.05, 1.0};
  const double first = std::pow(0.7 * 10 / budget, 1 / 0.35);  // spends 12 by the pilot's reckoning
  auto pilot = [&](double exponent, std::vector<double> values) {
    std::vector<renderer::BudgetWaves::Trial> trials;
    for (double v : values)
      trials.push_back({v, 0.7 * 10 * std::pow(v / first, exponent) * std::pow(first, -0.35)});
    return trials;
  };
  struct Case {
    const char* what;
    std::vector<renderer::BudgetWaves::Trial> trials;
    double within;
  };
  const std::vector<Case> cases = {
      {"three trials of the true shape", pilot(-0.35, {first / 4, first, first * 4}), 0.02},
      {"one trial, the knob's exponent", pilot(-0.35, {first}), 0.02},
      {"trials of a wrong shape", pilot(-0.6, {first / 3, first, first * 3}), 0.06},
      {"a flat pilot", pilot(0, {first / 2, first}), 0.06}};
  for (const Case& c : cases) {
    renderer::BudgetWaves waves(knob, budget, image, first, c.trials, 16 * 1024);
    uint64_t tests = 0;
    for (int k = 0; k < 5; ++k) {
      const double rate = factor[k] * kCost * std::pow(waves.value(), -0.35);
      const uint64_t t = uint64_t(rate * double(wave_pixels[k]));
      tests += t;
      waves.record(wave_pixels[k], t);
    }
    const double spent = double(tests) / double(image);
    INFO(c.what << ": " << spent << " tests/px for " << budget);
    CHECK(std::fabs(spent / budget - 1) < c.within);
    REQUIRE(waves.waves().size() == 5);
    CHECK(waves.waves()[0].value == first);
    CHECK(waves.waves()[1].value > first);  // coarser after overspending
  }
  // Overspent beyond recovery: the next wave takes the cheapest step allowed, within the knob.
  renderer::BudgetWaves waves(knob, 1, image, 0.5, {{0.5, 2}}, 16 * 1024);
  waves.record(1 << 19, uint64_t(4) << 20);
  CHECK(waves.value() == knob.max);
  // An integer knob's values stay integers.
  integrator::QualityKnob samples = knob;
  samples.min = 1, samples.max = 4096, samples.integer = true, samples.tests_exponent = 1;
  renderer::BudgetWaves integer(samples, 50, image, 64, {{32, 32}, {64, 64}}, 16 * 1024);
  integer.record(1 << 18, uint64_t(70) << 18);
  CHECK(integer.value() == std::round(integer.value()));
  CHECK(integer.value() < 64);
  // Near the knob's finest value (where it costs 251 a pixel, 201 on most tiles): the second
  // wave holds a few tiles that cost 3x the rest. Taking the image for as dear as a ratio of
  // sums says, the waves after it went coarse and the last ones reached the finest value with
  // 8% of the budget unspent; the geometric mean of the waves' ratios spends it within 4%.
  {
    const double near_finest = 180;
    const double wave_factor[] = {1.0, 3.0, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8};
    const double shares[] = {1.0 / 32, 1.0 / 32, 1.0 / 16, 0.125, 0.25, 0.25, 0.125, 0.125};
    const double start = std::pow(kCost / near_finest, 1 / 0.35);
    renderer::BudgetWaves dear(knob, near_finest, image, start,
                               {{start, kCost * std::pow(start, -0.35)}}, 16 * 1024);
    double spent = 0;
    for (int k = 0; k < 8; ++k) {
      const uint64_t pixels = uint64_t(shares[k] * double(image));
      const double t = wave_factor[k] * kCost * std::pow(dear.value(), -0.35) * double(pixels);
      spent += t;
      if (k < 7) dear.record(pixels, uint64_t(t));
    }
    INFO(spent / double(image) << " tests/px for " << near_finest);
    CHECK(std::fabs(spent / double(image) / near_finest - 1) < 0.04);
  }
  // A pilot that saw the whole image outweighs a first wave of a 32nd of it that cost 0.4 of
  // what the pilot said (a few cheap tiles): the next value moves a little, not 4x.
  renderer::BudgetWaves pooled(knob, 10, image, 0.1, {{0.1, 10}}, image);
  pooled.record(image / 32, uint64_t(4) * (image / 32));
  CHECK(pooled.value() < 0.1);  // finer, to spend more
  CHECK(pooled.value() > 0.1 / 1.5);
}

TEST_CASE("a budget's waves show no tiles: where the error is large their values stay close",
          "[quality]") {
  // The pilot took the image for 3x dearer than it is, at a coarse value (errors of 5% and
  // less, by the knob's mapping): after the two free waves, each next value is within 1.4 of
  // the last, so that tiles of different waves, side by side, do not differ in error by more
  // than the eye takes for noise. At a fine value (errors near 0.1%) the same misjudgement may
  // be made up in larger steps: the errors differ by less than 1% of the light.
  const integrator::QualityKnob knob = made_up_knob();
  const uint64_t image = 1 << 20;
  for (double start : {0.05, 0.001}) {
    const double pilot_cost = kCost * std::pow(start, -0.35);
    renderer::BudgetWaves waves(knob, pilot_cost, image, start, {{start, pilot_cost}}, 16 * 1024);
    const double shares[] = {1.0 / 32, 1.0 / 32, 1.0 / 16, 0.125, 0.25, 0.25, 0.125};
    double largest_later_step = 1, least = start, most = start;
    for (int k = 0; k < 7; ++k) {
      const double before = waves.value();
      const uint64_t pixels = uint64_t(shares[k] * double(image));
      waves.record(pixels, uint64_t(kCost * std::pow(before, -0.35) / 3 * double(pixels)));
      if (k >= 1)
        largest_later_step =
            std::max({largest_later_step, waves.value() / before, before / waves.value()});
      least = std::min(least, waves.value()), most = std::max(most, waves.value());
    }
    INFO("start " << start << ": values " << least << " to " << most);
    CHECK(least < start / 2);  // finer, to spend the budget the pilot thought too small
    if (start == 0.05) {
      CHECK(largest_later_step <= 1.4 + 1e-9);
    } else {
      CHECK(largest_later_step > 2);  // free to go far: the errors stay within 1%
      CHECK(most - least < 0.01 + 1e-9);
    }
  }
}

TEST_CASE("the pilot's tiles are spread over the image, one from each cell of a grid",
          "[quality]") {
  // 32 x 32 tiles of a 1024 x 1024 image: 16 cells of 8 x 8 tiles, one tile in each.
  const std::vector<size_t> tiles = renderer::pilot_tiles(1024, 1024, 0);
  REQUIRE(tiles.size() == 16);
  std::set<size_t> cells;
  for (size_t t : tiles) cells.insert((t / 32) / 8 * 4 + (t % 32) / 8);
  CHECK(cells.size() == 16);
  // Another layer takes other tiles.
  const std::vector<size_t> more = renderer::pilot_tiles(1024, 1024, 1);
  size_t shared = 0;
  for (size_t t : more) shared += std::count(tiles.begin(), tiles.end(), t);
  CHECK(shared < 4);
  // A small image: every tile.
  CHECK(renderer::pilot_tiles(100, 60, 0).size() == 8);
}

TEST_CASE("a target error is reached on a real penumbra", "[quality]") {
  // A wall's edge and a box over the ground under a rect light: penumbrae of one edge, and of
  // two crossing near the box's corners.
  const Scene scene =
      test::ground_scene(RectLight{{-0.5f, 3, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}},
                         {make_quad_mesh({-10, 1, -10}, {0, 0, 20}, {9.6f, 0, 0}),
                          make_quad_mesh({0.2f, 0.8f, -0.3f}, {0, 0, 0.4f}, {0.5f, 0, 0})},
                         60, 128, 96);
  RenderParams ref;
  ref.settings.type = "brute";
  ref.settings.set("light_samples", 4096);
  ref.settings.seed = 1234;
  ref.pixel_samples = 1;
  const Image reference = render(scene, ref).image;

  double last_error = 1, last_tests = 0;
  for (double E : {0.05, 0.02}) {
    const RenderResult r = render(scene, adaptive_with([&](IntegratorSettings& s) {
                                    s.goal = goal(QualityGoal::Kind::target_error, E);
                                  }));
    REQUIRE(r.stats.pilot);
    const double error = penumbra_error(r.image, reference);
    INFO("target " << E << ": error " << error << ", split_tolerance " << r.stats.pilot->value
                   << ", pilot's estimate " << r.stats.pilot->predicted);
    CHECK(error > 0.6 * E);
    CHECK(error < 1.4 * E);
    CHECK(error < last_error);
    CHECK(r.stats.visibility_tests > last_tests);
    last_error = error, last_tests = double(r.stats.visibility_tests);
    // The parameter it set is reported as the one used.
    bool reported = false;
    for (const auto& [key, value] : r.stats.parameters)
      if (key == "split_tolerance")
        reported = std::fabs(std::get<double>(value) - r.stats.pilot->value) < 1e-12;
    CHECK(reported);
  }
  // Brute force has a knob too: its light samples.
  RenderParams brute = adaptive_with(
      [](IntegratorSettings& s) { s.goal = goal(QualityGoal::Kind::target_error, 0.05); });
  brute.settings.type = "brute";
  const RenderResult b = render(scene, brute);
  REQUIRE(b.stats.pilot);
  CHECK(b.stats.pilot->parameter == "light_samples");
  const double error = penumbra_error(b.image, reference);
  CHECK(error > 0.6 * 0.05);
  CHECK(error < 1.4 * 0.05);
}

TEST_CASE("a budget is spent as asked, and the image does not depend on threads", "[quality]") {
  // 96 tiles of 32 pixels (a budget takes shafts, whose regions the tiles align to): 4 waves.
  constexpr int W = 384, H = 256;
  const Scene scene =
      test::ground_scene(RectLight{{-0.5f, 3, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}},
                         {test::half_plane_occluder()}, 60, W, H);
  for (double budget : {8.0, 16.0}) {
    RenderParams p = adaptive_with(
        [&](IntegratorSettings& s) { s.goal = goal(QualityGoal::Kind::budget, budget); });
    p.threads = 1;
    const RenderResult one = render(scene, p);
    p.threads = 3;
    const RenderResult three = render(scene, p);
    const double tests = double(one.stats.visibility_tests) / (double(W) * H);
    INFO("budget " << budget << ": " << tests << " tests/px, split_tolerance "
                   << one.stats.pilot->value);
    // Within the promised 10%: with four waves the last quarter's misjudgement stays (here the
    // cost steps between tolerances of 0.029 and 0.038, where a block's perimeter starts to
    // agree on its interior's samples: 8.56 for 8, 16.54 for 16; 7.72 and 16.70 before ring
    // inference). The bench's images have eight waves (docs/BENCHMARKS_HISTORY.md).
    CHECK(std::fabs(tests / budget - 1) < 0.10);
    CHECK(compare_images(one.image, three.image).max_error == 0);
    CHECK(one.stats.pilot->value == three.stats.pilot->value);
    // The waves: the first at the pilot's value, all of them together the render.
    const std::vector<QualityPilotStats::Wave>& waves = one.stats.pilot->waves;
    REQUIRE(waves.size() > 1);
    CHECK(waves.front().value == one.stats.pilot->value);
    uint64_t pixels = 0, wave_tests = 0;
    for (const QualityPilotStats::Wave& w : waves)
      pixels += w.pixels, wave_tests += w.visibility_tests;
    CHECK(pixels == uint64_t(W) * H);
    CHECK(wave_tests == one.stats.visibility_tests);
    CHECK(test::used_parameter(one.stats, "shaft_culling") == "on");
  }
}

TEST_CASE("a quality goal given wrongly is said, naming where", "[quality]") {
  const Scene scene = test::ground_scene(
      RectLight{{-0.5f, 3, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}}, {}, 60, 32, 32);
  // With the parameter it would set.
  RenderParams p = adaptive_with([](IntegratorSettings& s) {
    s.goal = goal(QualityGoal::Kind::target_error, 0.01);
    s.set("split_tolerance", 0.01, "", "--split-tolerance");
  });
  CHECK_THROWS_WITH(render(scene, p), Catch::Contains("--target-error") &&
                                          Catch::Contains("--split-tolerance") &&
                                          Catch::Contains("one of them"));
  // Out of range.
  p = adaptive_with(
      [](IntegratorSettings& s) { s.goal = goal(QualityGoal::Kind::target_error, 0); });
  CHECK_THROWS_WITH(render(scene, p),
                    Catch::Contains("--target-error") && Catch::Contains("out of range"));
  p = adaptive_with([](IntegratorSettings& s) { s.goal = goal(QualityGoal::Kind::budget, -3); });
  CHECK_THROWS_WITH(render(scene, p),
                    Catch::Contains("--budget") && Catch::Contains("out of range"));
  // A scene file with both.
  CHECK_THROWS_WITH(parse_json_scene(R"({"camera": {"position": [0, 1, 3], "look_at": [0, 0, 0]},
          "lights": [{"type": "rect", "corner": [-0.5, 2, -0.5], "edge_u": [1, 0, 0],
                      "edge_v": [0, 0, 1], "radiance": [1, 1, 1]}],
          "materials": {"grey": {"albedo": [0.5, 0.5, 0.5]}},
          "meshes": [{"quad": {"corner": [-1, 0, -1], "edge_u": [0, 0, 2], "edge_v": [2, 0, 0]},
                      "material": "grey"}],
          "integrator": {"target_error": 0.01, "budget": 10}})",
                                     "both.json", "."),
                    Catch::Contains("both.json") && Catch::Contains("/integrator/budget") &&
                        Catch::Contains("not both"));
  // A scene's goal: checked where it is read, and carried to the render with its place.
  const std::string scene_text = R"({"camera": {"position": [0, 1, 3], "look_at": [0, 0, 0]},
          "lights": [{"type": "rect", "corner": [-0.5, 2, -0.5], "edge_u": [1, 0, 0],
                      "edge_v": [0, 0, 1], "radiance": [1, 1, 1]}],
          "materials": {"grey": {"albedo": [0.5, 0.5, 0.5]}},
          "meshes": [{"quad": {"corner": [-1, 0, -1], "edge_u": [0, 0, 2], "edge_v": [2, 0, 0]},
                      "material": "grey"}],
          "integrator": {"target_error": ERROR}})";
  auto with_error = [&](const std::string& e) {
    std::string text = scene_text;
    text.replace(text.find("ERROR"), 5, e);
    return parse_json_scene(text, "goal.json", ".");
  };
  CHECK_THROWS_WITH(with_error("0.9"),
                    Catch::Contains("goal.json") && Catch::Contains("/integrator/target_error"));
  const Scene with_goal = with_error("0.02");
  REQUIRE(with_goal.integrator.goal);
  CHECK(with_goal.integrator.goal->value == 0.02);
  CHECK(with_goal.integrator.goal->origin == "goal.json: /integrator/target_error");
}

TEST_CASE("a pilot whose error stalls stops there, on a measured value", "[quality]") {
  // The grille's case: the error stops falling early (here at 0.03, from a value near 0.01),
  // far above the target. Twice the tests that buy no fall in the error end the search: the
  // pilot takes the cheapest trial as good as the best, measured, instead of going on to the
  // finest value (where the grille's fallback took 14x the tests for the same error).
  constexpr double kFloor = 0.03;
  auto floored_error = [](double v) { return std::hypot(true_error(v), kFloor); };
  auto floored_trial = [&](double v, uint64_t seed, bool reference,
                           const std::vector<size_t>& tiles) {
    renderer::PilotImage p =
        made_up_trial(std::pow(floored_error(v) / kScale, 1 / 0.75), seed, reference, tiles);
    // The cost follows the value, as the fallback's samples follow the tolerance.
    for (uint64_t& tests : p.tile_tests) tests = uint64_t(kCost / v * 1024);
    return p;
  };
  const integrator::QualityKnob knob = made_up_knob();
  const renderer::QualityChoice c = renderer::choose_quality(
      knob, goal(QualityGoal::Kind::target_error, 0.003), floored_trial, 7, 1024, 1024);
  INFO("value " << c.value << ", predicted " << c.predicted << ", trials " << c.trials.size());
  REQUIRE(c.warnings.size() >= 1);
  CHECK(c.warnings[0].find("out of reach") != std::string::npos);
  CHECK(c.predicted > 0);  // a measured value
  CHECK(c.value >= 10 * knob.min);
  CHECK(floored_error(c.value) <= 1.15 * kFloor);
  // It stopped at the stall: no trial (references aside) near the finest value, which would
  // cost 3x the tests of the finest tried.
  double finest_trial = 1;
  for (const renderer::PilotTrial& t : c.trials)
    if (t.error >= 0) finest_trial = std::min(finest_trial, t.value);
  CHECK(finest_trial > 3 * knob.min);
}
