// The closed forms of unoccluded illumination against Monte Carlo integrals of the same emitters.

#include <catch2/catch.hpp>

#include <random>

#include "lights/light_model.h"
#include "penumbra/irradiance.h"

using namespace penumbra;

namespace {

// Plain pseudo-random Monte Carlo (independent of the renderer's samplers) of the irradiance
// integral E = emission * E[g], with its standard error.
template <typename SampleFn>
std::pair<double, double> monte_carlo(SampleFn sample, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(0.0f, 1.0f);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    double g = sample(U(rng), U(rng));
    sum += g;
    sum2 += g * g;
  }
  double mean = sum / n, var = std::max(0.0, sum2 / n - mean * mean);
  return {mean, std::sqrt(var / n)};
}

struct Case {
  Vec3 x, n;
};

}  // namespace

TEST_CASE("rect light form factor matches Monte Carlo, including horizon clipping",
          "[irradiance]") {
  RectLight light{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}};  // faces down
  REQUIRE(light.normal().y == Approx(-1));
  const Case cases[] = {
      {{0, 0, 0}, {0, 1, 0}},                                 // straight below
      {{1.5f, 0.3f, -0.7f}, normalize(Vec3{0.3f, 1, 0.2f})},  // off to the side, tilted
      {{0.2f, 1.9f, 0.1f},
       normalize(Vec3{1, 0.05f, 0})},  // close under, light straddles the horizon
      {{0.0f, 1.0f, 0.0f}, normalize(Vec3{-1, 0.3f, 0.4f})},  // most of the light below the horizon
  };
  const auto model = lights::make_model(light);
  for (const Case& c : cases) {
    auto [mc, se] = monte_carlo(
        [&](float s, float t) { return double(model->sample(c.x, c.n, s, t).geometry); }, 2000000,
        7);
    double exact = double(luminance(rect_irradiance(light, c.x, c.n)));
    INFO("x = " << c.x.x << "," << c.x.y << "," << c.x.z << "  exact " << exact << "  mc " << mc
                << " +- " << se);
    CHECK(exact == Approx(mc).margin(4 * se + 1e-6));
  }
}

TEST_CASE("rect light is one-sided", "[irradiance]") {
  RectLight light{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}};
  CHECK(rect_form_factor(light, {0, 3, 0}, {0, -1, 0}) == 0.0);
  CHECK(rect_form_factor(light, {0, 1, 0}, {0, 1, 0}) > 0.1);
}

TEST_CASE("polygon form factor of a huge polygon covering the hemisphere tends to 1",
          "[irradiance]") {
  std::vector<Vec3> quad = {{-1e4f, 1, -1e4f}, {1e4f, 1, -1e4f}, {1e4f, 1, 1e4f}, {-1e4f, 1, 1e4f}};
  CHECK(polygon_form_factor({0, 0, 0}, {0, 1, 0}, quad) == Approx(1.0).margin(1e-3));
}

TEST_CASE("rect patch form factors add up to the whole light's", "[irradiance]") {
  RectLight light{{-0.5f, 2.0f, -0.5f}, {1, 0, 0.2f}, {0, 0.1f, 1}, {1, 1, 1}};
  Vec3 x{0.4f, 0.2f, 0.3f}, n = normalize(Vec3{0.2f, 1, -0.1f});
  double sum = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j)
      sum += rect_patch_form_factor(light, x, n, i / 3.0, (i + 1) / 3.0, j / 4.0, (j + 1) / 4.0);
  CHECK(sum == Approx(rect_form_factor(light, x, n)).epsilon(1e-9));
}

