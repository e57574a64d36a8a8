#include "penumbra/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "penumbra/error.h"
#include "penumbra/math.h"

namespace penumbra {
namespace {

struct Rgb {
  const std::vector<float>& r;
  const std::vector<float>& g;
  const std::vector<float>& b;
};

Rgb channels_of(const Image& img, const char* what) {
  for (const char* c : {"R", "G", "B"})
    if (!img.find(c)) throw Error(std::string(what) + " image has no '" + c + "' channel");
  return {img.at("R").values, img.at("G").values, img.at("B").values};
}

std::vector<double> display_luminance(const Rgb& c, size_t n) {
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i)
    out[i] = srgb_encode(0.2126 * c.r[i] + 0.7152 * c.g[i] + 0.0722 * c.b[i]);
  return out;
}

// One 11-tap Gaussian (sigma 1.5) pass along lines of `length` values `step` apart, `lines` of
// them `line_step` apart; the window is renormalised at the borders.
void blur_pass(const std::vector<double>& in, std::vector<double>& out, int lines, int length,
               size_t line_step, size_t step) {
  constexpr int kRadius = 5;
  double kernel[2 * kRadius + 1];
  for (int i = -kRadius; i <= kRadius; ++i)
    kernel[i + kRadius] = std::exp(-(i * i) / (2 * 1.5 * 1.5));
  for (int line = 0; line < lines; ++line)
    for (int i = 0; i < length; ++i) {
      double sum = 0, weight = 0;
      for (int k = std::max(-kRadius, -i); k <= std::min(kRadius, length - 1 - i); ++k) {
        sum += kernel[k + kRadius] * in[size_t(line) * line_step + size_t(i + k) * step];
        weight += kernel[k + kRadius];
      }
      out[size_t(line) * line_step + size_t(i) * step] = sum / weight;
    }
}

// Separable Gaussian blur of a w x h image.
std::vector<double> blur(const std::vector<double>& in, int w, int h) {
  std::vector<double> tmp(in.size()), out(in.size());
  blur_pass(in, tmp, h, w, size_t(w), 1);   // rows
  blur_pass(tmp, out, w, h, 1, size_t(w));  // columns
  return out;
}

double ssim(const std::vector<double>& x, const std::vector<double>& y, int w, int h) {
  const size_t n = x.size();
  std::vector<double> xx(n), yy(n), xy(n);
  for (size_t i = 0; i < n; ++i) xx[i] = x[i] * x[i], yy[i] = y[i] * y[i], xy[i] = x[i] * y[i];
  auto mx = blur(x, w, h), my = blur(y, w, h), sxx = blur(xx, w, h), syy = blur(yy, w, h),
       sxy = blur(xy, w, h);
  constexpr double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    double vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i], cxy = sxy[i] - mx[i] * my[i];
    sum += ((2 * mx[i] * my[i] + C1) * (2 * cxy + C2)) /
           ((mx[i] * mx[i] + my[i] * my[i] + C1) * (vx + vy + C2));
  }
  return sum / double(n);
}

void colour_at(double t, uint8_t* out) {
  if (std::isnan(t)) {  // a NaN stands out in cyan, off the scale
    out[0] = 0, out[1] = out[2] = out[3] = 255;
    return;
  }
  // black -> purple -> red -> yellow -> white
  static const double stops[5][3] = {
      {0, 0, 0}, {0.45, 0.05, 0.55}, {0.9, 0.15, 0.1}, {1, 0.85, 0.1}, {1, 1, 1}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  int i = std::min(3, int(t));
  double f = t - i;
  for (int c = 0; c < 3; ++c)
    out[c] = uint8_t(255 * ((1 - f) * stops[i][c] + f * stops[i + 1][c]) + 0.5);
  out[3] = 255;
}

}  // namespace

