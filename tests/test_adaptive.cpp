// The adaptive integrator's own promises: exact where nothing occludes, switches that change
// cost but not the answer, a noise measure with known values, and convergence to the reference
// where its corners would miss thin occluders.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "ground_scene.h"
#include "integrator/adaptive_params.h"
#include "integrator/direct_light_estimator.h"
#include "penumbra/error.h"
#include "penumbra/irradiance.h"
#include "penumbra/metrics.h"
#include "penumbra/parameters.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

using test::ground_point;
constexpr float kAlbedo = test::kGroundAlbedo;

Scene ground_scene(const Light& light, std::vector<TriangleMesh> occluders = {}) {
  return test::ground_scene(light, std::move(occluders), 60, 48, 32);
}

const RectLight kRect{{-0.5f, 3, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}};
const LinearLight kLine{{-0.5f, 3, 0}, {0.5f, 3, 0}, {4, 4, 4}};
const PolygonLight kTriangle{{{-0.5f, 3, -0.5f}, {0.5f, 3, 0}, {-0.5f, 3, 0.5f}}, {4, 4, 4}};

// Bars along z at height 1, `width` wide every `period`: the grille of the benchmark, smaller.
std::vector<TriangleMesh> grille(float width, float period) {
  std::vector<TriangleMesh> bars;
  for (float x = -1.2f; x < 1.2f; x += period)
    bars.push_back(make_quad_mesh({x, 1, -2}, {0, 0, 4}, {width, 0, 0}));
  return bars;
}

RenderResult render_with(const Scene& scene, const std::function<void(IntegratorSettings&)>& edit,
                         int threads = 0) {
  RenderParams p;
  p.settings.type = "adaptive";
  edit(p.settings);
  p.threads = threads;
  return render(scene, p);
}

double rmse(const Image& a, const Image& b) {
  return compare_images(a, b).rmse;
}

}  // namespace

TEST_CASE("with nothing in the way the adaptive estimate is the closed form, exactly",
          "[adaptive]") {
  for (const Light& light : {Light(kRect), Light(kLine), Light(kTriangle)}) {
    INFO(light_type_name(light));
    const Scene scene = ground_scene(light);
    const RenderResult r = render_with(scene, [](IntegratorSettings&) {});
    for (int y = 0; y < scene.camera.height; y += 3)
      for (int x = 0; x < scene.camera.width; x += 3) {
        const Vec3 p = ground_point(scene.camera, x, y);
        const float expected = kAlbedo / float(kPi) * unoccluded_irradiance(light, p, {0, 1, 0}).x;
        const float got = r.image.at("R").values[size_t(y * scene.camera.width + x)];
        CHECK(got == Approx(expected).epsilon(1e-5));
      }
    // Nothing was mixed: no patch was split and no fallback taken.
    CHECK(r.stats.counter("subdivisions") == 0);
    CHECK(r.stats.counter("complex_points") == 0);
  }
}

TEST_CASE("the noise measure reads one discontinuity per bisection as 1/3", "[adaptive]") {
  // A straight edge over a line light: every level's mixed segment splits in two, three samples
  // with one change between them. One point at a time, so no other point's patches count.
  const Scene scene = ground_scene(kLine, {test::half_plane_occluder()});
  const RenderResult r = render_with(scene, [](IntegratorSettings& s) {
    s.set("packets", false);
    s.set("blocks", "off");
    s.set("complex_samples", 0);
  });
  const auto& noise = r.image.at("visibility.noise").values;
  const auto& fraction = r.image.at("visibility.fraction").values;
  int penumbra = 0;
  for (size_t i = 0; i < noise.size(); ++i) {
    if (fraction[i] <= 0.02f || fraction[i] >= 0.98f) continue;
    ++penumbra;
    // The initial level has one change in ten samples (0.1); the bisections one in three.
    CHECK(noise[i] == Approx(1.0f / 3.0f));
  }
  CHECK(penumbra > 10);
  for (size_t i = 0; i < noise.size(); ++i)
    if (fraction[i] >= 1.0f || fraction[i] <= 0.0f) CHECK(noise[i] == 0.0f);
}

