// The glossy lobe: GGX's sampling against its own density, and the fitted linearly transformed
// cosines (shading/ltc.h) against Monte Carlo integrals of the GGX lobe over polygonal lights.

#include <catch2/catch.hpp>

#include <fstream>
#include <random>
#include <vector>

#include "ground_scene.h"
#include "penumbra/error.h"
#include "penumbra/metrics.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "shading/ggx.h"
#include "shading/ltc.h"
#include "test_util.h"

using namespace penumbra;
using shading::D3;

namespace {

D3 unit(D3 v) {
  return lights::scale(v, 1 / lights::dlen(v));
}

// Whether the ray from the origin along w crosses the convex polygon `p`.
bool crosses(const std::vector<D3>& p, D3 w) {
  const D3 n = lights::dcross(lights::sub(p[1], p[0]), lights::sub(p[2], p[0]));
  const double denom = lights::ddot(w, n);
  if (denom == 0) return false;
  const double t = lights::ddot(p[0], n) / denom;
  if (!(t > 0)) return false;
  const D3 x = lights::scale(w, t);
  for (size_t i = 0; i < p.size(); ++i) {
    const D3 e = lights::sub(p[(i + 1) % p.size()], p[i]);
    if (lights::ddot(lights::dcross(e, lights::sub(x, p[i])), n) < 0) return false;
  }
  return true;
}

// The integral of f * cos over the polygon's directions (F = 1), by sampling the lobe's visible
// normals: the mean of G2 / G1 over the samples that cross it, with its standard error.
std::pair<double, double> lobe_over_polygon(const shading::Ggx& ggx, D3 wo,
                                            const std::vector<D3>& polygon, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const D3 wi = ggx.sample(wo, u(rng), u(rng));
    const double pdf = ggx.pdf(wo, wi);
    if (!(pdf > 0) || wi.z <= 0 || !crosses(polygon, wi)) continue;
    const double w = ggx.eval_cos(wo, wi) / pdf;
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n)};
}

// A square of half-size `half` at distance 1 along `dir`, facing back along it.
std::vector<D3> square(D3 dir, double half) {
  dir = unit(dir);
  const D3 a = unit(lights::dcross(dir, std::abs(dir.z) < 0.9 ? D3{0, 0, 1} : D3{1, 0, 0}));
  const D3 b = lights::dcross(dir, a);
  std::vector<D3> p;
  for (auto [s, t] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
    p.push_back(
        lights::add(dir, lights::add(lights::scale(a, s * half), lights::scale(b, t * half))));
  return p;
}

}  // namespace

TEST_CASE("GGX's visible-normal sampling has the density pdf() says", "[glossy]") {
  // The integral of eval_cos by uniform sampling of the hemisphere equals the mean of
  // eval_cos / pdf over the lobe's own samples.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (double roughness : {0.3, 0.7, 1.0})
    for (double cos_view : {1.0, 0.5, 0.1}) {
      const shading::Ggx ggx(roughness * roughness);
      const D3 wo{std::sqrt(1 - cos_view * cos_view), 0, cos_view};
      double uniform = 0, uniform2 = 0, sampled = 0;
      const int n = 400000;
      for (int i = 0; i < n; ++i) {
        const double z = u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
        const double f = ggx.eval_cos(wo, {r * std::cos(phi), r * std::sin(phi), z}) * 2 * kPi;
        uniform += f, uniform2 += f * f;
        const D3 wi = ggx.sample(wo, u(rng), u(rng));
        const double pdf = ggx.pdf(wo, wi);
        if (pdf > 0) sampled += ggx.eval_cos(wo, wi) / pdf;
      }
      const double mean = uniform / n, se = std::sqrt((uniform2 / n - mean * mean) / n);
      INFO("roughness " << roughness << " cos " << cos_view << ": uniform " << mean << " +- " << se
                        << ", sampled " << sampled / n);
      CHECK(mean == Approx(sampled / n).margin(4 * se + 0.002));
    }
}

TEST_CASE("the fitted table's albedo is the lobe's", "[glossy]") {
  // The magnitude at a table entry against a fresh estimate; the Fresnel part is below it.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i : {0, 21, 42, 63})
    for (int j : {0, 30, 60}) {
      const double r = shading::ltc_roughness(i), c = shading::ltc_view_cosine(j);
      const shading::Ggx ggx(r * r);
      const D3 wo{std::sqrt(1 - c * c), 0, c};
      double sum = 0;
      const int n = 200000;
      for (int k = 0; k < n; ++k) {
        const D3 wi = ggx.sample(wo, u(rng), u(rng));
        const double pdf = ggx.pdf(wo, wi);
        if (pdf > 0) sum += ggx.eval_cos(wo, wi) / pdf;
      }
      const shading::LtcEntry& e = shading::ltc_entry(i, j);
      INFO("roughness " << r << " cos " << c);
      CHECK(e.magnitude == Approx(sum / n).margin(0.005));
      CHECK(e.fresnel <= e.magnitude);
      CHECK(e.fresnel >= 0);
    }
}