ImageMetrics compare_images(const Image& test, const Image& reference,
                            const std::vector<float>* fraction) {
  if (test.width != reference.width || test.height != reference.height)
    throw Error("image sizes differ: " + std::to_string(test.width) + "x" +
                std::to_string(test.height) + " vs reference " + std::to_string(reference.width) +
                "x" + std::to_string(reference.height));
  const size_t n = test.pixel_count();
  if (n == 0) throw Error("empty images");
  if (fraction && fraction->size() != n)
    throw Error("the penumbra mask does not match the image size");
  Rgb t = channels_of(test, "test"), r = channels_of(reference, "reference");
  ImageMetrics m;
  // A pixel with a NaN or an infinity in either image is counted and left out of every measure:
  // averaged in, one NaN makes every number NaN.
  std::vector<bool> used(n);
  double se = 0, rel = 0, pen_se = 0, pen_ref = 0;
  for (size_t i = 0; i < n; ++i) {
    const float tv[3] = {t.r[i], t.g[i], t.b[i]}, rv[3] = {r.r[i], r.g[i], r.b[i]};
    const bool test_ok = std::isfinite(tv[0]) && std::isfinite(tv[1]) && std::isfinite(tv[2]);
    const bool ref_ok = std::isfinite(rv[0]) && std::isfinite(rv[1]) && std::isfinite(rv[2]);
    m.test_nonfinite_pixels += !test_ok;
    m.reference_nonfinite_pixels += !ref_ok;
    if (!test_ok || !ref_ok) continue;
    used[i] = true;
    ++m.compared_pixels;
    const bool penumbra = fraction && (*fraction)[i] > 0.01f && (*fraction)[i] < 0.99f;
    m.penumbra_pixels += penumbra;
    for (int c = 0; c < 3; ++c) {
      const double d = double(tv[c]) - double(rv[c]);
      se += d * d;
      rel += d * d / (double(rv[c]) * rv[c] + 0.01);
      m.max_error = std::max(m.max_error, std::fabs(d));
      if (penumbra) pen_se += d * d, pen_ref += double(rv[c]) * rv[c];
    }
  }
  if (m.compared_pixels == 0) {  // nothing to measure: every measure is undefined
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.rmse = m.relmse = m.ssim = m.max_error = nan;
    if (fraction) m.penumbra_rmse = m.penumbra_relative_rmse = nan;
    return m;
  }
  m.rmse = std::sqrt(se / (3.0 * double(m.compared_pixels)));
  m.relmse = rel / (3.0 * double(m.compared_pixels));
  std::vector<double> lt = display_luminance(t, n), lr = display_luminance(r, n);
  for (size_t i = 0; i < n; ++i)
    if (!used[i]) lt[i] = lr[i] = 0;  // the same value in both: no structure, no error
  m.ssim = ssim(lt, lr, test.width, test.height);
  if (fraction) {
    m.penumbra_rmse = m.penumbra_pixels ? std::sqrt(pen_se / (3.0 * m.penumbra_pixels)) : 0.0;
    m.penumbra_relative_rmse = pen_ref > 0 ? std::sqrt(pen_se / pen_ref) : 0.0;
  }
  return m;
}

std::vector<uint8_t> false_colour(const std::vector<float>& values, double max_value) {
  std::vector<uint8_t> out(values.size() * 4);
  for (size_t i = 0; i < values.size(); ++i)
    colour_at(max_value > 0 ? values[i] / max_value : 0, &out[4 * i]);
  return out;
}

std::vector<uint8_t> error_heatmap(const Image& test, const Image& reference, double max_error) {
  if (test.width != reference.width || test.height != reference.height)
    throw Error("image sizes differ");
  Rgb t = channels_of(test, "test"), r = channels_of(reference, "reference");
  std::vector<float> err(test.pixel_count());
  for (size_t i = 0; i < err.size(); ++i) {
    double lt = 0.2126 * t.r[i] + 0.7152 * t.g[i] + 0.0722 * t.b[i];
    double lr = 0.2126 * r.r[i] + 0.7152 * r.g[i] + 0.0722 * r.b[i];
    err[i] = std::isfinite(lt) && std::isfinite(lr) ? float(std::fabs(lt - lr) / (lr + 0.01))
                                                    : std::numeric_limits<float>::quiet_NaN();
  }
  return false_colour(err, max_error);
}

double MonteCarloFit::without_reference_noise(double rmse) const {
  return std::sqrt(std::max(rmse * rmse - c2 / reference_samples, 1e-12));
}

MonteCarloFit fit_monte_carlo(const std::vector<std::pair<int, double>>& ladder,
                              int reference_samples) {
  MonteCarloFit fit;
  fit.reference_samples = std::max(1, reference_samples);
  for (const auto& [n, e] : ladder)
    fit.c2 += e * e / (1.0 / n + 1.0 / fit.reference_samples) / double(ladder.size());
  return fit;
}

}  // namespace penumbra
