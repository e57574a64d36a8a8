// The benchmark suite (docs/DESIGN.md §3-4): for each benchmark scene, a converged reference (brute
// force, 4096 samples, cached), brute force at 100 samples and every other integrator, all
// compared with the reference; the equal-error brute-force sample count of each render (from
// brute-force renders at several N and 3 seeds, fitted as a power law); visibility tests, time
// and peak memory. Writes a markdown report and pictures. Renders of one scene run back to back
// in this one process, so their time ratios are comparable.
//
//   build/bench/penumbra_bench [--quick] [--scenes a,b] [--report docs/bench-results.md]
//                              [--images docs/images] [--threads N]

#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "bench_cache.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/penumbra.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

struct Options {
  bool quick = false;
  std::vector<std::string> scenes = {"dragon-rect", "bunny-teapot-linear", "armadillo-mixed-mirror",
                                     "grille-rect"};
  std::string report = "docs/bench-results.md";
  std::string images = "docs/images";
  std::string cache = "bench/cache";
  int threads = 0;
  int resolution = 0;  // 0: 1024 (256 quick)
};

struct Variant {
  std::string name, description;
  IntegratorSettings settings;
};

struct Run {
  std::string variant;
  RenderStats stats;
  ImageMetrics metrics;
  double seconds = 0;
  double tests_per_pixel = 0;
  double equal_error_n = 0;
  double brute_penumbra_same_tests = 0;  // brute force's penumbra error at this run's tests/px
  Image image;
};

// A piecewise-linear function of log x through (xs, ys) in log-log, extrapolated with the end
// segments' slopes. xs ascending.
double log_log_interpolate(const std::vector<double>& log_x, const std::vector<double>& log_y,
                           double x) {
  const double lx = std::log(std::max(x, 1e-12));
  size_t i = 0;
  while (i + 2 < log_x.size() && lx > log_x[i + 1]) ++i;
  const double t = (lx - log_x[i]) / (log_x[i + 1] - log_x[i]);
  return std::exp(log_y[i] + t * (log_y[i + 1] - log_y[i]));
}

// Error against visibility tests per pixel as an SVG plot (log-log): the brute-force curve, the
// sweep's points, the defaults marked.
std::string sweep_svg(const std::vector<std::pair<double, double>>& brute,
                      const std::vector<std::pair<double, double>>& sweep,
                      std::pair<double, double> defaults, const std::string& title) {
  double x0 = 1e30, x1 = 0, y0 = 1e30, y1 = 0;
  auto extend = [&](std::pair<double, double> p) {
    x0 = std::min(x0, p.first), x1 = std::max(x1, p.first);
    y0 = std::min(y0, p.second), y1 = std::max(y1, p.second);
  };
  for (auto p : brute) extend(p);
  for (auto p : sweep) extend(p);
  extend(defaults);
  const double lx0 = std::floor(std::log10(x0)), lx1 = std::ceil(std::log10(x1));
  const double ly0 = std::floor(std::log10(y0)), ly1 = std::ceil(std::log10(y1));
  const int W = 560, H = 380, L = 70, R = 20, T = 30, B = 50;
  auto X = [&](double x) { return L + (std::log10(x) - lx0) / (lx1 - lx0) * (W - L - R); };
  auto Y = [&](double y) { return H - B - (std::log10(y) - ly0) / (ly1 - ly0) * (H - T - B); };
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
       "fill='white'/>\n<text x='"
    << L << "' y='18' font-size='14'>" << title << "</text>\n";
  for (double e = lx0; e <= lx1; ++e)
    s << "<line x1='" << X(std::pow(10, e)) << "' y1='" << T << "' x2='" << X(std::pow(10, e))
      << "' y2='" << H - B << "' stroke='#ddd'/><text x='" << X(std::pow(10, e)) - 10 << "' y='"
      << H - B + 16 << "'>1e" << e << "</text>\n";
  for (double e = ly0; e <= ly1; ++e)
    s << "<line x1='" << L << "' y1='" << Y(std::pow(10, e)) << "' x2='" << W - R << "' y2='"
      << Y(std::pow(10, e)) << "' stroke='#ddd'/><text x='" << L - 40 << "' y='"
      << Y(std::pow(10, e)) + 4 << "'>1e" << e << "</text>\n";
  s << "<text x='" << (W + L) / 2 - 80 << "' y='" << H - 10
    << "'>visibility tests per pixel</text><text x='12' y='" << T + 10 << "'>RMSE</text>\n";
  s << "<polyline fill='none' stroke='#c33' stroke-width='2' points='";
  for (auto p : brute) s << X(p.first) << "," << Y(p.second) << " ";
  s << "'/>\n";
  for (auto p : sweep)
    s << "<circle cx='" << X(p.first) << "' cy='" << Y(p.second) << "' r='4' fill='#36c'/>\n";
  s << "<rect x='" << X(defaults.first) - 6 << "' y='" << Y(defaults.second) - 6
    << "' width='12' height='12' fill='none' stroke='black' stroke-width='2'/>\n";
  s << "<text x='" << W - R - 190 << "' y='" << T + 14
    << "' fill='#c33'>brute force (N = 8 .. 1024)</text><text x='" << W - R - 190 << "' y='"
    << T + 30 << "' fill='#36c'>adaptive sweep</text><text x='" << W - R - 190 << "' y='" << T + 46
    << "'>[ ] the defaults</text>\n</svg>\n";
  return s.str();
}