TEST_CASE("linear light closed form matches Monte Carlo, including horizon clipping",
          "[irradiance]") {
  LinearLight light{{-1, 1.5f, 0}, {1.5f, 1.2f, 0.3f}, {1, 1, 1}};
  const Case cases[] = {
      {{0, 0, 0}, {0, 1, 0}},
      {{2.5f, 0.2f, -1}, normalize(Vec3{-0.4f, 1, 0.1f})},
      {{0.0f, 1.0f, 0.2f}, normalize(Vec3{1, 0.1f, 0})},  // the segment crosses the horizon
      {{-3.0f, 1.4f, 0.0f}, {1, 0, 0}},                   // looking along the line
  };
  const auto model = lights::make_model(light);
  for (const Case& c : cases) {
    auto [mc, se] =
        monte_carlo([&](float u, float) { return double(model->sample(c.x, c.n, u, 0).geometry); },
                    2000000, 11);
    double exact = linear_light_factor(light, c.x, c.n);
    INFO("exact " << exact << "  mc " << mc << " +- " << se);
    CHECK(exact == Approx(mc).margin(4 * se + 1e-6));
  }
}

TEST_CASE("linear light sub-segments add up and a point behind sees nothing", "[irradiance]") {
  LinearLight light{{-1, 1.5f, 0}, {1.5f, 1.2f, 0.3f}, {1, 1, 1}};
  Vec3 x{0.3f, 0.1f, 0.4f}, n{0, 1, 0};
  double sum = 0;
  for (int i = 0; i < 7; ++i) sum += linear_light_factor(light, x, n, i / 7.0, (i + 1) / 7.0);
  CHECK(sum == Approx(linear_light_factor(light, x, n)).epsilon(1e-9));
  CHECK(linear_light_factor(light, x, {0, -1, 0}) == 0.0);
}

namespace {
// A triangle and a convex pentagon at height 2, facing down (clockwise seen from above).
PolygonLight triangle_light() {
  return PolygonLight{{{0.5f, 2, -0.5f}, {0.1f, 2, 0.7f}, {-0.6f, 2, -0.4f}}, {1, 1, 1}};
}
PolygonLight pentagon_light() {
  std::vector<Vec3> v;
  for (int i = 0; i < 5; ++i) {
    const float a = float(i) * 2 * float(kPi) / 5 + 0.3f;
    v.push_back({0.6f * std::cos(a), 2.0f + 0.1f * std::cos(a), 0.6f * std::sin(a)});  // tilted
  }
  return PolygonLight{v, {1, 1, 1}};
}
const Case kPolygonCases[] = {
    {{0, 0, 0}, {0, 1, 0}},
    {{1.5f, 0.3f, -0.7f}, normalize(Vec3{0.3f, 1, 0.2f})},
    {{0.1f, 1.85f, 0.0f}, normalize(Vec3{1, 0.05f, 0})},  // the light straddles the horizon
};
}  // namespace

TEST_CASE("polygon light form factor matches Monte Carlo, including horizon clipping",
          "[irradiance]") {
  for (const PolygonLight& light : {triangle_light(), pentagon_light()}) {
    REQUIRE(light_defect(light).empty());
    REQUIRE(light.normal().y < -0.9f);
    // Independent of the renderer's parameterisation: uniform points of the bounding square in
    // the light's plane, rejected outside the polygon.
    const Vec3 n = light.normal(), c = light.centroid();
    const Vec3 e1 = normalize(light.vertices[1] - light.vertices[0]), e2 = cross(n, e1);
    const float half = 1.0f;
    auto inside = [&](Vec3 p) {
      for (size_t i = 0; i < light.vertices.size(); ++i) {
        const Vec3 a = light.vertices[i], b = light.vertices[(i + 1) % light.vertices.size()];
        if (dot(cross(b - a, p - a), n) < 0) return false;
      }
      return true;
    };
    for (const Case& k : kPolygonCases) {
      auto [mc, se] = monte_carlo(
          [&](float u, float v) {
            const Vec3 p = c + e1 * ((2 * u - 1) * half) + e2 * ((2 * v - 1) * half);
            if (!inside(p)) return 0.0;
            const Vec3 d = p - k.x;
            const double r2 = dot(d, d), cos_x = dot(k.n, d), cos_l = -dot(n, d);
            if (cos_x <= 0 || cos_l <= 0) return 0.0;
            return (2 * half) * (2 * half) * cos_x * cos_l / (r2 * r2);
          },
          2000000, 11);
      const double exact = luminance(polygon_irradiance(light, k.x, k.n));
      INFO(light_type_name(light) << " x = " << k.x.x << "," << k.x.y << "," << k.x.z << "  exact "
                                  << exact << "  mc " << mc << " +- " << se);
      CHECK(exact == Approx(mc).margin(4 * se + 1e-6));
    }
    CHECK(polygon_light_form_factor(light, {0, 3, 0}, {0, -1, 0}) == 0.0);  // behind: one-sided
  }
}

