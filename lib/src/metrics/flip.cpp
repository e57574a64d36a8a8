#include "penumbra/flip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "penumbra/error.h"

namespace penumbra {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The papers' constants.
constexpr double kQc = 0.7, kQf = 0.5, kPc = 0.4, kPt = 0.95;
constexpr double kExposureTarget = 0.85;  // tone-mapped value of the range's ends (t_max, t_min)
constexpr double kFeatureWidth = 0.082;   // degrees, peak to trough of the edge detector

using Plane = std::vector<float>;

struct Rgb3 {
  double r, g, b;
};

// Linear Rec.709 / sRGB primaries to CIE XYZ (D65), and back.
constexpr double kToXyz[3][3] = {
    {10135552.0 / 24577794, 8788810.0 / 24577794, 4435075.0 / 24577794},
    {2613072.0 / 12288897, 8788810.0 / 12288897, 887015.0 / 12288897},
    {1425312.0 / 73733382, 8788810.0 / 73733382, 70074185.0 / 73733382}};
constexpr double kWhite[3] = {0.950428545, 1.0, 1.088900371};  // D65, Y = 1

Rgb3 to_xyz(Rgb3 c) {
  return {kToXyz[0][0] * c.r + kToXyz[0][1] * c.g + kToXyz[0][2] * c.b,
          kToXyz[1][0] * c.r + kToXyz[1][1] * c.g + kToXyz[1][2] * c.b,
          kToXyz[2][0] * c.r + kToXyz[2][1] * c.g + kToXyz[2][2] * c.b};
}

Rgb3 from_xyz(Rgb3 c) {
  // The inverse of kToXyz, computed once.
  static const std::array<std::array<double, 3>, 3> inv = [] {
    const auto& m = kToXyz;
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    std::array<std::array<double, 3>, 3> r{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int a = (j + 1) % 3, b = (j + 2) % 3, c2 = (i + 1) % 3, d = (i + 2) % 3;
        r[i][j] = (m[a][c2] * m[b][d] - m[a][d] * m[b][c2]) / det;
      }
    return r;
  }();
  return {inv[0][0] * c.r + inv[0][1] * c.g + inv[0][2] * c.b,
          inv[1][0] * c.r + inv[1][1] * c.g + inv[1][2] * c.b,
          inv[2][0] * c.r + inv[2][1] * c.g + inv[2][2] * c.b};
}

// YCxCz: CIELAB's axes without its cube root, so that linear filtering means something.
Rgb3 xyz_to_ycxcz(Rgb3 c) {
  const double x = c.r / kWhite[0], y = c.g / kWhite[1], z = c.b / kWhite[2];
  return {116 * y - 16, 500 * (x - y), 200 * (y - z)};
}
Rgb3 ycxcz_to_xyz(Rgb3 c) {
  const double y = (c.r + 16) / 116;
  return {(y + c.g / 500) * kWhite[0], y * kWhite[1], (y - c.b / 200) * kWhite[2]};
}

// Hunt-adjusted CIELAB: chroma scaled by 0.01 L (colours fade in the dark).
Rgb3 hunt_lab(Rgb3 linear_rgb) {
  const Rgb3 xyz = to_xyz(linear_rgb);
  constexpr double delta = 6.0 / 29;
  auto f = [&](double t) {
    return t > delta * delta * delta ? std::cbrt(t) : t / (3 * delta * delta) + 4.0 / 29;
  };
  const double fx = f(xyz.r / kWhite[0]), fy = f(xyz.g / kWhite[1]), fz = f(xyz.b / kWhite[2]);
  const double L = 116 * fy - 16;
  return {L, 0.01 * L * 500 * (fx - fy), 0.01 * L * 200 * (fy - fz)};
}

double hyab(Rgb3 a, Rgb3 b) {
  return std::fabs(a.r - b.r) + std::hypot(a.g - b.g, a.b - b.b);
}

// The largest colour difference, green against blue, raised to q_c.
double max_colour_difference() {
  static const double cmax = std::pow(hyab(hunt_lab({0, 1, 0}), hunt_lab({0, 0, 1})), kQc);
  return cmax;
}

// One pass of a 1-D kernel (odd length, centred) along rows (`along_rows`) or columns, the
// image's border replicated.
void convolve(const Plane& in, Plane& out, int w, int h, const std::vector<float>& kernel,
              bool along_rows) {
  const int r = int(kernel.size() / 2);
  out.resize(in.size());
  if (along_rows) {
    for (int y = 0; y < h; ++y) {
      const float* line = &in[size_t(y) * w];
      for (int x = 0; x < w; ++x) {
        float sum = 0;
        for (int k = -r; k <= r; ++k)
          sum += kernel[size_t(k + r)] * line[std::clamp(x + k, 0, w - 1)];
        out[size_t(y) * w + x] = sum;
      }
    }
    return;
  }
  std::fill(out.begin(), out.end(), 0.0f);
  for (int y = 0; y < h; ++y) {
    float* dst = &out[size_t(y) * w];
    for (int k = -r; k <= r; ++k) {  // row by row: the inner loop runs along memory
      const float* src = &in[size_t(std::clamp(y + k, 0, h - 1)) * w];
      const float weight = kernel[size_t(k + r)];
      for (int x = 0; x < w; ++x) dst[x] += weight * src[x];
    }
  }
}

// The contrast sensitivity of a channel: a sum of two Gaussians in the frequency domain, whose
// spatial form is a1 sqrt(pi / b1) exp(-pi^2 r^2 / b1) + (the same with a2, b2), r in degrees.
struct Csf {
  double a1, b1, a2, b2;
};
constexpr Csf kCsfAchromatic{1, 0.0047, 0, 1e-5}, kCsfRedGreen{1, 0.0053, 0, 1e-5},
    kCsfBlueYellow{34.1, 0.04, 13.5, 0.025};

// A Gaussian term's 1-D factor exp(-pi^2 x^2 / b) on the filter's support.
std::vector<float> csf_factor(double b, int radius, double ppd) {
  std::vector<float> k(size_t(2 * radius + 1));
  for (int i = -radius; i <= radius; ++i) {
    const double x = i / ppd;
    k[size_t(i + radius)] = float(std::exp(-kPi * kPi * x * x / b));
  }
  return k;
}

// The separable terms of a channel's filter, each weight * (factor x factor), normalised so that
// the 2-D kernel sums to 1 (as the papers' filters).
struct SeparableTerm {
  double weight;
  std::vector<float> factor;
};
std::vector<SeparableTerm> csf_filter(const Csf& c, int radius, double ppd) {
  std::vector<SeparableTerm> terms;
  double total = 0;
  for (auto [a, b] : {std::pair{c.a1, c.b1}, std::pair{c.a2, c.b2}}) {
    if (a == 0) continue;
    SeparableTerm t{a * std::sqrt(kPi / b), csf_factor(b, radius, ppd)};
    double s = 0;
    for (float v : t.factor) s += v;
    total += t.weight * s * s;
    terms.push_back(std::move(t));
  }
  for (SeparableTerm& t : terms) t.weight /= total;
  return terms;
}

Plane filter_plane(const Plane& in, int w, int h, const std::vector<SeparableTerm>& terms) {
  Plane out(in.size(), 0.0f), rows, both;
  for (const SeparableTerm& t : terms) {
    convolve(in, rows, w, h, t.factor, true);
    convolve(rows, both, w, h, t.factor, false);
    for (size_t i = 0; i < out.size(); ++i) out[i] += float(t.weight) * both[i];
  }
  return out;
}

// The feature detectors' 1-D kernels: the Gaussian across, its first (edge) and second (point)
// derivative along; positive weights sum to 1 and negative to -1 over the 2-D kernel.
struct FeatureKernels {
  std::vector<float> gauss, edge, point;
};
FeatureKernels feature_kernels(double ppd) {
  const double sd = 0.5 * kFeatureWidth * ppd;
  const int radius = int(std::ceil(3 * sd));
  FeatureKernels k;
  double gsum = 0;
  std::vector<double> g, e, p;
  for (int i = -radius; i <= radius; ++i) {
    const double v = std::exp(-(i * i) / (2 * sd * sd));
    g.push_back(v), gsum += v;
    e.push_back(-i * v);
    p.push_back((i * i / (sd * sd) - 1) * v);
  }
  auto normalised = [&](const std::vector<double>& d) {
    double pos = 0, neg = 0;
    for (double v : d) (v > 0 ? pos : neg) += v;
    std::vector<float> out;
    // The 2-D kernel is d(x) g(y): its positive part sums to pos * gsum.
    for (double v : d) out.push_back(float(v > 0 ? v / (pos * gsum) : v / (-neg * gsum)));
    return out;
  };
  for (double v : g) k.gauss.push_back(float(v));
  k.edge = normalised(e);
  k.point = normalised(p);
  return k;
}

// |edge| and |point| responses of a luminance plane.
struct Features {
  Plane edge, point;
};
Features features(const Plane& y, int w, int h, const FeatureKernels& k) {
  Plane ex, ey, px, py, tmp;
  convolve(y, tmp, w, h, k.edge, true), convolve(tmp, ex, w, h, k.gauss, false);
  convolve(y, tmp, w, h, k.point, true), convolve(tmp, px, w, h, k.gauss, false);
  convolve(y, tmp, w, h, k.gauss, true);
  convolve(tmp, ey, w, h, k.edge, false), convolve(tmp, py, w, h, k.point, false);
  Features f{Plane(y.size()), Plane(y.size())};
  for (size_t i = 0; i < y.size(); ++i) {
    f.edge[i] = std::hypot(ex[i], ey[i]);
    f.point[i] = std::hypot(px[i], py[i]);
  }
  return f;
}

// A display-referred image in [0, 1], linear (before any display encoding), as three planes.
struct LinearImage {
  Plane r, g, b;
};

// Everything of one image LDR-FLIP compares: Hunt-adjusted Lab after the CSF, and features.
struct Perceived {
  std::vector<Rgb3> lab;
  Features features;
};

Perceived perceive(const LinearImage& img, int w, int h, double ppd, const FeatureKernels& fk) {
  const size_t n = img.r.size();
  const double max_b = std::max({kCsfAchromatic.b1, kCsfAchromatic.b2, kCsfRedGreen.b1,
                                 kCsfRedGreen.b2, kCsfBlueYellow.b1, kCsfBlueYellow.b2});
  const int radius = int(std::ceil(3 * std::sqrt(max_b / (2 * kPi * kPi)) * ppd));
  Plane y(n), cx(n), cz(n), luminance(n);
  for (size_t i = 0; i < n; ++i) {
    const Rgb3 xyz = to_xyz({img.r[i], img.g[i], img.b[i]});
    const Rgb3 o = xyz_to_ycxcz(xyz);
    y[i] = float(o.r), cx[i] = float(o.g), cz[i] = float(o.b);
    luminance[i] = float(xyz.g / kWhite[1]);  // YCxCz's Y, normalised: (Y + 16) / 116
  }
  const Plane fy = filter_plane(y, w, h, csf_filter(kCsfAchromatic, radius, ppd));
  const Plane fcx = filter_plane(cx, w, h, csf_filter(kCsfRedGreen, radius, ppd));
  const Plane fcz = filter_plane(cz, w, h, csf_filter(kCsfBlueYellow, radius, ppd));
  Perceived p;
  p.lab.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Rgb3 rgb = from_xyz(ycxcz_to_xyz({fy[i], fcx[i], fcz[i]}));
    rgb = {std::clamp(rgb.r, 0.0, 1.0), std::clamp(rgb.g, 0.0, 1.0), std::clamp(rgb.b, 0.0, 1.0)};
    p.lab[i] = hunt_lab(rgb);
  }
  p.features = features(luminance, w, h, fk);
  return p;
}

