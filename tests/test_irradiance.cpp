// The closed forms of unoccluded illumination against Monte Carlo integrals of the same emitters.

#include <catch2/catch.hpp>

#include <random>

#include "lights/light_sampling.h"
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
  for (const Case& c : cases) {
    auto [mc, se] = monte_carlo(
        [&](float s, float t) {
          return double(lights::sample_rect(light, c.x, c.n, s, t).geometry);
        },
        2000000, 7);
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
  for (const Case& c : cases) {
    auto [mc, se] = monte_carlo(
        [&](float u, float) { return double(lights::sample_linear(light, c.x, c.n, u).geometry); },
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