using bench::read_text;

std::vector<Variant> variants() {
  auto adaptive = [](std::function<void(IntegratorSettings&)> edit) {
    IntegratorSettings s;
    s.type = "adaptive";
    edit(s);
    return s;
  };
  IntegratorSettings brute, ratio;
  brute.type = "brute", brute.set("light_samples", int64_t(100));
  ratio.type = "ratio", ratio.set("light_samples", int64_t(100));
  return {{"brute-100", "brute force, 100 samples per light", brute},
          {"ratio-100", "ratio estimator, 100 samples per light", ratio},
          {"adaptive", "adaptive, defaults (corner samples, packets, 8x8 blocks)",
           adaptive([](auto&) {})},
          {"adaptive-paper", "adaptive, the paper's jittered samples inside patches",
           adaptive([](auto& s) { s.set("patch_samples", "jittered"); })},
          {"adaptive-even", "adaptive, equal-angle / equal-form-factor splits",
           adaptive([](auto& s) { s.set("split", "even"); })},
          {"adaptive-no-packets", "adaptive, one point at a time",
           adaptive([](auto& s) { s.set("packets", false); })},
          {"adaptive-no-blocks", "adaptive, no block classification",
           adaptive([](auto& s) { s.set("blocks", "off"); })},
          {"adaptive-bvi", "adaptive, boundary-value illumination on",
           adaptive([](auto& s) { s.set("boundary_value", true); })},
          {"adaptive-no-guard", "adaptive, no thin-occluder guard (no probes, no fallback)",
           adaptive([](auto& s) { s.set("complex_samples", int64_t(0)); })}};
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

Run render_run(const Scene& scene, const Variant& v, const Options& o, int res) {
  RenderParams p;
  p.settings = v.settings;
  p.width = res, p.height = res;
  p.threads = o.threads;
  // The integrators compared as such: one camera ray a pixel (bench/antialiasing measures AA).
  p.pixel_samples = 1;
  const Stopwatch clock;
  RenderResult r = render(scene, p);
  Run run;
  run.variant = v.name;
  run.seconds = clock.seconds() - r.stats.build_seconds;
  run.stats = r.stats;
  run.tests_per_pixel = double(r.stats.visibility_tests) / (double(res) * res);
  run.image = std::move(r.image);
  return run;
}

// Display-encoded 8-bit RGBA of an image through the bundled config's sRGB / Standard view.
std::vector<uint8_t> display(const Image& img) {
  static color::OutputTransform t = [] {
    color::OutputTransformParams p;
    p.config = color::bundled_config_path();
    p.display = "sRGB";
    p.view = "Standard";
    return color::OutputTransform(p);
  }();
  return t.to_8bit(img);
}

// Places images side by side with a 4-pixel gap.
std::vector<uint8_t> side_by_side(const std::vector<std::vector<uint8_t>>& parts, int w, int h,
                                  int& out_w) {
  const int gap = 4, n = int(parts.size());
  out_w = n * w + (n - 1) * gap;
  std::vector<uint8_t> out(size_t(out_w) * h * 4, 255);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < h; ++y)
      std::copy_n(&parts[k][size_t(y) * w * 4], size_t(w) * 4,
                  &out[(size_t(y) * out_w + size_t(k) * (w + gap)) * 4]);
  return out;
}