TEST_CASE("packets, blocks and boundary-value illumination change the cost, not the answer",
          "[adaptive]") {
  for (const Light& light : {Light(kRect), Light(kLine)}) {
    INFO(light_type_name(light));
    const Scene scene = ground_scene(light, {test::half_plane_occluder()});
    const RenderResult base = render_with(scene, [](IntegratorSettings&) {});
    const float lit =
        *std::max_element(base.image.at("R").values.begin(), base.image.at("R").values.end());
    struct Switch {
      const char* name;
      std::function<void(IntegratorSettings&)> edit;
    };
    const Switch switches[] = {
        {"packets off", [](auto& s) { s.set("packets", false); }},
        {"blocks off", [](auto& s) { s.set("blocks", "off"); }},
        {"blocks 16", [](auto& s) { s.set("blocks", 16); }},
        {"boundary value on", [](auto& s) { s.set("boundary_value", true); }},
        {"ring inference off", [](auto& s) { s.set("ring_inference", false); }}};
    for (const Switch& sw : switches) {
      INFO(sw.name);
      const RenderResult other = render_with(scene, sw.edit);
      const auto &a = base.image.at("R").values, &b = other.image.at("R").values;
      double worst = 0, mean = 0;
      for (size_t i = 0; i < a.size(); ++i) {
        worst = std::max(worst, double(std::fabs(a[i] - b[i])));
        mean += std::fabs(a[i] - b[i]) / a.size();
      }
      // Per pixel within the tolerance the half-plane test allows the defaults (6% of the lit
      // value); on average within 1%.
      CHECK(worst <= 0.06 * lit);
      CHECK(mean <= 0.01 * lit);
    }
  }
}

namespace {

// The same render with shaft culling off and on.
struct OffOn {
  RenderResult off, on;
};
OffOn shafts_off_and_on(const Scene& scene, RenderParams p) {
  p.settings.set("shaft_culling", "off");
  RenderResult off = render(scene, p);
  p.settings.set("shaft_culling", "on");
  return {std::move(off), render(scene, p)};
}

void check_same_pixels(const OffOn& r, std::initializer_list<const char*> channels) {
  for (const char* c : channels) {
    INFO(c);
    CHECK(r.on.image.at(c).values == r.off.image.at(c).values);
  }
}

}  // namespace

TEST_CASE("shaft culling proves lit blocks without rays and changes no pixel",
          "[adaptive][shaft]") {
  // The bunny on its ground plane: most of the ground is lit, some of it by shafts that graze
  // the bunny; the bunny shadows itself.
  const Scene scene = load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj");
  RenderParams p;
  p.width = 96, p.height = 72;
  const OffOn r = shafts_off_and_on(scene, p);
  const RenderResult& on = r.on;
  CHECK(on.stats.counter("shaft_tests") > 0);
  CHECK(on.stats.counter("proven_lit_points") > uint64_t(p.width.value() * *p.height) / 4);
  CHECK(on.stats.visibility_tests < r.off.stats.visibility_tests);
  // A proof gives what tracing gives where every ray is unblocked: the same closed form.
  check_same_pixels(r, {"R", "G", "B", "A", "visibility.fraction"});
  // And where geometry is in the way, nothing is proven: a tile-size change changes nothing.
  p.settings.set("shaft_culling", true);
  p.tile_size = 64;
  const RenderResult big_tiles = render(scene, p);
  CHECK(big_tiles.image.at("visibility.tests").values == on.image.at("visibility.tests").values);
}

TEST_CASE("shafts down to single points miss no small occluder and prove most lit points",
          "[adaptive][shaft]") {
  // 400 pebbles under a small light: shadows smaller than a 4x4 block, next to lit ground.
  const Scene scene = load_scene(PENUMBRA_TEST_DATA_DIR "/scenes/bench/pebbles-small-light.json");
  RenderParams p;
  p.width = 128, p.height = 128;
  p.pixel_samples = 1;
  const OffOn r = shafts_off_and_on(scene, p);
  const RenderResult& on = r.on;
  check_same_pixels(r, {"R", "G", "B", "visibility.fraction"});
  // Most points are lit; shafts prove most of them, and the tests fall by more than half.
  CHECK(on.stats.counter("proven_lit_points") > uint64_t(p.width.value() * *p.height) / 2);
  CHECK(2 * on.stats.visibility_tests < r.off.stats.visibility_tests);
  // The same counts from other tiles and threads.
  p.settings.set("shaft_culling", "on");
  p.tile_size = 96, p.threads = 1;
  const RenderResult other = render(scene, p);
  CHECK(other.stats.visibility_tests == on.stats.visibility_tests);
  CHECK(other.stats.counter("proven_lit_points") == on.stats.counter("proven_lit_points"));
}

