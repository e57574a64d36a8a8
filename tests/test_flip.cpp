// FLIP (penumbra/flip.h) against the properties its papers state, and against a direct
// evaluation of the papers' formulas with 2-D kernels (the library factors them into 1-D passes).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "penumbra/error.h"
#include "penumbra/flip.h"

using namespace penumbra;

namespace {

constexpr double kPi = 3.14159265358979323846;

Image constant(int w, int h, float v) {
  Image img(w, h);
  for (const char* c : {"R", "G", "B"}) img.add_channel(c, v);
  return img;
}

Image noisy(int w, int h, float mean, float amplitude, unsigned seed) {
  Image img(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-amplitude, amplitude);
  for (const char* c : {"R", "G", "B"}) {
    auto& v = img.add_channel(c).values;
    for (float& x : v) x = std::clamp(mean + u(rng), 0.0f, 1.0f);
  }
  return img;
}

double squared_difference(const Image& a, const Image& b) {
  double s = 0;
  for (const char* c : {"R", "G", "B"})
    for (size_t i = 0; i < a.pixel_count(); ++i) {
      const double d = a.at(c).values[i] - b.at(c).values[i];
      s += d * d;
    }
  return s;
}

FlipOptions ldr(double ppd = flip_pixels_per_degree(0.7, 0.7, 3840)) {
  FlipOptions o;
  o.mode = FlipMode::ldr;
  o.pixels_per_degree = ppd;
  return o;
}

// --- LDR-FLIP straight from the HPG 2020 paper, with 2-D kernels and textbook sRGB constants ---
struct V3 {
  double x, y, z;
};
V3 rgb_to_xyz(V3 c) {
  return {0.4124 * c.x + 0.3576 * c.y + 0.1805 * c.z, 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z,
          0.0193 * c.x + 0.1192 * c.y + 0.9505 * c.z};
}
V3 xyz_to_rgb(V3 c) {
  return {3.2406 * c.x - 1.5372 * c.y - 0.4986 * c.z, -0.9689 * c.x + 1.8758 * c.y + 0.0415 * c.z,
          0.0557 * c.x - 0.2040 * c.y + 1.0570 * c.z};
}
const V3 kD65{0.95047, 1.0, 1.08883};
V3 lab_hunt(V3 rgb) {
  V3 xyz = rgb_to_xyz(rgb);
  auto f = [](double t) {
    return t > std::pow(6.0 / 29, 3) ? std::cbrt(t) : t / (3 * std::pow(6.0 / 29, 2)) + 4.0 / 29;
  };
  double fx = f(xyz.x / kD65.x), fy = f(xyz.y / kD65.y), fz = f(xyz.z / kD65.z);
  double L = 116 * fy - 16;
  return {L, 0.01 * L * 500 * (fx - fy), 0.01 * L * 200 * (fy - fz)};
}
double hyab_distance(V3 a, V3 b) {
  return std::fabs(a.x - b.x) + std::hypot(a.y - b.y, a.z - b.z);
}

using Kernel = std::vector<std::vector<double>>;  // [dy][dx], centred
Kernel csf_kernel(double a1, double b1, double a2, double b2, int r, double ppd) {
  Kernel k(size_t(2 * r + 1), std::vector<double>(size_t(2 * r + 1)));
  double sum = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) {
      double d2 = (x * x + y * y) / (ppd * ppd);
      double v = a1 * std::sqrt(kPi / b1) * std::exp(-kPi * kPi * d2 / b1) +
                 a2 * std::sqrt(kPi / b2) * std::exp(-kPi * kPi * d2 / b2);
      k[size_t(y + r)][size_t(x + r)] = v, sum += v;
    }
  for (auto& row : k)
    for (double& v : row) v /= sum;
  return k;
}
std::vector<double> convolve2d(const std::vector<double>& in, int w, int h, const Kernel& k) {
  int r = int(k.size() / 2);
  std::vector<double> out(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
          s += k[size_t(dy + r)][size_t(dx + r)] *
               in[size_t(std::clamp(y + dy, 0, h - 1) * w + std::clamp(x + dx, 0, w - 1))];
      out[size_t(y * w + x)] = s;
    }
  return out;
}
// Edge (first derivative) or point (second derivative) detector along x; positive weights sum
// to 1, negative to -1.
Kernel feature_kernel(bool edge, double ppd, bool transpose) {
  double sd = 0.5 * 0.082 * ppd;
  int r = int(std::ceil(3 * sd));
  Kernel k(size_t(2 * r + 1), std::vector<double>(size_t(2 * r + 1)));
  double pos = 0, neg = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) {
      double g = std::exp(-(x * x + y * y) / (2 * sd * sd));
      double v = edge ? -x * g : (x * x / (sd * sd) - 1) * g;
      k[size_t(transpose ? x + r : y + r)][size_t(transpose ? y + r : x + r)] = v;
      (v > 0 ? pos : neg) += v;
    }
  for (auto& row : k)
    for (double& v : row) v = v > 0 ? v / pos : v / -neg;
  return k;
}
std::vector<double> direct_ldr_flip(const Image& test, const Image& reference, double ppd) {
  const int w = test.width, h = test.height;
  const size_t n = test.pixel_count();
  int r = int(std::ceil(3 * std::sqrt(0.04 / (2 * kPi * kPi)) * ppd));
  Kernel ka = csf_kernel(1, 0.0047, 0, 1e-5, r, ppd), krg = csf_kernel(1, 0.0053, 0, 1e-5, r, ppd),
         kby = csf_kernel(34.1, 0.04, 13.5, 0.025, r, ppd);
  struct Seen {
    std::vector<V3> lab;
    std::vector<double> edge, point;
  };
  auto see = [&](const Image& img) {
    std::vector<double> Y(n), Cx(n), Cz(n), lum(n);
    for (size_t i = 0; i < n; ++i) {
      V3 c{std::clamp(double(img.at("R").values[i]), 0.0, 1.0),
           std::clamp(double(img.at("G").values[i]), 0.0, 1.0),
           std::clamp(double(img.at("B").values[i]), 0.0, 1.0)};
      V3 xyz = rgb_to_xyz(c);
      double xn = xyz.x / kD65.x, yn = xyz.y / kD65.y, zn = xyz.z / kD65.z;
      Y[i] = 116 * yn - 16, Cx[i] = 500 * (xn - yn), Cz[i] = 200 * (yn - zn), lum[i] = yn;
    }
    Y = convolve2d(Y, w, h, ka), Cx = convolve2d(Cx, w, h, krg), Cz = convolve2d(Cz, w, h, kby);
    Seen s;
    for (size_t i = 0; i < n; ++i) {
      double yn = (Y[i] + 16) / 116;
      V3 xyz{(yn + Cx[i] / 500) * kD65.x, yn * kD65.y, (yn - Cz[i] / 200) * kD65.z};
      V3 c = xyz_to_rgb(xyz);
      s.lab.push_back(lab_hunt(
          {std::clamp(c.x, 0.0, 1.0), std::clamp(c.y, 0.0, 1.0), std::clamp(c.z, 0.0, 1.0)}));
    }
    auto ex = convolve2d(lum, w, h, feature_kernel(true, ppd, false)),
         ey = convolve2d(lum, w, h, feature_kernel(true, ppd, true)),
         px = convolve2d(lum, w, h, feature_kernel(false, ppd, false)),
         py = convolve2d(lum, w, h, feature_kernel(false, ppd, true));
    for (size_t i = 0; i < n; ++i)
      s.edge.push_back(std::hypot(ex[i], ey[i])), s.point.push_back(std::hypot(px[i], py[i]));
    return s;
  };
  Seen t = see(test), f = see(reference);
  double cmax = std::pow(hyab_distance(lab_hunt({0, 1, 0}), lab_hunt({0, 0, 1})), 0.7);
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    double e = std::pow(hyab_distance(t.lab[i], f.lab[i]), 0.7);
    double c = e < 0.4 * cmax ? 0.95 / (0.4 * cmax) * e
                              : 0.95 + (e - 0.4 * cmax) / (cmax - 0.4 * cmax) * 0.05;
    double df =
        std::pow(std::max(std::fabs(t.edge[i] - f.edge[i]), std::fabs(t.point[i] - f.point[i])) /
                     std::sqrt(2.0),
                 0.5);
    out[i] = std::pow(std::min(c, 1.0), 1 - df);
  }
  return out;
}

}  // namespace

