// penumbra-fit-ltc: fits the linearly transformed cosines of ltc.h to the GGX lobe of ggx.h and
// writes the table ltc.cpp includes (ltc_table.inc), each entry with its error.
//
//   penumbra-fit-ltc OUTPUT.inc [--samples N]
//
// The method is Heitz et al.'s (2016), written anew: for each roughness and view angle,
//  1. the lobe's magnitude, Fresnel part and mean direction, by sampling its visible normals;
//  2. the matrix M = [X Y Z] * [[m11, 0, m13], [0, m22, 0], [0, 0, 1]], Z in the plane of the
//     view, whose cosine is closest to the normalised lobe in L1 (the integral of |lobe - fit|,
//     which bounds the error of any light's integral), found by Nelder-Mead from the
//     neighbouring fit. Heitz et al. fix Z at the lobe's mean direction and minimise the cubed
//     difference; fitting Z's angle as a fourth parameter, in L1, halves the L1 error at mid
//     roughness and grazing views (docs/ALGORITHM.md, "Glossy reflection");
//  3. the fitted lobe's L1 distance to the true one, which the table keeps.
// Rows (roughness) are fitted from rough to smooth and views from head-on to grazing, each
// starting from its neighbour: the lobe changes smoothly along both, and a smooth lobe's fit is
// easy. The head-on column goes first (its lobe is round: one parameter), then the rows in
// parallel.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "ggx.h"
#include "ltc.h"

namespace {

using penumbra::kPi;
using penumbra::shading::Ggx;
using penumbra::shading::kLtcMinRoughness;
using penumbra::shading::kLtcSize;
namespace l = penumbra::lights;
using D3 = l::D3;

using Mat = std::array<std::array<double, 4>, 3>;

D3 mul(const Mat& m, D3 v) {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
          m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

double determinant(const Mat& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

Mat inverse(const Mat& m) {
  const double id = 1 / determinant(m);
  Mat r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int a = (j + 1) % 3, b = (j + 2) % 3, c = (i + 1) % 3, d = (i + 2) % 3;
      r[i][j] = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) * id;
    }
  return r;
}

// A clamped cosine seen through M: the candidate lobe, normalised.
struct Cosine {
  Mat m{}, inv{};
  double det = 1;

  Cosine(D3 x, D3 y, D3 z, double m11, double m22, double m13) {
    // [X Y Z] (columns) times [[m11, 0, m13], [0, m22, 0], [0, 0, 1]].
    const D3 c0 = l::scale(x, m11), c1 = l::scale(y, m22), c2 = l::add(l::scale(x, m13), z);
    m = {{{c0.x, c1.x, c2.x}, {c0.y, c1.y, c2.y}, {c0.z, c1.z, c2.z}}};
    inv = inverse(m);
    det = std::abs(determinant(m));
  }
  double density(D3 w) const {
    const D3 o = mul(inv, w);
    const double len = l::dlen(o);
    if (o.z <= 0) return 0;
    const double lo = len;  // |M^-1 w| for a unit w
    return (o.z / lo) / kPi / (det * lo * lo * lo);
  }
  D3 sample(double u1, double u2) const {
    const double r = std::sqrt(u1), phi = 2 * kPi * u2;
    const D3 o{r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1 - u1))};
    return l::dunit(mul(m, o));
  }
};

struct Lobe {
  Ggx ggx;
  D3 wo;
  double magnitude = 0, fresnel = 0;
  D3 mean{0, 0, 1};
};

// Step 1: the lobe's moments by sampling its visible normals (weight G2 / G1 per sample).
Lobe moments(double alpha, D3 wo, int n) {
  Lobe lobe{Ggx(alpha), wo};
  D3 sum{0, 0, 0};
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const D3 wi = lobe.ggx.sample(wo, (i + 0.5) / n, (j + 0.5) / n);
      const double pdf = lobe.ggx.pdf(wo, wi);
      const double f = lobe.ggx.eval_cos(wo, wi);
      if (!(pdf > 0) || !(f > 0)) continue;
      const double w = f / pdf;
      const D3 h = l::dunit(l::add(wo, wi));
      lobe.magnitude += w;
      lobe.fresnel += w * penumbra::shading::schlick_weight(l::ddot(wo, h));
      sum = l::add(sum, l::scale(wi, w));
    }
  lobe.magnitude /= double(n) * n;
  lobe.fresnel /= double(n) * n;
  sum.y = 0;  // isotropic: the mean lies in the plane of the view
  lobe.mean = l::dlen(sum) > 0 ? l::dunit(sum) : D3{0, 0, 1};
  return lobe;
}