TEST_CASE("polygon patches tile the light and its sampler is uniform by area", "[irradiance]") {
  for (const PolygonLight& light : {triangle_light(), pentagon_light()}) {
    const auto model = lights::make_model(light);  // refers to `light`
    const lights::LightModel& patched = *model;
    for (const Case& k : kPolygonCases) {
      const double whole = patched.factor(k.x, k.n, {});
      CHECK(whole == Approx(polygon_light_form_factor(light, k.x, k.n)).epsilon(1e-6));
      // A 5 x 7 grid of patches (the t cuts fall inside edges and on vertices alike).
      double sum = 0, area = 0;
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 7; ++j) {
          const lights::ParamRect r{i / 5.0, (i + 1) / 5.0, j / 7.0, (j + 1) / 7.0};
          sum += patched.factor(k.x, k.n, r);
          area += patched.patch_area(r);
        }
      CHECK(sum == Approx(whole).epsilon(1e-6));
      CHECK(area == Approx(light.area()).epsilon(1e-5));
      // The renderer's polygon sampler integrates the same value.
      auto [mc, se] = monte_carlo(
          [&](float u, float v) { return double(patched.sample(k.x, k.n, u, v).geometry); },
          1000000, 5);
      CHECK(luminance(polygon_irradiance(light, k.x, k.n)) == Approx(mc).margin(4 * se + 1e-6));
    }
    // Points of the domain are on the light; the centre and the seam have one key each.
    CHECK(length(patched.point(0, 0.3) - light.centroid()) < 1e-5f);
    CHECK(length(patched.point(1, 0) - light.vertices[0]) < 1e-5f);
    CHECK(length(patched.point(1, 1) - light.vertices[0]) < 1e-5f);
    CHECK(patched.canonical(0, 0.7) == std::array<double, 2>{0, 0});
    CHECK(patched.canonical(0.5, 1) == std::array<double, 2>{0.5, 0});
  }
}

TEST_CASE("light defects are found", "[irradiance][errors]") {
  CHECK(light_defect(Light(PolygonLight{{{0, 0, 0}, {1, 0, 0}}, {1, 1, 1}})).find("3 to 16") !=
        std::string::npos);
  CHECK(light_defect(Light(PolygonLight{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {1, 1, 1}}))
            .find("zero-area") != std::string::npos);
  CHECK(
      light_defect(Light(PolygonLight{{{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0.5f, 1}}, {1, 1, 1}}))
          .find("not planar") != std::string::npos);
  CHECK(
      light_defect(Light(PolygonLight{{{0, 0, 0}, {2, 0, 0}, {1, 0, 0.2f}, {1, 0, 2}}, {1, 1, 1}}))
          .find("not convex") != std::string::npos);
  CHECK(light_defect(Light(PolygonLight{{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}, {-1, 1, 1}}))
            .find("within [0, 1e30]") != std::string::npos);
  // Each radiance alone a float, but too large to sum with others: refused.
  CHECK(light_defect(Light(RectLight{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {3e38f, 1, 1}}))
            .find("within [0, 1e30]") != std::string::npos);
  CHECK(light_defect(Light(LinearLight{{0, 0, 0}, {1, 0, 0}, {1, 2e30f, 1}}))
            .find("within [0, 1e30]") != std::string::npos);
  CHECK(light_defect(Light(RectLight{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 1}}))
            .find("zero-area") != std::string::npos);
  CHECK(light_defect(Light(LinearLight{{0, 0, 0}, {0, 0, 0}, {1, 1, 1}})).find("zero-length") !=
        std::string::npos);
  CHECK(light_defect(Light(triangle_light())).empty());
}