TEST_CASE("FLIP's default observer sees 67 pixels per degree", "[flip]") {
  // The papers' observer: 0.7 m from a 0.7 m wide 4K screen, "67 pixels per degree".
  CHECK(flip_pixels_per_degree(0.7, 0.7, 3840) == Approx(67.02).epsilon(1e-3));
  CHECK(FlipOptions{}.pixels_per_degree == Approx(67.02).epsilon(1e-3));
  CHECK(flip_pixels_per_degree(1.4, 0.7, 3840) == Approx(2 * 67.02).epsilon(1e-3));
}

TEST_CASE("FLIP of identical images is zero", "[flip]") {
  const Image a = noisy(40, 30, 0.4f, 0.3f, 1);
  for (FlipMode mode : {FlipMode::ldr, FlipMode::hdr}) {
    FlipOptions o;
    o.mode = mode;
    const FlipResult f = flip(a, a, o);
    CHECK(f.mean == 0);
    CHECK(f.weighted_median == 0);
    CHECK(*std::max_element(f.map.begin(), f.map.end()) == 0);
  }
}

TEST_CASE("LDR-FLIP agrees with the paper's formulas evaluated with 2-D kernels", "[flip]") {
  const Image reference = noisy(36, 28, 0.45f, 0.25f, 2);
  Image test = noisy(36, 28, 0.45f, 0.25f, 3);
  for (int y = 8; y < 20; ++y)  // a coloured square: the chromatic channels count too
    for (int x = 10; x < 22; ++x) test.find("G")->values[size_t(y * 36 + x)] = 0.9f;
  for (double ppd : {12.0, 67.02}) {
    const std::vector<double> expected = direct_ldr_flip(test, reference, ppd);
    const FlipResult f = flip(test, reference, ldr(ppd));
    double worst = 0, mean = 0;
    for (size_t i = 0; i < expected.size(); ++i) {
      worst = std::max(worst, std::fabs(f.map[i] - expected[i]));
      mean += expected[i] / double(expected.size());
    }
    INFO("pixels per degree " << ppd << ", mean " << mean);
    CHECK(mean > 0.05);
    CHECK(worst < 2e-3);  // float passes and 4-digit matrices against doubles
    CHECK(f.mean == Approx(mean).epsilon(2e-3));
  }
}