// Writes `parts` side by side as a PNG; above 512 pixels a side, at half resolution (2x2 box
// filter), which keeps the noisy error maps of a 1024x1024 run under a few MiB. The penumbra
// crop carries the full-resolution detail.
void write_strip(const std::string& path, const std::vector<std::vector<uint8_t>>& parts, int w,
                 int h) {
  int cw = 0;
  std::vector<uint8_t> strip = side_by_side(parts, w, h, cw);
  if (w <= 512) {
    color::write_png(path, cw, h, strip);
    return;
  }
  const int hw = cw / 2, hh = h / 2;
  std::vector<uint8_t> half(size_t(hw) * hh * 4);
  for (int y = 0; y < hh; ++y)
    for (int x = 0; x < hw; ++x)
      for (int c = 0; c < 4; ++c) {
        int sum = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            sum += strip[(size_t(2 * y + dy) * cw + size_t(2 * x + dx)) * 4 + c];
        half[(size_t(y) * hw + x) * 4 + c] = uint8_t((sum + 2) / 4);
      }
  color::write_png(path, hw, hh, half);
}

// The crop window of side c with the most penumbra pixels, scaled up 2x (nearest).
std::vector<uint8_t> crop(const std::vector<uint8_t>& rgba, int w, int x0, int y0, int c) {
  std::vector<uint8_t> out(size_t(4) * c * c * 4);
  for (int y = 0; y < 2 * c; ++y)
    for (int x = 0; x < 2 * c; ++x)
      std::copy_n(&rgba[(size_t(y0 + y / 2) * w + size_t(x0 + x / 2)) * 4], 4,
                  &out[(size_t(y) * 2 * c + x) * 4]);
  return out;
}

std::pair<int, int> penumbra_window(const std::vector<float>& fraction, int w, int h, int c) {
  int best = -1, bx = 0, by = 0;
  for (int y = 0; y + c <= h; y += c / 4)
    for (int x = 0; x + c <= w; x += c / 4) {
      int count = 0;
      for (int j = y; j < y + c; j += 2)
        for (int i = x; i < x + c; i += 2) {
          float f = fraction[size_t(j) * w + i];
          count += f > 0.01f && f < 0.99f;
        }
      if (count > best) best = count, bx = x, by = y;
    }
  return {bx, by};
}

// Brute force at several N (and seeds) against the reference: the yardstick every other render
// is measured with.
struct BruteCurve {
  std::vector<int> n;
  std::vector<double> log_n, log_err, log_pen, seconds, tests_per_sample_at;
  double slope = 0;             // error ~ N^slope
  double c = 0, d = 0;          // seconds = c + d N, least squares
  double tests_per_sample = 0;  // visibility tests per pixel per light sample

  // The brute-force sample count with the given RMSE: piecewise-linear interpolation of log
  // error over log N, extrapolated with the end segments' slopes.
  double equal_error_n(double rmse) const {
    const double le = std::log(std::max(rmse, 1e-12));
    size_t i = 0;
    while (i + 2 < log_n.size() && le < log_err[i + 1]) ++i;
    const double t = (le - log_err[i]) / (log_err[i + 1] - log_err[i]);
    return std::exp(log_n[i] + t * (log_n[i + 1] - log_n[i]));
  }
  double seconds_at(double n_eq) const { return std::max(0.0, c + d * n_eq); }
};

