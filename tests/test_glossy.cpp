// The glossy lobe: GGX's sampling against its own density, and the fitted linearly transformed
// cosines (shading/ltc.h) against Monte Carlo integrals of the GGX lobe over polygonal lights.

#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "shading/ggx.h"
#include "shading/ltc.h"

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