TEST_CASE("linearly transformed cosines integrate GGX over polygons within 1% of the lobe",
          "[glossy]") {
  // Roughnesses on and between the table's rows, views from head-on to 70 degrees, lights
  // where the reflection points, beside it, large and small, triangles, one the horizon cuts.
  // Within 1% of the lobe's integral up to 30 degrees from the normal; at 55 and 70 degrees
  // the fit misses that by up to 2% (7 of the 96 polygons there, mid roughness: work left,
  // docs/ALGORITHM.md, "Glossy reflection"), and this holds it to 2.5%.
  const D3 n{0, 0, 1};
  int checked = 0;
  double worst = 0;
  for (double roughness : {0.05, 0.1, 0.17, 0.25, 0.37, 0.5, 0.75, 1.0})
    for (double view_degrees : {0.0, 30.0, 55.0, 70.0}) {
      const double theta = view_degrees * kPi / 180;
      const D3 wo{std::sin(theta), 0, std::cos(theta)};
      const D3 mirror{-wo.x, -wo.y, wo.z};
      const shading::LtcLobe lobe(n, wo, roughness);
      const shading::Ggx ggx(roughness * roughness);
      std::vector<std::vector<D3>> lights = {
          square(mirror, 0.1),                                   // small, on the reflection
          square(mirror, 0.6),                                   // large, on it
          square(lights::add(mirror, {0.4, 0.3, 0}), 0.25),      // beside it
          square({0.2, 0.9, 0.5}, 0.5),                          // off the plane of the view
          {{-0.2, -0.3, 1}, {0.6, 0.1, 1.2}, {-0.4, 0.5, 0.9}},  // a triangle overhead
          {{-1, -0.5, -0.3}, {-1, 0.5, -0.3}, {-1, 0.5, 0.6}, {-1, -0.5, 0.6}},  // cut by horizon
      };
      for (size_t k = 0; k < lights.size(); ++k) {
        const auto [mc, se] = lobe_over_polygon(ggx, wo, lights[k], 400000, 11 + k);
        const double ltc = lobe.magnitude() * lobe.polygon(lights[k].data(), int(lights[k].size()));
        const double error = std::abs(ltc - mc) / lobe.magnitude();
        worst = std::max(worst, error - 4 * se / lobe.magnitude());
        INFO("roughness " << roughness << " view " << view_degrees << " light " << k << ": ltc "
                          << ltc << " mc " << mc << " +- " << se << " lobe " << lobe.magnitude());
        CHECK(error < (view_degrees <= 30 ? 0.01 : 0.025) + 4 * se / lobe.magnitude());
        ++checked;
      }
    }
  WARN("LTC against Monte Carlo: " << checked << " polygons, worst error beyond 4 sigma "
                                   << worst * 100 << "% of the lobe");
}