// What one scene's renders share: the scene, its reference and the brute-force curve.
struct SceneBench {
  std::string name;
  Scene scene;
  double load_seconds = 0;
  Image reference;
  const std::vector<float>* mask = nullptr;  // the reference's visible fraction
  BruteCurve curve;
};

struct Plan {
  int res = 1024;
  int ref_spp = 4096;
  std::vector<int> curve_n;
  int seeds = 3;
};

// Returns false when the program should exit with `exit_code` (help, or a bad option).
bool parse_options(int argc, char** argv, Options& o, int& exit_code) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError(a + " needs a value");
      return argv[++i];
    };
    if (a == "--quick")
      o.quick = true;
    else if (a == "--report")
      o.report = next();
    else if (a == "--images")
      o.images = next();
    else if (a == "--cache")
      o.cache = next();
    else if (a == "--threads")
      o.threads = std::stoi(next());
    else if (a == "--resolution")
      o.resolution = std::stoi(next());
    else if (a == "--scenes") {
      o.scenes.clear();
      std::stringstream ss(next());
      for (std::string s; std::getline(ss, s, ',');) o.scenes.push_back(s);
    } else if (a == "--help" || a == "-h") {
      std::printf(
          "usage: penumbra_bench [--quick] [--scenes a,b,...] [--report FILE.md] [--images DIR]\n"
          "                      [--cache DIR] [--threads N] [--resolution R]\n"
          "Renders every benchmark scene with every integrator against a cached reference and\n"
          "writes a markdown table and pictures. --quick: 256x256, 1024-sample references,\n"
          "the small dragon. Run from the repository root.\n");
      exit_code = 0;
      return false;
    } else {
      std::fprintf(stderr, "penumbra_bench: unknown option %s\n", a.c_str());
      exit_code = 2;
      return false;
    }
  }
  return true;
}

std::vector<std::string> names_of(const std::vector<int>& values) {
  std::vector<std::string> names;
  for (int v : values) names.push_back(std::to_string(v));
  return names;
}

void write_preamble(std::ostream& md, const Options& o, const Plan& plan) {
  md << "<!-- generated by build/bench/penumbra_bench" << (o.quick ? " --quick" : "") << " -->\n";
  md << "Resolution " << plan.res << "x" << plan.res << ", reference: brute force " << plan.ref_spp
     << " samples per light (cached). Equal-error N: the brute-force sample count with the same "
        "RMSE, from a piecewise log-log interpolation of brute force at N = "
     << join(names_of(plan.curve_n), ", ") << " (" << plan.seeds
     << " seeds each). Ratios are brute force at that N over the render (higher is better).\n\n";
  md << "Integrators:\n\n";
  for (const Variant& v : variants()) md << "- `" << v.name << "`: " << v.description << "\n";
  md << "\n";
}

// The converged reference, cached under a hash of everything that determines it.
Image reference_image(const SceneBench& b, const std::string& text, const Options& o,
                      const Plan& plan) {
  const std::string key =
      text + "|" + std::to_string(plan.res) + "|" + std::to_string(plan.ref_spp) + "|ref-v1";
  const std::string ref_path = o.cache + "/" + b.name + "-" + bench::cache_key(key) + ".exr";
  if (fs::exists(ref_path)) return color::read_exr(ref_path);
  std::fprintf(stderr, "  reference (%d samples)...\n", plan.ref_spp);
  Variant v{"reference", "", {}};
  v.settings.type = "brute", v.settings.set("light_samples", int64_t(plan.ref_spp)),
  v.settings.seed = 4242;
  Image reference = render_run(b.scene, v, o, plan.res).image;
  color::write_exr(ref_path, reference);
  return reference;
}

