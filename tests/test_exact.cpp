// Exact visibility (integrator/exact_visibility.h): against closed forms where the visible part
// is a known polygon, against Monte Carlo with rays tested here (not through Embree) where it
// is not, and the exact integrator and the adaptive one's exact fallback against brute force.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "integrator/exact_visibility.h"
#include "lights/light_model.h"
#include "penumbra/irradiance.h"
#include "penumbra/metrics.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

integrator::ShadingPoint point_at(Vec3 x, Vec3 n) {
  integrator::ShadingPoint p;
  p.valid = true;
  p.position = p.shadow_origin = p.horizon_point = x;
  p.normal = p.geometric_normal = p.horizon_normal = n;
  return p;
}

// Whether the ray o -> y, ending 1e-4 short of y as the renderer's do, crosses triangle t.
bool blocks(const backend::Triangle& t, Vec3 o, Vec3 y) {
  return test::segment_crosses(o, y, t.a, t.b, t.c, 1 - 1e-4);
}

// The visible factor by Monte Carlo over the light's own sampler, with the rays tested here:
// emission * g is the sampler's irradiance estimate, irradiance = factor * irradiance_scale.
struct Estimate {
  double mean = 0, error = 0;
};
Estimate monte_carlo(const lights::LightModel& light, const integrator::ShadingPoint& p,
                     const backend::TriangleList& tris, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0, 1);
  const double to_factor = luminance(light.emission()) / luminance(light.irradiance_scale());
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const lights::LightSample s = light.sample(p.position, p.normal, u01(rng), u01(rng));
    double g = s.geometry;
    if (g > 0 && dot(p.horizon_normal, s.point - p.horizon_point) <= 0) g = 0;
    for (size_t k = 0; g > 0 && k < tris.size(); ++k)
      if (blocks(tris[k], p.shadow_origin, s.point)) g = 0;
    sum += g * to_factor, sum2 += g * to_factor * g * to_factor;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n)};
}

void add_quad(backend::TriangleList& list, Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  list.push_back({a, b, c});
  list.push_back({a, c, d});
}

// A light of 1 x 1 at height 2 over x, y in [-0.5, 0.5], facing down.
const RectLight kRect{{-0.5f, 0.5f, 2}, {1, 0, 0}, {0, -1, 0}, {1, 1, 1}};

}  // namespace

TEST_CASE("exact visibility: a square's shadow over half a rect light leaves the other half",
          "[exact]") {
  const Light rect = kRect;  // the model refers to it
  const auto light = lights::make_light_model(rect);
  const integrator::ShadingPoint p = point_at({0, 0, 0}, {0, 0, 1});
  // At height 1, x in [0, 1]: from the origin its shadow covers x >= 0 of the light.
  backend::TriangleList square;
  add_quad(square, {0, -1, 1}, {1, -1, 1}, {1, 1, 1}, {0, 1, 1});
  const integrator::ExactVisibility v = integrator::exact_visibility(*light, p, square);
  REQUIRE(v.solved);
  const double half = polygon_form_factor(
      {0, 0, 0}, {0, 0, 1}, {{-0.5f, -0.5f, 2}, {0, -0.5f, 2}, {0, 0.5f, 2}, {-0.5f, 0.5f, 2}});
  CHECK(v.factor == Approx(half).epsilon(1e-9));
  CHECK(v.shadows == 1);  // the square's two triangles cut the light as one quad
  // Nothing in the way: the whole light, as its closed form has it.
  const integrator::ExactVisibility open =
      integrator::exact_visibility(*light, p, backend::TriangleList());
  CHECK(open.factor == Approx(light->factor({0, 0, 0}, {0, 0, 1}, {})).epsilon(1e-9));
  CHECK(open.pieces == 1);
  // The square above the light, or behind the point, hides nothing.
  backend::TriangleList away;
  add_quad(away, {-2, -2, 2.5f}, {2, -2, 2.5f}, {2, 2, 2.5f}, {-2, 2, 2.5f});
  add_quad(away, {-2, -2, -1}, {2, -2, -1}, {2, 2, -1}, {-2, 2, -1});
  CHECK(integrator::exact_visibility(*light, p, away).factor == Approx(open.factor));
  // A point behind the light's emitting side gets nothing.
  CHECK(integrator::exact_visibility(*light, point_at({0, 0, 3}, {0, 0, -1}), square).factor == 0);
}