TEST_CASE("point by point, shafts try a block's corners first and its inner points where they pay",
          "[adaptive][shaft]") {
  // A bunny and a teapot under a line light: wide penumbrae, where a 4x4 block's points can
  // rarely be proven one by one; and the pebbles, whose shadows are smaller than a block.
  for (const char* name : {"bunny-teapot-linear", "pebbles-small-light"}) {
    INFO(name);
    const Scene scene =
        load_scene(std::string(PENUMBRA_TEST_DATA_DIR "/scenes/bench/") + name + ".json");
    RenderParams p;
    p.width = 256, p.height = 256;
    p.pixel_samples = 1;
    p.settings.set("shaft_culling", "on");
    const RenderResult points = render(scene, p);
    p.settings.set("shaft_smallest", 4);
    const RenderResult blocks = render(scene, p);
    // The points' own shafts, and what they proved: each proof costs a few (trying every point
    // of the bunny's blocks: 8.1 a proof).
    const uint64_t point_shafts =
        points.stats.counter("shaft_tests") - blocks.stats.counter("shaft_tests");
    const uint64_t proven = points.stats.counter("proven_by_point");
    INFO(point_shafts << " point shafts, " << proven << " points proven");
    CHECK(proven > 0);
    CHECK(point_shafts < 5 * proven);
    CHECK(blocks.stats.counter("proven_by_point") == 0);
    CHECK(points.image.at("R").values == blocks.image.at("R").values);
  }
}

TEST_CASE("more shaft effort proves more of a self-shadowing mesh lit and changes no pixel",
          "[adaptive][shaft]") {
  // The 11k dragon under a tube and a triangle: its own body crowds every region's shaft.
  const Scene scene =
      load_scene(PENUMBRA_TEST_DATA_DIR "/scenes/bench/dragon-small-two-lights.json");
  RenderParams p;
  p.width = 128, p.height = 128;
  p.pixel_samples = 1;
  p.settings.set("shaft_culling", "on");
  const RenderResult least = render(scene, p);
  CHECK(test::used_parameter(least.stats, "shaft_effort") == "1");  // by time, without a budget
  p.settings.set("shaft_effort", 16);
  const RenderResult most = render(scene, p);
  INFO(least.stats.counter("proven_lit_points")
       << " -> " << most.stats.counter("proven_lit_points"));
  CHECK(most.stats.counter("proven_lit_points") > least.stats.counter("proven_lit_points"));
  CHECK(most.stats.visibility_tests < least.stats.visibility_tests);
  CHECK(most.stats.counter("shaft_tests") > least.stats.counter("shaft_tests"));
  for (const char* c : {"R", "G", "B", "visibility.fraction"}) {
    INFO(c);
    CHECK(most.image.at(c).values == least.image.at(c).values);
  }
  // A budget counts tests: it searches hardest unless told otherwise.
  RenderParams b;
  b.width = 128, b.height = 128;
  b.pixel_samples = 1;
  b.settings.goal = QualityGoal{QualityGoal::Kind::budget, 8, "--budget"};
  CHECK(test::used_parameter(render(scene, b).stats, "shaft_effort") == "16");
}

TEST_CASE("with many lights, proofs leave every other point's packet as it was",
          "[adaptive][shaft]") {
  // 16 tubes over pillars: the light selection opens some lights per point; a proven point
  // rides in its packet without rays, so its neighbours' pivots, seeds and splits are unchanged.
  const Scene scene = load_scene(PENUMBRA_TEST_DATA_DIR "/scenes/many-lights/grid-16.json");
  RenderParams p;
  p.width = 96, p.height = 96;
  p.pixel_samples = 1;
  const OffOn r = shafts_off_and_on(scene, p);
  CHECK(r.on.stats.counter("proven_by_point") + r.on.stats.counter("proven_by_4x4") > 0);
  CHECK(r.on.stats.visibility_tests < r.off.stats.visibility_tests);
  check_same_pixels(r, {"R", "G", "B", "visibility.fraction"});
}