// The L1 distance of the normalised lobe and the candidate, by sampling both (balance
// heuristic): what the fit minimises, since it bounds the error of every light's integral.
double l1_error(const Cosine& c, const Lobe& lobe, int n) {
  double error = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double u1 = (i + 0.5) / n, u2 = (j + 0.5) / n;
      for (int strategy = 0; strategy < 2; ++strategy) {
        const D3 w = strategy == 0 ? c.sample(u1, u2) : lobe.ggx.sample(lobe.wo, u1, u2);
        const double f = lobe.ggx.eval_cos(lobe.wo, w) / lobe.magnitude;
        const double pdf = c.density(w) + lobe.ggx.pdf(lobe.wo, w);
        if (pdf > 0) error += std::abs(f - c.density(w)) / pdf;
      }
    }
  return error / (double(n) * n);
}

// Nelder-Mead over the first `dims` parameters (1 or 4), from `start`.
template <class F>
std::array<double, 4> nelder_mead(std::array<double, 4> start, int dims, double step, F f) {
  const int points = dims + 1;
  std::vector<std::array<double, 4>> s(size_t(points), start);
  std::vector<double> v(static_cast<size_t>(points));
  for (int i = 1; i < points; ++i) s[size_t(i)][size_t(i - 1)] += step;
  for (int i = 0; i < points; ++i) v[size_t(i)] = f(s[size_t(i)]);
  auto towards = [&](const std::array<double, 4>& o, const std::array<double, 4>& p, double k) {
    std::array<double, 4> r = o;
    for (int d = 0; d < dims; ++d) r[size_t(d)] = o[size_t(d)] + k * (p[size_t(d)] - o[size_t(d)]);
    return r;
  };
  for (int iteration = 0; iteration < 300; ++iteration) {
    std::vector<int> order(static_cast<size_t>(points));
    for (int i = 0; i < points; ++i) order[size_t(i)] = i;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return v[size_t(a)] < v[size_t(b)]; });
    const size_t lo = size_t(order.front()), hi = size_t(order.back()),
                 next = size_t(order[size_t(points - 2)]);
    if (2 * std::abs(v[hi] - v[lo]) <= 1e-6 * (std::abs(v[hi]) + std::abs(v[lo])) + 1e-30) break;
    std::array<double, 4> centre{};
    for (int i = 0; i < points; ++i)
      if (size_t(i) != hi)
        for (int d = 0; d < dims; ++d) centre[size_t(d)] += s[size_t(i)][size_t(d)] / dims;
    for (int d = dims; d < 4; ++d) centre[size_t(d)] = start[size_t(d)];
    const auto reflected = towards(centre, s[hi], -1);
    const double fr = f(reflected);
    if (fr < v[lo]) {
      const auto expanded = towards(centre, s[hi], -2);
      const double fe = f(expanded);
      s[hi] = fe < fr ? expanded : reflected;
      v[hi] = std::min(fe, fr);
    } else if (fr < v[next]) {
      s[hi] = reflected, v[hi] = fr;
    } else {
      const auto contracted = towards(centre, s[hi], 0.5);
      const double fc = f(contracted);
      if (fc < v[hi]) {
        s[hi] = contracted, v[hi] = fc;
      } else {
        for (int i = 0; i < points; ++i)
          if (size_t(i) != lo) {
            s[size_t(i)] = towards(s[lo], s[size_t(i)], 0.5);
            v[size_t(i)] = f(s[size_t(i)]);
          }
      }
    }
  }
  size_t best = 0;
  for (size_t i = 1; i < size_t(points); ++i)
    if (v[i] < v[best]) best = i;
  return s[best];
}

struct Fit {
  double m11 = 1, m22 = 1, m13 = 0;
  double angle = 0;  // of the cosine's axis Z = (sin, 0, cos) from the normal
  penumbra::shading::LtcEntry entry{};
};