BruteCurve brute_curve(const SceneBench& b, const Options& o, const Plan& plan) {
  BruteCurve k;
  k.n = plan.curve_n;
  for (int n : plan.curve_n) {
    double err = 0, pen = 0, secs = 0, tests = 0;
    for (int s = 0; s < plan.seeds; ++s) {
      Variant v{"curve", "", {}};
      v.settings.type = "brute", v.settings.set("light_samples", int64_t(n)),
      v.settings.seed = uint64_t(100 + s);
      Run r = render_run(b.scene, v, o, plan.res);
      const ImageMetrics m = compare_images(r.image, b.reference, b.mask);
      err += m.rmse / plan.seeds;
      pen += m.penumbra_relative_rmse.value_or(0) / plan.seeds;
      secs += r.seconds / plan.seeds;
      tests += r.tests_per_pixel / plan.seeds;
    }
    k.log_n.push_back(std::log(n));
    k.log_err.push_back(std::log(err));
    k.log_pen.push_back(std::log(std::max(pen, 1e-12)));
    k.seconds.push_back(secs);
    k.tests_per_sample_at.push_back(tests / n);
    std::fprintf(stderr, "  brute %d: rmse %.3g, %.3fs\n", n, err, secs);
  }
  k.slope = (k.log_err.back() - k.log_err.front()) / (k.log_n.back() - k.log_n.front());
  const double count = double(k.n.size());
  double mx = 0, my = 0;
  for (size_t i = 0; i < k.n.size(); ++i) mx += k.n[i] / count, my += k.seconds[i] / count;
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < k.n.size(); ++i)
    sxy += (k.n[i] - mx) * (k.seconds[i] - my), sxx += (k.n[i] - mx) * (k.n[i] - mx);
  k.d = sxy / sxx;
  k.c = my - k.d * mx;
  for (double t : k.tests_per_sample_at) k.tests_per_sample += t / count;
  return k;
}

// One render measured against the reference and the brute-force curve.
Run measured_run(const SceneBench& b, const Variant& v, const Options& o, const Plan& plan) {
  Run r = render_run(b.scene, v, o, plan.res);
  r.metrics = compare_images(r.image, b.reference, b.mask);
  r.equal_error_n = b.curve.equal_error_n(r.metrics.rmse);
  r.brute_penumbra_same_tests = log_log_interpolate(
      b.curve.log_n, b.curve.log_pen, r.tests_per_pixel / std::max(b.curve.tests_per_sample, 1e-9));
  return r;
}

void write_table(std::ostream& md, const SceneBench& b, const std::vector<Run>& runs) {
  const BruteCurve& k = b.curve;
  md << "### " << b.name << "\n\n"
     << b.scene.triangle_count() << " triangles, " << b.scene.lights.size() << " light(s); load "
     << std::fixed;
  md.precision(2);
  md << b.load_seconds << " s, BVH build " << runs[0].stats.build_seconds
     << " s; peak memory of the bench process so far " << peak_rss_mib()
     << " MiB; brute-force error ~ N^" << k.slope << " over the curve.\n\n";
  md << "| integrator | tests/px | time (s) | RMSE | relMSE | SSIM | penumbra rel. RMSE | "
        "brute penumbra at same tests | equal-error N | tests ratio | time ratio |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Run& r : runs) {
    const double n_eq = r.equal_error_n;
    char row[512];
    std::snprintf(row, sizeof row,
                  "| %s | %.2f | %.3f | %.3e | %.3e | %.5f | %.2f%% | %.2f%% | %.0f | %.1fx | "
                  "%.1fx |\n",
                  r.variant.c_str(), r.tests_per_pixel, r.seconds, r.metrics.rmse, r.metrics.relmse,
                  r.metrics.ssim, 100 * r.metrics.penumbra_relative_rmse.value_or(0),
                  100 * r.brute_penumbra_same_tests, n_eq,
                  k.tests_per_sample * n_eq / std::max(r.tests_per_pixel, 1e-9),
                  k.seconds_at(n_eq) / std::max(r.seconds, 1e-9));
    md << row;
  }
  md << "\n";
}