TEST_CASE("a glossy ground's penumbra: adaptive against brute force's sampled GGX", "[glossy]") {
  // A rough metal ground (F0 = 1, no diffuse part) seen from above, under a rect light half
  // hidden by a half-plane: the highlight and the penumbra overlap. Brute force samples the
  // true lobe; adaptive and ratio integrate the fitted one per patch and per light.
  RectLight light{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}};
  std::vector<TriangleMesh> occluders;
  occluders.push_back(test::half_plane_occluder());
  Scene scene = test::ground_scene(light, std::move(occluders), 90, 48, 48);
  scene.materials[0].albedo = {1, 1, 1};
  scene.materials[0].metallic = 1;
  scene.materials[0].roughness = 0.5f;
  const RenderResult reference = render(scene, test::brute_params(48, 48, 4096));
  RenderParams adaptive;
  adaptive.width = adaptive.height = 48;
  adaptive.pixel_samples = 1;
  const RenderResult a = render(scene, adaptive);
  const std::vector<float>& fraction = reference.image.at("visibility.fraction").values;
  const ImageMetrics m = compare_images(a.image, reference.image, &fraction);
  const ImageMetrics brute = compare_images(render(scene, test::brute_params(48, 48, 64)).image,
                                            reference.image, &fraction);
  RenderParams ratio = test::brute_params(48, 48, 4096);
  ratio.settings.type = "ratio";
  const ImageMetrics mr = compare_images(render(scene, ratio).image, reference.image, &fraction);
  INFO("adaptive: RMSE " << m.rmse << ", ratio-4096's penumbra relative RMSE "
                         << mr.penumbra_relative_rmse.value_or(-1) << ", adaptive's "
                         << *m.penumbra_relative_rmse << ", brute-64's "
                         << *brute.penumbra_relative_rmse);
  REQUIRE((m.penumbra_relative_rmse && brute.penumbra_relative_rmse && mr.penumbra_relative_rmse));
  // The fitted lobe's own error is what is left: ratio at 4096 samples, whose visibility has
  // converged, measures 5.6% here (the fit's 2% of the lobe, in a penumbra darker than the
  // lobe's mean). Adaptive's visibility adds at most a point to it.
  CHECK(*mr.penumbra_relative_rmse < 0.07);
  CHECK(*m.penumbra_relative_rmse < *mr.penumbra_relative_rmse + 0.01);
  // Exact: each visible piece's own closed form, no samples: the fit's error alone.
  RenderParams exact = test::brute_params(48, 48, 1);
  exact.settings.type = "exact";
  exact.settings.parameters.clear();
  const ImageMetrics me = compare_images(render(scene, exact).image, reference.image, &fraction);
  INFO("exact's penumbra relative RMSE " << me.penumbra_relative_rmse.value_or(-1));
  REQUIRE(me.penumbra_relative_rmse);
  CHECK(*me.penumbra_relative_rmse < *mr.penumbra_relative_rmse + 0.005);
  // The lobe is what lights the picture: without it the ground would be black.
  Scene matte = scene;
  matte.materials[0].metallic = 0;
  matte.materials[0].albedo = {0, 0, 0};
  double lit = 0, dark = 0;
  const RenderResult m0 = render(matte, adaptive);
  const ImageChannel *r = a.image.find("R"), *r0 = m0.image.find("R");
  REQUIRE((r && r0));
  for (size_t i = 0; i < r->values.size(); ++i) lit += r->values[i], dark += r0->values[i];
  CHECK(dark == 0);
  CHECK(lit > 0);
}

TEST_CASE("scene files give materials a lobe, and refuse one out of range", "[glossy][scene]") {
  test::ScratchDir dir;
  auto write =
      [&](const std::string& name, const std::string& material) {
        std::ofstream(dir.file(name))
            << R"({"camera": {"position": [0,1,3], "look_at": [0,0,0]},
      "materials": {"m": )"
            << material << R"(}, "meshes": [{"quad": {"corner": [0,0,0], "edge_u": [1,0,0],
      "edge_v": [0,0,1]}, "material": "m"}], "lights": [{"type": "rect", "corner": [0,2,0],
      "edge_u": [1,0,0], "edge_v": [0,0,1]}]})";
        return dir.file(name);
      };
  const Scene s = load_scene(write("ok.json", R"({"roughness": 0.3, "metallic": 1})"));
  REQUIRE(s.materials.size() == 2);
  CHECK(s.materials[1].roughness == Approx(0.3));
  CHECK(s.materials[1].glossy());
  try {
    load_scene(write("bad.json", R"({"roughness": 1.5})"));
    FAIL("a roughness of 1.5 was taken");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("bad.json") != std::string::npos);
    CHECK(what.find("roughness") != std::string::npos);
  }
}

TEST_CASE("brute force's lobe samples: the same mean, less noise on a sharp lobe", "[glossy]") {
  // A smooth metal ground straight under a rect light: the highlight is a sharp reflection of
  // the light, which the light's own samples find rarely and the lobe's often.
  RectLight light{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {4, 4, 4}};
  Scene scene = test::ground_scene(light, {}, 90, 32, 32);
  scene.materials[0].albedo = {1, 1, 1};
  scene.materials[0].metallic = 1;
  scene.materials[0].roughness = 0.15f;
  auto brute = [&](int samples, bool mis) {
    RenderParams p = test::brute_params(32, 32, samples);
    p.settings.set("mis", mis ? "on" : "off");
    return render(scene, p).image;
  };
  const Image reference = brute(1024, true), light_only = brute(1024, false);
  auto mean = [](const Image& image) {
    double sum = 0;
    for (float v : image.at("R").values) sum += v;
    return sum / double(image.pixel_count());
  };
  INFO("mean with lobe samples " << mean(reference) << ", light samples only " << mean(light_only));
  CHECK(mean(reference) == Approx(mean(light_only)).epsilon(0.01));
  const double with = compare_images(brute(16, true), reference).rmse;
  const double without = compare_images(brute(16, false), reference).rmse;
  INFO("16 samples: RMSE with lobe samples " << with << ", without " << without);
  CHECK(with < 0.7 * without);
}
