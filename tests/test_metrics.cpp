// Image metrics on images with known answers.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "penumbra/error.h"
#include "penumbra/metrics.h"

using namespace penumbra;

namespace {

Image constant(int w, int h, float v) {
  Image img(w, h);
  for (const char* c : {"R", "G", "B"}) img.add_channel(c, v);
  return img;
}

Image ramp(int w, int h) {
  Image img(w, h);
  for (const char* c : {"R", "G", "B"}) {
    auto& v = img.add_channel(c).values;
    for (size_t i = 0; i < v.size(); ++i) v[i] = float(i % size_t(w)) / float(w);
  }
  return img;
}

}  // namespace

TEST_CASE("identical images have zero error and SSIM 1", "[metrics]") {
  Image a = ramp(32, 24);
  ImageMetrics m = compare_images(a, a);
  CHECK(m.rmse == 0);
  CHECK(m.relmse == 0);
  CHECK(m.ssim == Approx(1));
  CHECK_FALSE(m.penumbra_rmse);
}

TEST_CASE("a constant offset gives that RMSE and the matching relMSE", "[metrics]") {
  Image r = constant(20, 10, 0.5f), t = constant(20, 10, 0.6f);
  ImageMetrics m = compare_images(t, r);
  CHECK(m.rmse == Approx(0.1).epsilon(1e-5));
  CHECK(m.relmse == Approx(0.01 / (0.25 + 0.01)).epsilon(1e-5));
  CHECK(m.ssim < 1);
}

TEST_CASE("a known noise level is measured and lowers SSIM", "[metrics]") {
  Image r = ramp(128, 128), t = r;
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  for (auto& c : t.channels)
    for (float& v : c.values) v += noise(rng);
  ImageMetrics m = compare_images(t, r);
  CHECK(m.rmse == Approx(0.05).epsilon(0.02));
  CHECK(m.ssim < 0.95);
  CHECK(m.ssim > 0.1);
}

TEST_CASE("the penumbra error counts only pixels whose reference fraction is strictly partial",
          "[metrics]") {
  Image r = constant(10, 1, 1.0f), t = r;
  std::vector<float> fraction(10, 1.0f);
  fraction[3] = 0.5f;
  fraction[4] = 0.0f;
  fraction[5] = 0.995f;
  t.at("R");                                                          // exists
  for (auto& c : t.channels) c.values[3] = 1.3f, c.values[4] = 5.0f;  // pixel 4 is not penumbra
  ImageMetrics m = compare_images(t, r, &fraction);
  CHECK(m.penumbra_pixels == 1);
  REQUIRE(m.penumbra_rmse);
  CHECK(*m.penumbra_rmse == Approx(0.3).epsilon(1e-5));
  CHECK(*m.penumbra_relative_rmse == Approx(0.3).epsilon(1e-5));
}

TEST_CASE("different sizes or missing channels are errors", "[metrics][errors]") {
  CHECK_THROWS_WITH(compare_images(constant(4, 4, 0), constant(4, 5, 0)),
                    Catch::Contains("sizes differ"));
  Image no_blue(4, 4);
  no_blue.add_channel("R");
  no_blue.add_channel("G");
  CHECK_THROWS_WITH(compare_images(no_blue, constant(4, 4, 0)), Catch::Contains("no 'B' channel"));
}

TEST_CASE("the heat map is black where images agree and bright where they do not", "[metrics]") {
  Image r = constant(2, 1, 0.5f), t = r;
  for (auto& c : t.channels) c.values[1] = 1.0f;
  auto map = error_heatmap(t, r, 0.2);
  REQUIRE(map.size() == 8);
  CHECK(map[0] + map[1] + map[2] == 0);
  CHECK(map[4] + map[5] + map[6] == 3 * 255);
}

TEST_CASE("NaN and infinite pixels are counted and left out, never averaged", "[metrics]") {
  Image test = constant(8, 8, 0.6f), reference = constant(8, 8, 0.5f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  test.find("R")->values[3] = nan;
  test.find("G")->values[5] = std::numeric_limits<float>::infinity();
  reference.find("B")->values[7] = nan;
  const ImageMetrics m = compare_images(test, reference);
  CHECK(m.test_nonfinite_pixels == 2);
  CHECK(m.reference_nonfinite_pixels == 1);
  CHECK(m.compared_pixels == 61);
  CHECK(m.rmse == Approx(0.1).epsilon(1e-5));  // the other pixels differ by exactly 0.1
  CHECK(m.max_error == Approx(0.1).epsilon(1e-5));
  CHECK(std::isfinite(m.ssim));
  // Nothing left to compare: every measure is undefined, not 0.
  const ImageMetrics none = compare_images(constant(4, 4, nan), constant(4, 4, 0.5f));
  CHECK(none.compared_pixels == 0);
  CHECK(none.test_nonfinite_pixels == 16);
  CHECK(std::isnan(none.rmse));
  CHECK(std::isnan(none.ssim));
  // The heatmap shows them in cyan.
  const std::vector<uint8_t> map = error_heatmap(test, reference);
  CHECK((map[4 * 3] == 0 && map[4 * 3 + 1] == 255 && map[4 * 3 + 2] == 255));
}