TEST_CASE("exact visibility agrees with Monte Carlo over random occluders, for every light type",
          "[exact]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> xy(-1.2f, 1.2f), z(0.2f, 1.9f), jitter(-0.3f, 0.3f);
  // Tilted, and wound to face down, towards the points.
  const PolygonLight triangle{{{-0.6f, -0.4f, 2}, {0.2f, 0.7f, 2.2f}, {0.7f, -0.5f, 2}}, {1, 1, 1}};
  const LinearLight line{{-1, 0.1f, 2}, {1, -0.3f, 1.8f}, {1, 1, 1}};
  const std::vector<Light> all = {Light(kRect), Light(triangle), Light(line)};
  for (size_t l = 0; l < all.size(); ++l) {
    const auto light = lights::make_light_model(all[l]);
    for (int trial = 0; trial < 6; ++trial) {
      INFO("light " << l << ", trial " << trial);
      // Small triangles between the point and the light, some crossing each other.
      backend::TriangleList tris;
      for (int k = 0; k < 10; ++k) {
        const Vec3 c{xy(rng) * 0.5f, xy(rng) * 0.5f, z(rng)};
        tris.push_back({c, c + Vec3{jitter(rng), jitter(rng), jitter(rng)},
                        c + Vec3{jitter(rng), jitter(rng), jitter(rng)}});
      }
      // The point's normal tilted, and on odd trials its facet's horizon too: part of the light
      // below it is blocked without a ray.
      const Vec3 n = normalize(Vec3{0.3f * xy(rng), 0.3f * xy(rng), 1});
      integrator::ShadingPoint p = point_at({0.1f * xy(rng), 0.1f * xy(rng), 0}, n);
      if (trial % 2) p.horizon_normal = normalize(Vec3{5, 0, 1});  // cuts every light at x ~ -0.4
      const integrator::ExactVisibility v = integrator::exact_visibility(*light, p, tris);
      REQUIRE(v.solved);
      const Estimate mc = monte_carlo(*light, p, tris, 200000, uint32_t(100 * l + trial));
      CHECK(std::fabs(v.factor - mc.mean) <= 4 * mc.error + 1e-7);
    }
  }
}

TEST_CASE("the exact integrator renders the grille as brute force at 4096 samples does",
          "[exact][render]") {
  const Scene scene = load_scene(test::data_path("scenes/bench/grille-rect.json"));
  RenderParams ref = test::brute_params(48, 36, 4096);
  const RenderResult reference = render(scene, ref);
  const std::vector<float>& fraction = reference.image.at("visibility.fraction").values;
  RenderParams exact = test::brute_params(48, 36, 1);
  exact.settings.type = "exact";
  exact.settings.parameters.clear();
  const RenderResult e = render(scene, exact);
  const ImageMetrics m = compare_images(e.image, reference.image, &fraction);
  const ImageMetrics brute = compare_images(render(scene, test::brute_params(48, 36, 256)).image,
                                            reference.image, &fraction);
  REQUIRE(m.penumbra_pixels > 100);
  // Brute force at 256 samples against the reference: its noise and the reference's. The exact
  // render carries the reference's alone.
  CHECK(*m.penumbra_relative_rmse < 0.5 * *brute.penumbra_relative_rmse);
  CHECK(e.stats.visibility_tests == 0);
  CHECK(e.stats.counter("exact_tasks") > 0);
  CHECK(e.stats.counter("sampled_tasks") == 0);
  // The adaptive integrator's thin-occluder fallback solved the same way: closer than sampled.
  RenderParams adaptive;
  adaptive.width = 48, adaptive.height = 36, adaptive.pixel_samples = 1;
  const RenderResult with = render(scene, adaptive);
  adaptive.settings.set("complex_exact", 0);
  const RenderResult without = render(scene, adaptive);
  CHECK(with.stats.counter("complex_exact_points") > 0);
  CHECK(without.stats.counter("complex_exact_points") == 0);
  CHECK(*compare_images(with.image, reference.image, &fraction).penumbra_relative_rmse <
        *compare_images(without.image, reference.image, &fraction).penumbra_relative_rmse);
  CHECK(with.stats.visibility_tests < without.stats.visibility_tests);
  // Exact first: every packet solved before any ray (the grille's 26 triangles are fewer than
  // complex_exact's 64), as close as the exact integrator.
  adaptive.settings.set("complex_exact", 64);
  adaptive.settings.set("exact_first", std::string("auto"));
  const RenderResult first = render(scene, adaptive);
  CHECK(first.stats.visibility_tests == 0);
  CHECK(test::used_parameter(first.stats, "exact_first") == "on");
  CHECK(*compare_images(first.image, reference.image, &fraction).penumbra_relative_rmse <
        0.5 * *brute.penumbra_relative_rmse);
}