TEST_CASE("FLIP weighs a one-pixel edge error above the same energy as smooth noise", "[flip]") {
  // The feature pipeline: a difference that makes an edge is seen more than the same squared
  // error spread smoothly, which MSE cannot tell apart (the HPG paper's point).
  const int w = 64, h = 64;
  const Image reference = constant(w, h, 0.5f);
  Image line = reference;
  for (const char* c : {"R", "G", "B"})
    for (int y = 0; y < h; ++y) line.find(c)->values[size_t(y * w + 32)] = 0.7f;
  const double energy = squared_difference(line, reference);
  Image smooth = reference;
  std::vector<double> field(size_t(w * h));
  double field_energy = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = std::sin(2 * kPi * x / w) * std::cos(2 * kPi * y / h);
      field[size_t(y * w + x)] = v, field_energy += 3 * v * v;
    }
  const double scale = std::sqrt(energy / field_energy);
  for (const char* c : {"R", "G", "B"})
    for (size_t i = 0; i < field.size(); ++i)
      smooth.find(c)->values[i] = float(0.5 + scale * field[i]);
  REQUIRE(squared_difference(smooth, reference) == Approx(energy).epsilon(1e-3));
  const FlipResult line_flip = flip(line, reference, ldr());
  const FlipResult smooth_flip = flip(smooth, reference, ldr());
  INFO("weighted medians: line " << line_flip.weighted_median << ", smooth "
                                 << smooth_flip.weighted_median);
  // The smooth error covers 64 times the pixels, so its mean is larger; where the error lies
  // (the weighted median), the line's is seen as the larger difference (measured 0.178 and
  // 0.116), and its brightest pixel too.
  CHECK(line_flip.weighted_median > 1.3 * smooth_flip.weighted_median);
  CHECK(*std::max_element(line_flip.map.begin(), line_flip.map.end()) >
        1.3 * *std::max_element(smooth_flip.map.begin(), smooth_flip.map.end()));
}