TEST_CASE("shaft culling is on by default wherever its tree's build pays", "[adaptive][shaft]") {
  using integrator::AdaptiveParams;
  CHECK(AdaptiveParams::shafts_pay(26, 1 << 20, 1));  // however few the triangles
  CHECK(AdaptiveParams::shafts_pay(3000, 1 << 20, 1));
  CHECK_FALSE(AdaptiveParams::shafts_pay(871000, 384 * 384, 1));  // the tree outweighs
  CHECK(AdaptiveParams::shafts_pay(871000, 384 * 384, 4));        // shared by four lights
  CHECK(AdaptiveParams::shafts_pay(871000, 1 << 20, 1));
  // The choice made is the one the statistics report; a scene file's true still means on.
  const Scene pebbles =
      load_scene(PENUMBRA_TEST_DATA_DIR "/scenes/bench/pebbles-small-light.json");  // 32k
  RenderParams p;
  p.pixel_samples = 1;
  p.width = 192, p.height = 192;
  CHECK(test::used_parameter(render(pebbles, p).stats, "shaft_culling") == "on");
  p.width = 64, p.height = 64;  // 2 x 4096 pixels < 32k triangles
  CHECK(test::used_parameter(render(pebbles, p).stats, "shaft_culling") == "off");
  const Scene bunny = load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj");  // 3.7k
  p.width = 192, p.height = 192;
  CHECK(test::used_parameter(render(bunny, p).stats, "shaft_culling") == "on");
  p.width = 32, p.height = 32;  // 2 x 1024 pixels < 3.7k triangles
  CHECK(test::used_parameter(render(bunny, p).stats, "shaft_culling") == "off");
  p.settings.set("shaft_culling", true);
  CHECK(test::used_parameter(render(bunny, p).stats, "shaft_culling") == "on");
}

TEST_CASE("the guard's probes take rays only where they can contradict a patch", "[adaptive]") {
  // Every 4x4 packet solved (no block classification), so both renders probe the same packets
  // from the same initial patches. Tolerance mode checks its leaves against every probe; at the
  // default's depth floor a probe in a patch whose corners disagree for the pivot can
  // contradict nothing and is not traced.
  const Scene scene = load_scene(PENUMBRA_TEST_DATA_DIR "/scenes/bench/bunny-teapot-linear.json");
  RenderParams p;
  p.width = 96, p.height = 96;
  p.pixel_samples = 1;
  p.settings.set("blocks", "off");
  const RenderResult depth = render(scene, p);
  p.settings.set("split_tolerance", 1.0 / 144);
  p.settings.set("initial_patches", 9);
  const RenderResult tolerance = render(scene, p);
  const uint64_t some = depth.stats.counter("tests_probes"),
                 every = tolerance.stats.counter("tests_probes");
  INFO(some << " probe rays at the depth floor, " << every << " in tolerance mode");
  CHECK(some > 0);
  CHECK(some < every);
}