Fit fit(int ri, int vj, const Fit* neighbour, bool round, int samples) {
  const double r = penumbra::shading::ltc_roughness(ri);
  const double cos_view = penumbra::shading::ltc_view_cosine(vj);
  const D3 wo{std::sqrt(std::max(0.0, 1 - cos_view * cos_view)), 0, cos_view};
  const Lobe lobe = moments(r * r, wo, 256);
  Fit out;
  if (neighbour) out = *neighbour;
  // The axis starts at the lobe's mean direction (Heitz et al. keep it there); it is fitted
  // too: a fourth parameter that halves the L1 error at mid roughness (docs/ALGORITHM.md).
  if (!neighbour || round) out.angle = round ? 0 : std::atan2(lobe.mean.x, lobe.mean.z);
  auto cosine = [&](const std::array<double, 4>& p) {
    const double m11 = std::max(p[0], 1e-7);
    const double m22 = round ? m11 : std::max(p[1], 1e-7);
    const double m13 = round ? 0 : p[2];
    const double angle = round ? 0 : p[3];
    const D3 z{std::sin(angle), 0, std::cos(angle)};
    return Cosine({z.z, 0, -z.x}, {0, 1, 0}, z, m11, m22, m13);
  };
  const auto best = nelder_mead(
      {out.m11, out.m22, out.m13, out.angle}, round ? 1 : 4, 0.05,
      [&](const std::array<double, 4>& p) { return l1_error(cosine(p), lobe, samples); });
  const Cosine c = cosine(best);
  out.m11 = std::max(best[0], 1e-7);
  out.m22 = round ? out.m11 : std::max(best[1], 1e-7);
  out.m13 = round ? 0 : best[2];
  out.angle = round ? 0 : best[3];
  // The table keeps M^-1 scaled so that its middle entry is 1.
  const double k = 1 / c.inv[1][1];
  out.entry = {float(c.inv[0][0] * k),       float(c.inv[0][2] * k), float(c.inv[2][0] * k),
               float(c.inv[2][2] * k),       float(lobe.magnitude),  float(lobe.fresnel),
               float(l1_error(c, lobe, 128))};
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fprintf(argc < 2 ? stderr : stdout,
                 "usage: penumbra-fit-ltc OUTPUT.inc [--samples N]\n"
                 "Fits linearly transformed cosines to the GGX lobe over %d roughnesses in "
                 "[%.2f, 1] and %d view angles;\nwrites the table lib/src/shading/ltc.cpp "
                 "includes. N: samples a side of each error estimate (default 32).\n",
                 kLtcSize, kLtcMinRoughness, kLtcSize);
    return argc < 2 ? 2 : 0;
  }
  int samples = 32;
  if (argc == 4 && !std::strcmp(argv[2], "--samples")) samples = std::max(4, std::atoi(argv[3]));
  const int n = kLtcSize;
  std::vector<Fit> table(size_t(n) * n);
  auto at = [&](int i, int j) -> Fit& { return table[size_t(i) * n + size_t(j)]; };
  // The head-on column, rough to smooth.
  for (int i = n - 1; i >= 0; --i)
    at(i, 0) = fit(i, 0, i == n - 1 ? nullptr : &at(i + 1, 0), true, samples);
  // Then each row, head-on to grazing, rows in parallel.
  std::atomic<int> next_row{0}, done{0};
  auto worker = [&] {
    for (int i; (i = next_row++) < n;) {
      for (int j = 1; j < n; ++j) at(i, j) = fit(i, j, &at(i, j - 1), false, samples);
      std::fprintf(stderr, "\rpenumbra-fit-ltc: %d/%d roughnesses", ++done, n);
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < std::max(1u, std::thread::hardware_concurrency()); ++t)
    threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  std::fprintf(stderr, "\n");

  const std::string path = argv[1];
  FILE* out = std::fopen((path + ".part").c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "penumbra-fit-ltc: cannot write %s.part\n", path.c_str());
    return 1;
  }
  double worst = 0, mean = 0;
  for (const Fit& f : table) worst = std::max(worst, double(f.entry.error)), mean += f.entry.error;
  mean /= double(table.size());
  std::fprintf(out,
               "// Written by penumbra-fit-ltc (lib/src/shading/fit_ltc_main.cpp) with --samples "
               "%d: do not edit.\n// {a, b, c, d, magnitude, fresnel, L1 error} per roughness row "
               "and view column (ltc.h).\n// L1 error of the normalised lobe: mean %.4f, worst "
               "%.4f.\n",
               samples, mean, worst);
  for (int i = 0; i < n; ++i) {
    std::fprintf(out, "// roughness %.4f\n", penumbra::shading::ltc_roughness(i));
    for (int j = 0; j < n; ++j) {
      const auto& e = at(i, j).entry;
      std::fprintf(out, "{%.9g, %.9g, %.9g, %.9g, %.9g, %.9g, %.5f},\n", e.a, e.b, e.c, e.d,
                   e.magnitude, e.fresnel, e.error);
    }
  }
  if (std::fclose(out) != 0 || std::rename((path + ".part").c_str(), path.c_str()) != 0) {
    std::fprintf(stderr, "penumbra-fit-ltc: cannot write %s\n", path.c_str());
    return 1;
  }
  std::fprintf(stderr, "penumbra-fit-ltc: wrote %s (L1 error mean %.4f, worst %.4f)\n",
               path.c_str(), mean, worst);
  return 0;
}