// The knobs: noise threshold x illumination threshold (0: the fixed 9 initial patches), as a
// table and a plot against the brute-force curve.
void write_sweep(std::ostream& md, const SceneBench& b, const Run& defaults, const Options& o,
                 const Plan& plan) {
  const std::vector<double> noise =
      o.quick ? std::vector<double>{0.25, 1.0} : std::vector<double>{0.125, 0.25, 0.5, 1, 2};
  const std::vector<double> illum =
      o.quick ? std::vector<double>{0, 0.02} : std::vector<double>{0, 0.05, 0.02, 0.01};
  std::vector<std::pair<double, double>> brute_pts, sweep_pts;
  for (size_t i = 0; i < b.curve.n.size(); ++i)
    brute_pts.push_back(
        {b.curve.tests_per_sample_at[i] * b.curve.n[i], std::exp(b.curve.log_err[i])});
  md << "Sweep of the adaptive integrator's thresholds (other settings at their defaults; "
        "illumination threshold 0 = the fixed 9 initial patches):\n\n"
        "| noise threshold | illumination threshold | tests/px | RMSE | penumbra rel. RMSE | "
        "equal-error N |\n|---:|---:|---:|---:|---:|---:|\n";
  for (double nt : noise)
    for (double it : illum) {
      Variant v{"sweep", "", {}};
      v.settings.type = "adaptive";
      v.settings.set("noise_threshold", nt);
      v.settings.set("illumination_threshold", it);
      const Run r = measured_run(b, v, o, plan);
      sweep_pts.push_back({r.tests_per_pixel, r.metrics.rmse});
      char row[256];
      std::snprintf(row, sizeof row, "| %.3g | %.3g | %.2f | %.3e | %.2f%% | %.0f |\n", nt, it,
                    r.tests_per_pixel, r.metrics.rmse,
                    100 * r.metrics.penumbra_relative_rmse.value_or(0), r.equal_error_n);
      md << row;
      std::fprintf(stderr, "  sweep noise %.3g illum %.3g: %.2f tests/px rmse %.3g\n", nt, it,
                   r.tests_per_pixel, r.metrics.rmse);
    }
  const std::string svg = o.images + "/" + b.name + (o.quick ? "-quick" : "") + "-sweep.svg";
  write_text_file_atomically(
      svg, sweep_svg(brute_pts, sweep_pts, {defaults.tests_per_pixel, defaults.metrics.rmse},
                     b.name + ": RMSE vs visibility tests"));
  md << "\n![" << b.name << " sweep](images/" << fs::path(svg).filename().string() << ")\n\n";
}

// Pictures: reference | brute-100 | adaptive | adaptive-paper, their error maps, their tests
// maps and crops of the penumbra.
void write_pictures(std::ostream& md, const SceneBench& b, const Run& brute, const Run& adaptive,
                    const Run& paper, const Options& o, int res) {
  const int w = res, h = res;
  auto ref8 = display(b.reference), brute8 = display(brute.image), adapt8 = display(adaptive.image),
       paper8 = display(paper.image);
  const std::string prefix = o.images + "/" + b.name + (o.quick ? "-quick" : "");
  write_strip(prefix + "-renders.png", {ref8, brute8, adapt8, paper8}, w, h);
  write_strip(prefix + "-errors.png",
              {error_heatmap(b.reference, b.reference), error_heatmap(brute.image, b.reference),
               error_heatmap(adaptive.image, b.reference), error_heatmap(paper.image, b.reference)},
              w, h);
  float max_tests = 1;
  for (const Run* r : {&adaptive, &brute})
    for (float t : r->image.at("visibility.tests").values) max_tests = std::max(max_tests, t);
  write_strip(prefix + "-tests.png",
              {false_colour(std::vector<float>(size_t(w) * h, 0.0f), max_tests),
               false_colour(brute.image.at("visibility.tests").values, max_tests),
               false_colour(adaptive.image.at("visibility.tests").values, max_tests),
               false_colour(paper.image.at("visibility.tests").values, max_tests)},
              w, h);
  const int cs = std::max(32, res / 8);
  auto [px, py] = penumbra_window(*b.mask, w, h, cs);
  int ccw = 0;
  auto crops = side_by_side({crop(ref8, w, px, py, cs), crop(brute8, w, px, py, cs),
                             crop(adapt8, w, px, py, cs), crop(paper8, w, px, py, cs)},
                            2 * cs, 2 * cs, ccw);
  color::write_png(prefix + "-penumbra-crop.png", ccw, 2 * cs, crops);
  const std::string rel = fs::path(prefix).filename().string();
  md << "Left to right: reference, brute-100, adaptive, adaptive-paper. Renders, relative "
        "error (white = 20%), visibility tests per pixel (white = "
     << int(max_tests) << ")" << (res > 512 ? ", at half resolution," : "")
     << " and a 2x crop of the penumbra at (" << px << ", " << py << "):\n\n";
  for (const char* kind : {"renders", "errors", "tests", "penumbra-crop"})
    md << "![" << b.name << " " << kind << "](images/" << rel << "-" << kind << ".png)\n";
  md << "\n";
}