namespace {

// The bunny on its ground plane under one light (no sky: the light's tests alone), and a
// brute-force reference of 2048 samples at width x height.
struct BunnyAndReference {
  Scene scene;
  RenderParams params;  // the reference's size and camera samples
  Image reference;
};
BunnyAndReference bunny_and_reference(DefaultLight light, int width, int height) {
  SceneLoadOptions o;
  o.default_light = light;
  o.sky = Vec3{0, 0, 0};
  BunnyAndReference b{load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj", o), {}, {}};
  b.params.width = width, b.params.height = height;
  b.params.pixel_samples = 1;
  b.params.settings.type = "brute";
  b.params.settings.set("light_samples", 2048);
  b.reference = render(b.scene, b.params).image;
  return b;
}

}  // namespace

TEST_CASE("edge inference spends rays only where a lane's own corners disagree", "[adaptive]") {
  // The bunny on its ground plane under its rect light, and the same with a line light.
  for (DefaultLight light : {DefaultLight::rect, DefaultLight::linear}) {
    INFO(int(light));
    const auto [scene, p, reference] = bunny_and_reference(light, 96, 72);
    auto run = [&](bool inference, int depth, int from = 1) {
      RenderParams q = p;
      q.settings = IntegratorSettings{};
      q.settings.type = "adaptive";
      q.settings.set("edge_inference", inference);
      q.settings.set("edge_inference_depth", from);
      q.settings.set("max_depth", depth);
      return render(scene, q);
    };
    const RenderResult plain = run(false, 4), inferred = run(true, 4), deeper = run(true, 8),
                       from_third = run(true, 4, 3);
    const double e_plain = rmse(plain.image, reference),
                 e_inferred = rmse(inferred.image, reference),
                 e_deeper = rmse(deeper.image, reference),
                 e_third = rmse(from_third.image, reference);
    INFO("errors: plain " << e_plain << ", inferred " << e_inferred << ", deeper " << e_deeper
                          << ", from the third split " << e_third << "; tests "
                          << plain.stats.visibility_tests << " / "
                          << inferred.stats.visibility_tests << " / "
                          << from_third.stats.visibility_tests);
    CHECK(inferred.stats.visibility_tests < plain.stats.visibility_tests * 9 / 10);
    CHECK(inferred.stats.counter("tests_split") < plain.stats.counter("tests_split"));
    // More error: neighbours no longer refine a lane that agreed with itself (measured 1.4x on
    // the rect light, 2.8x on the line); refining still lowers it.
    CHECK(e_inferred < 4 * e_plain);
    CHECK(e_deeper < e_inferred);
    // From the third split on (the default), where a patch's edges are short: between the two
    // in tests, and about the error of none.
    CHECK(from_third.stats.visibility_tests < plain.stats.visibility_tests);
    CHECK(from_third.stats.visibility_tests > inferred.stats.visibility_tests);
    CHECK(e_third < 1.15 * e_plain);
    CHECK(e_third < e_inferred);
  }
  // The default is the third; a tolerance (a quality goal's) takes the last two bisections it
  // reaches (1e-3: 1/(9 * 2^7), the sixth on), unless it is given.
  const integrator::AdaptiveParams defaults;
  CHECK(defaults.edge_inference);
  CHECK(defaults.edge_inference_depth == 3);
  const Scene scene = load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj");
  RenderParams q;
  q.width = 32, q.height = 24;
  q.settings.type = "adaptive";
  CHECK(test::used_parameter(render(scene, q).stats, "edge_inference") == "on");
  CHECK(integrator::AdaptiveParams::tolerance_inference_depth(1.0 / 144) == 3);
  q.settings.set("split_tolerance", 1e-3);
  const RenderStats fine = render(scene, q).stats;
  CHECK(test::used_parameter(fine, "edge_inference") == "on");
  CHECK(test::used_parameter(fine, "edge_inference_depth") == "6");
  q.settings.set("edge_inference_depth", 2);
  CHECK(test::used_parameter(render(scene, q).stats, "edge_inference_depth") == "2");
  q.settings.set("edge_inference", false);
  CHECK(test::used_parameter(render(scene, q).stats, "edge_inference") == "off");
}

TEST_CASE("a block's interior takes from its perimeter what every perimeter point saw alike",
          "[adaptive]") {
  // The bunny on its ground plane under its rect light, and under a line light: penumbrae on
  // smooth surfaces, where block classification cannot decide a light for a whole interior.
  for (DefaultLight light : {DefaultLight::rect, DefaultLight::linear}) {
    INFO(int(light));
    const auto [scene, p, reference] = bunny_and_reference(light, 128, 96);
    auto run = [&](bool ring) {
      RenderParams q = p;
      q.settings = IntegratorSettings{};
      q.settings.type = "adaptive";
      q.settings.set("ring_inference", ring);
      return render(scene, q);
    };
    const RenderResult off = run(false), on = run(true);
    const double e_off = rmse(off.image, reference), e_on = rmse(on.image, reference);
    INFO("errors: off " << e_off << ", on " << e_on << "; tests " << off.stats.visibility_tests
                        << " / " << on.stats.visibility_tests << ", inferred "
                        << on.stats.counter("ring_inferred"));
    CHECK(off.stats.counter("ring_inferred") == 0);
    CHECK(on.stats.counter("ring_inferred") > 0);
    // Each inferred sample is a ray less (up to the horizon's, which count as lit either way):
    // 3-4% at this size (at 1024x1024 on the bench's scenes 11-24%, docs/BENCHMARKS_HISTORY.md).
    CHECK(on.stats.visibility_tests < off.stats.visibility_tests * 98 / 100);
    CHECK(on.stats.visibility_tests + on.stats.counter("ring_inferred") >=
          off.stats.visibility_tests * 98 / 100);
    // The same error, within a few percent.
    CHECK(e_on < 1.05 * e_off);
  }
  CHECK(integrator::AdaptiveParams{}.ring_inference);
}

TEST_CASE("on a grille of thin bars the adaptive estimate converges to the reference",
          "[adaptive]") {
  // Bars 0.04 wide every 0.12 halfway to the light: their shadows on the light are narrower
  // than the initial patches, so corners alone miss them (a bias no threshold removes).
  const Scene scene = ground_scene(kRect, grille(0.04f, 0.12f));
  RenderParams ref;
  ref.settings.type = "brute";
  ref.settings.set("light_samples", 1024);
  const Image reference = render(scene, ref).image;
  ref.settings.seed = 99;
  // The reference's own noise: two independent references differ by sqrt(2) times it. (The
  // corner estimate's error halves every second bisection, so reaching a 4096-sample
  // reference's floor would take depth 14; 1024 samples keep the test quick.)
  const double floor = rmse(render(scene, ref).image, reference) / std::sqrt(2.0);

  const double unguarded =
      rmse(render_with(scene, [](auto& s) { s.set("complex_samples", 0); }).image, reference);
  auto error_with = [&](int initial, int depth, double noise, int fallback) {
    return rmse(render_with(scene,
                            [&](IntegratorSettings& s) {
                              s.set("initial_patches", initial);
                              s.set("max_depth", depth);
                              s.set("noise_threshold", noise);
                              s.set("complex_samples", fallback);
                            })
                    .image,
                reference);
  };
  const double defaults = error_with(9, 4, 0.5, 64);
  const double tighter = error_with(9, 6, 0.25, 512);
  // Initial patches finer than the bars' shadows: corners can no longer miss them.
  const double tightest = error_with(144, 12, 0.25, 4096);
  INFO("floor " << floor << ", unguarded " << unguarded << ", defaults " << defaults << ", tighter "
                << tighter << ", tightest " << tightest);
  CHECK(unguarded > 3 * defaults);  // the guard removes the missed-occluder bias
  CHECK(tighter <= defaults * 1.05);
  CHECK(tightest <= tighter * 1.05);
  CHECK(tightest <= 2.0 * floor);  // down to the reference's own noise

  // The fallback is seeded per pixel: threads and tiles do not change the image.
  const RenderResult one = render_with(
      scene, [](auto&) {}, 1);
  RenderParams two;
  two.settings.type = "adaptive";
  two.threads = 2;
  two.tile_size = 8;
  const RenderResult other = render(scene, two);
  CHECK(one.image.at("R").values == other.image.at("R").values);
  CHECK(one.stats.counter("complex_points") > 0);
  CHECK(one.stats.counter("complex_points") == other.stats.counter("complex_points"));
}

TEST_CASE("in tolerance mode the thin-occluder fallback follows the tolerance to the finest",
          "[adaptive]") {
  using P = integrator::AdaptiveParams;
  // Over the knob's whole range: a finer tolerance never takes fewer samples, and the finest
  // still more than twice it (capped lower, a budget near the finest could not be spent).
  const integrator::Integrator* adaptive = integrator::find_integrator("adaptive");
  REQUIRE(adaptive);
  CHECK(adaptive->quality.min == P::kFinestTolerance);
  int previous = 0;
  for (double t = 0.02; t >= P::kFinestTolerance * 0.999; t /= 1.25) {
    const int n = P::tolerance_fallback_samples(t);
    CHECK(n >= previous);
    previous = n;
  }
  CHECK(P::tolerance_fallback_samples(P::kFinestTolerance) == P::kMaxFallbackSamples);
  CHECK(P::tolerance_fallback_samples(2 * P::kFinestTolerance) == P::kMaxFallbackSamples / 2);
  CHECK(P::tolerance_fallback_samples(P::kFinestTolerance / 10) == P::kMaxFallbackSamples);

  // A render takes them (the grille sends packets to the fallback), and an expert may set as
  // many, not more.
  const Scene scene = ground_scene(kRect, grille(0.04f, 0.12f));
  const RenderResult fine = render_with(scene, [](auto& s) { s.set("split_tolerance", 1.2e-4); });
  CHECK(test::used_parameter(fine.stats, "complex_samples") == "16672");  // 100 * 0.02 / 1.2e-4
  CHECK(fine.stats.counter("complex_points") > 0);
  CHECK_NOTHROW(
      render_with(scene, [](auto& s) { s.set("complex_samples", P::kMaxFallbackSamples); }));
  CHECK_THROWS_AS(
      render_with(scene, [](auto& s) { s.set("complex_samples", P::kMaxFallbackSamples + 1); }),
      InputError);
}

TEST_CASE("leaf dither turns a straight shadow edge's bands into unbiased noise", "[adaptive]") {
  // The half-plane x < 0 at height 1 under the rect: a ground point at x sees the part of the
  // light with light x >= -2x, a rectangle, so every pixel has an exact answer. Without dither
  // a mixed leaf's share is its corners' quarter steps, the same along the edge (image columns):
  // bands. With it each point's own sample makes the error its own.
  const Scene scene = ground_scene(kRect, {test::half_plane_occluder()});
  const Camera& cam = scene.camera;
  std::vector<double> exact(size_t(cam.width) * size_t(cam.height));
  std::vector<bool> penumbra(exact.size());
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Vec3 p = ground_point(cam, x, y);
      const float x0 = std::clamp(-2 * p.x, -0.5f, 0.5f);
      const RectLight visible{{x0, 3, -0.5f}, {0.5f - x0, 0, 0}, {0, 0, 1}, kRect.radiance};
      const size_t i = size_t(y * cam.width + x);
      exact[i] = x0 < 0.5f ? kAlbedo / kPi * rect_irradiance(visible, p, {0, 1, 0}).x : 0.0;
      penumbra[i] = p.x > -0.24f && p.x < 0.24f;
    }
  struct Errors {
    double rmse, bias, along_edge;  // along_edge: correlation of vertically adjacent errors
  };
  auto errors = [&](bool dither) {
    const RenderResult r = render_with(scene, [&](auto& s) {
      s.set("leaf_dither", dither);
      s.set("exact_first", "off");  // the half-plane would be solved exactly, with no leaves
    });
    const auto& got = r.image.at("R").values;
    double se = 0, sum = 0, n = 0, cov = 0, var = 0;
    for (int y = 0; y + 1 < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const size_t i = size_t(y * cam.width + x), below = i + size_t(cam.width);
        if (!penumbra[i]) continue;
        const double e = got[i] - exact[i], e2 = got[below] - exact[below];
        se += e * e, sum += e, n += 1, cov += e * e2, var += e * e;
      }
    CHECK((dither ? r.stats.counter("tests_dither") > 0 : r.stats.counter("tests_dither") == 0));
    return Errors{std::sqrt(se / n), sum / n, cov / var};
  };
  const double lit = kAlbedo / kPi * rect_irradiance(kRect, {0, 0, 0}, {0, 1, 0}).x;
  const Errors off = errors(false), on = errors(true);
  INFO("off: rmse " << off.rmse / lit << " bias " << off.bias / lit << " correlation "
                    << off.along_edge << "; on: rmse " << on.rmse / lit << " bias " << on.bias / lit
                    << " correlation " << on.along_edge);
  // Measured at 60x48: off, 2.3% of the lit value and a correlation of 1.00 (every column one
  // value); on, 0.64% and -0.04, the mean error 0.016%.
  CHECK(off.along_edge > 0.8);
  CHECK(on.along_edge < 0.3);
  CHECK(std::fabs(on.bias) < 0.002 * lit);
  CHECK(on.rmse < off.rmse);
  CHECK(integrator::AdaptiveParams{}.leaf_dither);
}