// The per-pixel LDR-FLIP error of two linear display images.
Plane ldr_flip(const LinearImage& test, const LinearImage& reference, int w, int h, double ppd) {
  const FeatureKernels fk = feature_kernels(ppd);
  const Perceived t = perceive(test, w, h, ppd, fk), r = perceive(reference, w, h, ppd, fk);
  const double cmax = max_colour_difference(), pccmax = kPc * cmax;
  Plane out(t.lab.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const double e = std::pow(hyab(t.lab[i], r.lab[i]), kQc);
    // Differences up to p_c of the largest map to [0, p_t], the rest to (p_t, 1].
    const double colour =
        e < pccmax ? kPt / pccmax * e : kPt + (e - pccmax) / (cmax - pccmax) * (1 - kPt);
    const double feature = std::max(std::fabs(t.features.edge[i] - r.features.edge[i]),
                                    std::fabs(t.features.point[i] - r.features.point[i]));
    const double df = std::pow(feature / std::sqrt(2.0), kQf);
    out[i] = float(std::pow(std::min(colour, 1.0), 1 - df));
  }
  return out;
}

// The tone mappers as rational functions (k0 x^2 + k1 x + k2) / (k3 x^2 + k4 x + k5).
std::array<double, 6> tone_curve(FlipToneMapper m) {
  switch (m) {
    case FlipToneMapper::reinhard:  // x / (1 + x), on each channel
      return {0, 1, 0, 0, 1, 1};
    case FlipToneMapper::hable: {  // Hable's filmic curve, white point 11.2, exposure bias 2
      const double A = 0.15, B = 0.50, C = 0.10, D = 0.20, E = 0.02, F = 0.30, W = 11.2;
      double k0 = A * F - A * E, k1 = C * B * F - B * E, k2 = 0, k3 = A * F, k4 = B * F,
             k5 = D * F * F;
      const double white = (k3 * W * W + k4 * W + k5) / (k0 * W * W + k1 * W + k2);
      return {4 * k0 * white, 2 * k1 * white, k2 * white, 4 * k3, 2 * k4, k5};
    }
    case FlipToneMapper::aces:  // Narkowicz's fit of ACES, with its 0.6 pre-exposure folded in
    default:
      return {0.6 * 0.6 * 2.51, 0.6 * 0.03, 0, 0.6 * 0.6 * 2.43, 0.6 * 0.59, 0.14};
  }
}