void bench_scene(std::ostream& md, const std::string& name, const Options& o, const Plan& plan) {
  const std::string path = std::string("data/scenes/bench/") + name + ".json";
  const std::string text = bench::scene_text(path, o.quick);
  SceneBench b;
  b.name = name;
  const Stopwatch load;
  b.scene = parse_json_scene(text, path, "data/scenes/bench");
  b.load_seconds = load.seconds();
  std::fprintf(stderr, "%s: %zu triangles\n", name.c_str(), b.scene.triangle_count());
  b.reference = reference_image(b, text, o, plan);
  b.mask = &b.reference.at("visibility.fraction").values;
  b.curve = brute_curve(b, o, plan);

  std::vector<Run> runs;
  for (const Variant& v : variants()) {
    Run r = measured_run(b, v, o, plan);
    std::fprintf(stderr, "  %-20s %7.2f tests/px  %.3fs  rmse %.3g  penumbra %.2f%%  N_eq %.0f\n",
                 v.name.c_str(), r.tests_per_pixel, r.seconds, r.metrics.rmse,
                 100 * r.metrics.penumbra_relative_rmse.value_or(0), r.equal_error_n);
    runs.push_back(std::move(r));
  }
  write_table(md, b, runs);
  const Run &brute = runs[0], &adaptive = runs[2], &paper = runs[3];
  write_sweep(md, b, adaptive, o, plan);
  write_pictures(md, b, brute, adaptive, paper, o, plan.res);
}

// An existing report with markers gets only its marked section replaced.
void write_report(const std::string& path, const std::string& section) {
  std::string out = section;
  const std::string begin = "<!-- bench:begin -->", end = "<!-- bench:end -->";
  if (fs::exists(path)) {
    std::string old = read_text(path);
    size_t b0 = old.find(begin), e0 = old.find(end);
    if (b0 != std::string::npos && e0 != std::string::npos && e0 > b0)
      out = old.substr(0, b0 + begin.size()) + "\n" + out + old.substr(e0);
  }
  write_text_file_atomically(path, out);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    int exit_code = 0;
    if (!parse_options(argc, argv, o, exit_code)) return exit_code;
    Plan plan;
    plan.res = o.resolution ? o.resolution : (o.quick ? 256 : 1024);
    plan.ref_spp = o.quick ? 1024 : 4096;
    plan.curve_n =
        o.quick ? std::vector<int>{8, 32, 100, 256} : std::vector<int>{8, 32, 100, 256, 1024};
    fs::create_directories(o.cache);
    fs::create_directories(o.images);
    std::ostringstream md;
    write_preamble(md, o, plan);
    for (const std::string& name : o.scenes) bench_scene(md, name, o, plan);
    write_report(o.report, md.str());
    std::printf("wrote %s\n", o.report.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra_bench: %s\n", e.what());
    return 1;
  }
}