TEST_CASE("FLIP sees fine noise less from farther away", "[flip]") {
  // The contrast sensitivity filters widen with pixels per degree: a viewer twice as far sees
  // pixel-sized noise averaged away (the papers' viewing-distance parameter).
  const Image reference = constant(64, 64, 0.5f);
  const Image test = noisy(64, 64, 0.5f, 0.2f, 4);
  const double near = flip(test, reference, ldr(flip_pixels_per_degree(0.35, 0.7, 3840))).mean;
  const double mid = flip(test, reference, ldr(flip_pixels_per_degree(0.7, 0.7, 3840))).mean;
  const double far = flip(test, reference, ldr(flip_pixels_per_degree(1.4, 0.7, 3840))).mean;
  INFO(near << " " << mid << " " << far);
  CHECK(near > mid);
  CHECK(mid > far);
}

TEST_CASE("HDR-FLIP does not depend on the images' common scale", "[flip]") {
  // Its exposures come from the reference's brightest and median luminance: scaling both
  // images by 2^k moves the range by -k stops and compares the same tone-mapped pairs.
  Image reference = noisy(32, 32, 2.0f, 1.5f, 5), test = noisy(32, 32, 2.0f, 1.5f, 6);
  for (Image* img : {&reference, &test})
    for (const char* c : {"R", "G", "B"})
      for (int i = 0; i < 256; ++i) img->find(c)->values[size_t(i)] *= 20;  // highlights
  const FlipResult a = flip(test, reference);
  Image r4 = reference, t4 = test;
  for (Image* img : {&r4, &t4})
    for (const char* c : {"R", "G", "B"})
      for (float& v : img->find(c)->values) v *= 4;
  const FlipResult b = flip(t4, r4);
  CHECK(a.exposures >= 2);
  CHECK(b.exposures == a.exposures);
  CHECK(b.start_exposure == Approx(a.start_exposure - 2).margin(1e-9));
  CHECK(b.mean == Approx(a.mean).epsilon(1e-4));
  // HDR-FLIP is the largest LDR-FLIP over its exposures: never below any one of them.
  FlipOptions one;
  one.start_exposure = one.stop_exposure = a.start_exposure;
  const FlipResult single = flip(test, reference, one);
  for (size_t i = 0; i < a.map.size(); ++i) REQUIRE(a.map[i] >= single.map[i] - 1e-6f);
}

TEST_CASE("FLIP pools the penumbra and leaves out non-finite pixels", "[flip]") {
  const int w = 32, h = 16;
  Image reference = constant(w, h, 0.5f), test = constant(w, h, 0.5f);
  std::vector<float> mask(size_t(w * h), 1.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w / 2; ++x) {
      mask[size_t(y * w + x)] = 0.5f;                                     // left half: penumbra
      test.find("R")->values[size_t(y * w + x)] = (x % 2) ? 0.8f : 0.2f;  // with an error
    }
  test.find("G")->values[size_t(w * h - 1)] = std::numeric_limits<float>::quiet_NaN();
  const FlipResult f = flip(test, reference, ldr(), &mask);
  CHECK(f.penumbra_pixels == size_t(w * h / 2));
  REQUIRE(f.penumbra_mean);
  CHECK(*f.penumbra_mean > f.mean);  // the error is all in the penumbra
  CHECK(std::isnan(f.map.back()));
  CHECK(std::isfinite(f.mean));
  CHECK(f.weighted_q1 <= f.weighted_median);
  CHECK(f.weighted_median <= f.weighted_q3);
  CHECK_THROWS_AS(flip(constant(4, 4, 0), constant(5, 4, 0)), Error);
  FlipOptions bad = ldr(0);
  CHECK_THROWS_AS(flip(test, reference, bad), Error);
}