// The linear value the curve maps to t.
double tone_inverse(const std::array<double, 6>& k, double t) {
  const double a = k[0] - k[3] * t, b = k[1] - k[4] * t, c = k[2] - k[5] * t;
  if (std::fabs(a) < 1e-12) return -c / b;
  const double c0 = b / a, c1 = c / a;
  return -0.5 * c0 + std::sqrt(0.25 * c0 * c0 - c1);
}

double luminance_of(double r, double g, double b) {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

// The weighted percentile: the value below which `q` of the total error lies.
double weighted_percentile(const std::vector<float>& sorted, double total, double q) {
  double running = 0;
  for (float v : sorted) {
    running += v;
    if (running > q * total) return v;
  }
  return sorted.empty() ? 0.0 : sorted.back();
}

// HDR-FLIP's automatic exposure range: from the exposure that brings the reference's brightest
// pixel to the tone curve's target to the one that brings its median there.
std::pair<double, double> automatic_exposures(const Plane* const* rc, const std::vector<bool>& used,
                                              double x_at_target) {
  const size_t n = used.size();
  std::vector<double> lum;
  lum.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (used[i]) lum.push_back(std::max(0.0, luminance_of((*rc[0])[i], (*rc[1])[i], (*rc[2])[i])));
  double start = 0, stop = 0;
  if (lum.empty()) return {start, stop};
  const double hi = *std::max_element(lum.begin(), lum.end());
  std::nth_element(lum.begin(), lum.begin() + lum.size() / 2, lum.end());
  double lo = lum[lum.size() / 2];
  // A median of black (a mostly empty frame) leaves the range open: take the dimmest lit pixel
  // instead, and a black reference one exposure.
  if (!(lo > 0)) {
    lo = hi;
    for (double v : lum)
      if (v > 0) lo = std::min(lo, v);
  }
  if (hi > 0) start = std::log2(x_at_target / hi), stop = std::log2(x_at_target / lo);
  return {start, stop};
}

// The map's mean (over the pixels finite in both images), its penumbra's mean, and its
// weighted quartiles; pixels not used are NaN in the map.
void summarise(const std::vector<bool>& used, const std::vector<float>* fraction,
               FlipResult& result) {
  const size_t n = used.size();
  std::vector<float> values;
  double sum = 0, penumbra_sum = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!used[i]) {
      result.map[i] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    values.push_back(result.map[i]);
    sum += result.map[i];
    if (fraction && (*fraction)[i] > 0.01f && (*fraction)[i] < 0.99f)
      penumbra_sum += result.map[i], ++result.penumbra_pixels;
  }
  if (values.empty()) throw Error("no pixel is finite in both images");
  result.mean = sum / double(values.size());
  if (fraction && result.penumbra_pixels)
    result.penumbra_mean = penumbra_sum / double(result.penumbra_pixels);
  std::sort(values.begin(), values.end());
  result.weighted_q1 = weighted_percentile(values, sum, 0.25);
  result.weighted_median = weighted_percentile(values, sum, 0.5);
  result.weighted_q3 = weighted_percentile(values, sum, 0.75);
}

}  // namespace

double flip_pixels_per_degree(double distance, double width, int resolution_x) {
  return distance * (resolution_x / width) * kPi / 180;
}

FlipResult flip(const Image& test, const Image& reference, const FlipOptions& o,
                const std::vector<float>* fraction) {
  if (test.width != reference.width || test.height != reference.height)
    throw Error("image sizes differ: " + std::to_string(test.width) + "x" +
                std::to_string(test.height) + " vs reference " + std::to_string(reference.width) +
                "x" + std::to_string(reference.height));
  if (!(o.pixels_per_degree > 0) || !std::isfinite(o.pixels_per_degree) ||
      o.pixels_per_degree > 1000)
    throw Error("FLIP's pixels per degree must be in (0, 1000]");
  const int w = test.width, h = test.height;
  const size_t n = test.pixel_count();
  if (n == 0) throw Error("empty images");
  if (fraction && fraction->size() != n)
    throw Error("the penumbra mask does not match the image size");
  for (const Image* img : {&test, &reference})
    for (const char* c : {"R", "G", "B"})
      if (!img->find(c))
        throw Error(std::string(img == &test ? "test" : "reference") + " image has no '" + c +
                    "' channel");
  const Plane* tc[3] = {&test.at("R").values, &test.at("G").values, &test.at("B").values};
  const Plane* rc[3] = {&reference.at("R").values, &reference.at("G").values,
                        &reference.at("B").values};
  std::vector<bool> used(n, true);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite((*tc[c])[i]) || !std::isfinite((*rc[c])[i])) used[i] = false;

  // The images at a scale, clamped to the display's [0, 1] after `curve` (none: LDR's clamp).
  auto displayed = [&](const Plane* const* ch, double scale, const std::array<double, 6>* curve) {
    LinearImage img{Plane(n), Plane(n), Plane(n)};
    Plane* out[3] = {&img.r, &img.g, &img.b};
    for (int c = 0; c < 3; ++c)
      for (size_t i = 0; i < n; ++i) {
        double x = used[i] ? std::clamp(double((*ch[c])[i]), 0.0, 65536.0) * scale : 0.0;
        if (curve) {
          const auto& k = *curve;
          const double num = (k[0] * x + k[1]) * x + k[2], den = (k[3] * x + k[4]) * x + k[5];
          x = den > 0 && std::isfinite(den) ? num / den : 1.0;
        }
        (*out[c])[i] = float(std::clamp(x, 0.0, 1.0));
      }
    return img;
  };

  FlipResult result;
  if (o.mode == FlipMode::ldr) {
    const double scale = std::exp2(o.exposure);
    result.map = ldr_flip(displayed(tc, scale, nullptr), displayed(rc, scale, nullptr), w, h,
                          o.pixels_per_degree);
  } else {
    const auto curve = tone_curve(o.tone_mapper);
    const double x_at_target = tone_inverse(curve, kExposureTarget);
    auto [start, stop] = automatic_exposures(rc, used, x_at_target);
    if (o.start_exposure) start = *o.start_exposure;
    if (o.stop_exposure) stop = *o.stop_exposure;
    if (!(stop >= start) || !std::isfinite(start) || !std::isfinite(stop))
      throw Error("FLIP's exposure range must have start <= stop");
    const int count = std::max(2, int(std::ceil(stop - start)));
    const double step = (stop - start) / (count - 1);
    result.map.assign(n, 0.0f);
    for (int e = 0; e < count; ++e) {
      const double scale = std::exp2(start + e * step);
      const Plane m = ldr_flip(displayed(tc, scale, &curve), displayed(rc, scale, &curve), w, h,
                               o.pixels_per_degree);
      for (size_t i = 0; i < n; ++i) result.map[i] = std::max(result.map[i], m[i]);
    }
    result.start_exposure = start, result.stop_exposure = stop, result.exposures = count;
  }

  summarise(used, fraction, result);
  return result;
}

}  // namespace penumbra
