// Where the visibility tests go (docs/BENCHMARKS_HISTORY.md, "Lit, umbra, penumbra"). Per bench scene, a
// reference (brute force, --reference samples per light, cached in bench/cache) sorts the
// pixels into classes by its visible fraction: lit (every sample saw the light), umbra (none
// did), penumbra (between) and unlit (the light is behind the surface, or nothing was hit).
// Then each variant renders the scene back to back in this one process: its tests per pixel in
// each class, each class's share of all tests, its RMSE and penumbra error against the
// reference, its build and render time and the shaft tests' counters. One camera sample per pixel:
// the estimators alone.
//
//   build/bench/visibility_classes [--size 512] [--reference 1024] [--threads N] [--repeat R]
//                                  [--scenes dragon-rect,...] [--variants adaptive,...]
//                                  [--cache DIR] [--quick] [--hybrid]
//
// Variants: brute-100, adaptive (the defaults), and adaptive-VAR=VALUE[,VAR=VALUE...] for any
// integrator parameter (e.g. adaptive-shaft_culling=off).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench_cache.h"
#include "penumbra/color/image_io.h"
#include "penumbra/penumbra.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

struct Options {
  int size = 512, reference = 1024, threads = 0, repeat = 1;
  bool quick = false;   // the small dragon instead of the fetched one
  bool hybrid = false;  // the seed's hybrid: an oracle's per-tile choice, instead of the classes
  std::vector<std::string> scenes = {"dragon-rect", "bunny-teapot-linear", "armadillo-mixed-mirror",
                                     "grille-rect", "pebbles-small-light"};
  // Main's default before shaft culling, and the default now.
  std::vector<std::string> variants = {"brute-100", "adaptive-shaft_culling=off", "adaptive"};
  std::string cache = "bench/cache";
};

enum Class { kLit, kUmbra, kPenumbra, kUnlit, kClasses };
const char* const kClassNames[kClasses] = {"lit", "umbra", "penumbra", "unlit"};

// "brute-N", "ratio-N" (N samples per light), "adaptive", or "adaptive-NAME=VALUE,...".
IntegratorSettings variant_settings(const std::string& name) {
  IntegratorSettings s;
  for (const char* type : {"brute", "ratio"}) {  // brute-N, ratio-N: N samples per light
    const std::string prefix = std::string(type) + "-";
    if (name.rfind(prefix, 0) == 0) {
      s.type = type;
      s.set("light_samples", int64_t(std::stoi(name.substr(prefix.size()))));
      return s;
    }
  }
  if (name.rfind("adaptive", 0) != 0) throw Error("unknown variant '" + name + "'");
  s.type = "adaptive";
  if (name.size() > 8) {
    if (name[8] != '-') throw Error("unknown variant '" + name + "'");
    for (const std::string& kv : bench::split(name.substr(9), ',')) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) throw Error("variant '" + name + "': expected NAME=VALUE");
      const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
      if (key == "target_error" || key == "budget")  // a quality goal, not a parameter
        s.goal = QualityGoal{
            key == "budget" ? QualityGoal::Kind::budget : QualityGoal::Kind::target_error,
            std::stod(value), name};
      else
        s.set(key, value);  // text: checked as the parameter's kind
    }
  }
  return s;
}

// A bench render: the options' size and threads, one camera sample per pixel.
RenderParams params_at(IntegratorSettings settings, const Options& o) {
  RenderParams p;
  p.width = o.size;
  p.height = o.size;
  p.pixel_samples = 1;
  p.threads = o.threads;
  p.settings = std::move(settings);
  return p;
}

RenderResult render_at(const Scene& scene, IntegratorSettings settings, const Options& o) {
  return render(scene, params_at(std::move(settings), o));
}

Image reference(const std::string& name, const std::string& text, const Scene& scene,
                const Options& o) {
  const std::string key =
      text + "|" + std::to_string(o.size) + "|" + std::to_string(o.reference) + "|classes-v1";
  const std::string path = o.cache + "/" + name + "-classes-" + bench::cache_key(key) + ".exr";
  if (fs::exists(path)) return color::read_exr(path);
  std::fprintf(stderr, "  reference (brute force, %d samples)...\n", o.reference);
  IntegratorSettings s;
  s.type = "brute";
  s.set("light_samples", int64_t(o.reference));
  s.seed = 4242;
  Image img = render_at(scene, s, o).image;
  color::write_exr(path, img);
  return img;
}

std::vector<int> classify(const Image& ref) {
  const auto &f = ref.at("visibility.fraction").values, &a = ref.at("A").values;
  const auto &r = ref.at("R").values, &g = ref.at("G").values, &b = ref.at("B").values;
  std::vector<int> cls(f.size());
  for (size_t i = 0; i < f.size(); ++i) {
    if (!(a[i] > 0) || (f[i] >= 1 && r[i] + g[i] + b[i] <= 0))
      cls[i] = kUnlit;
    else if (f[i] >= 1)
      cls[i] = kLit;
    else if (f[i] <= 0)
      cls[i] = kUmbra;
    else
      cls[i] = kPenumbra;
  }
  return cls;
}

// A bench scene, its reference and the reference's classes of pixels.
struct BenchScene {
  Scene scene;
  Image ref;
  std::vector<int> cls;
};

BenchScene load_bench_scene(const std::string& name, const Options& o) {
  const std::string path = "data/scenes/bench/" + name + ".json";
  const std::string text = bench::scene_text(path, o.quick);
  BenchScene b{parse_json_scene(text, path, "data/scenes/bench"), {}, {}};
  b.ref = reference(name, text, b.scene, o);
  b.cls = classify(b.ref);
  return b;
}

void bench_scene(const std::string& name, const Options& o) {
  const BenchScene b = load_bench_scene(name, o);
  const Scene& scene = b.scene;
  const Image& ref = b.ref;
  const std::vector<int>& cls = b.cls;
  const std::vector<float>& mask = ref.at("visibility.fraction").values;
  double count[kClasses] = {};
  for (int c : cls) ++count[c];
  const double pixels = double(cls.size());

  std::printf("\n### %s (%dx%d, %.0f triangles)\n\n", name.c_str(), o.size, o.size,
              double(scene.triangle_count()));
  std::printf("Pixels: lit %.1f%%, umbra %.1f%%, penumbra %.1f%%, unlit or empty %.1f%%.\n\n",
              100 * count[kLit] / pixels, 100 * count[kUmbra] / pixels,
              100 * count[kPenumbra] / pixels, 100 * count[kUnlit] / pixels);
  std::printf(
      "| variant | tests/px | lit | umbra | penumbra | share of tests lit / umbra / penumbra | "
      "RMSE | penumbra error | build + render s | shaft tests | proven lit | pilot tests/px |\n"
      "|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|\n");
  // Times: the median of --repeat rounds, each round rendering every variant in turn, so that
  // a slow moment of the machine falls on all of them. Build and render: the occluder tree of
  // shaft culling is built with the scene's BVH. Counts and images do not change between rounds.
  std::vector<std::vector<double>> times(o.variants.size());
  std::vector<RenderResult> results(o.variants.size());
  for (int round = 0; round < o.repeat; ++round)
    for (size_t k = 0; k < o.variants.size(); ++k) {
      const Stopwatch clock;
      results[k] = render_at(scene, variant_settings(o.variants[k]), o);
      times[k].push_back(clock.seconds());
    }
  for (size_t k = 0; k < o.variants.size(); ++k) {
    const std::string& v = o.variants[k];
    const RenderResult& r = results[k];
    std::sort(times[k].begin(), times[k].end());
    const double seconds = times[k][times[k].size() / 2];
    const std::vector<float>& tests = r.image.at("visibility.tests").values;
    double sum[kClasses] = {}, all = 0;
    for (size_t i = 0; i < tests.size(); ++i) sum[cls[i]] += tests[i], all += tests[i];
    const ImageMetrics m = compare_images(r.image, ref, &mask);
    std::string label = v;
    for (const auto& [key, value] : r.stats.parameters)
      if (key == "shaft_culling" && v.find("shaft_culling") == std::string::npos)
        label += " (shafts " + parameter_text(value) + ")";
    auto per = [&](int c) { return count[c] > 0 ? sum[c] / count[c] : 0.0; };
    auto share = [&](int c) { return all > 0 ? 100 * sum[c] / all : 0.0; };
    std::printf(
        "| %s | %.2f | %.2f | %.2f | %.2f | %.0f%% / %.0f%% / %.0f%% | %.3g | %.2f%% | %.3f | "
        "%llu | %llu | %s |\n",
        label.c_str(), all / pixels, per(kLit), per(kUmbra), per(kPenumbra), share(kLit),
        share(kUmbra), share(kPenumbra), m.rmse, 100 * m.penumbra_relative_rmse.value_or(0),
        seconds, (unsigned long long)r.stats.counter("shaft_tests"),
        (unsigned long long)r.stats.counter("proven_lit_points"),
        r.stats.pilot
            ? (std::to_string(double(r.stats.pilot->visibility_tests) / pixels).substr(0, 5) +
               " (" + r.stats.pilot->parameter + " " +
               std::to_string(r.stats.pilot->value).substr(0, 7) + ")")
                  .c_str()
            : "-");
    std::fflush(stdout);
  }
}

// ---- the seed's hybrid: an oracle's choice per tile between the adaptive and the ratio
// estimator (docs/BENCHMARKS_HISTORY.md, "The seed's hybrid") ----------------------------------------

// Deals the tiles in order to one render thread and notes when each ends: the time between two
// calls of next() is a tile's.
class TimedTiles final : public TileSource {
 public:
  std::optional<size_t> next(size_t count, size_t end) override {
    const double now = clock_.seconds();
    if (place_ > 0) seconds_.push_back(now - last_);
    last_ = now;
    if (place_ >= std::min(count, end)) return std::nullopt;
    return place_++;
  }
  const std::vector<double>& seconds() const { return seconds_; }  // in the order done

 private:
  Stopwatch clock_;
  double last_ = 0;
  size_t place_ = 0;
  std::vector<double> seconds_;
};

// Per tile of a one-thread render: its seconds and its squared error against the reference.
struct TileCosts {
  std::vector<double> seconds, squared_error;
  std::vector<bool> penumbra;  // the tile holds a penumbra pixel of the reference
  double tests_per_pixel = 0;
};

TileCosts tile_costs(const Scene& scene, const std::string& variant, const Image& ref,
                     const std::vector<int>& cls, const Options& o) {
  RenderParams p = params_at(variant_settings(variant), o);
  p.threads = 1;
  p.tile_size = 32;  // the shafts' regions
  TimedTiles timed;
  p.tile_source = &timed;
  const RenderResult r = render(scene, p);
  const size_t tiles = r.stats.tile_count;
  TileCosts c;
  c.seconds.assign(tiles, 0), c.squared_error.assign(tiles, 0), c.penumbra.assign(tiles, false);
  for (size_t k = 0; k < r.stats.tiles.size() && k < timed.seconds().size(); ++k)
    c.seconds[r.stats.tiles[k]] = timed.seconds()[k];
  const char* channels[] = {"R", "G", "B"};
  for (size_t t = 0; t < tiles; ++t) {
    const TileRect rect = tile_rect(r.stats, t);
    for (int y = rect.y0; y < rect.y0 + rect.height; ++y)
      for (int x = rect.x0; x < rect.x0 + rect.width; ++x) {
        const size_t i = size_t(y) * size_t(o.size) + size_t(x);
        for (const char* ch : channels) {
          const double e = double(r.image.at(ch).values[i]) - double(ref.at(ch).values[i]);
          c.squared_error[t] += e * e;
        }
        c.penumbra[t] = c.penumbra[t] || cls[i] == kPenumbra;
      }
  }
  c.tests_per_pixel = double(r.stats.visibility_tests) / (double(o.size) * double(o.size));
  return c;
}

// The oracle knows each tile's error (from the reference) and takes the cheaper of the
// adaptive estimator and the ratio estimator at the samples that match the adaptive's squared
// error there (the ratio's error is noise: its square falls as 1/N, from ratio-16's). Its time
// is an upper bound on what any real rule for switching per tile could save.
void bench_hybrid(const std::string& name, const Options& o) {
  const BenchScene b = load_bench_scene(name, o);
  const TileCosts a = tile_costs(b.scene, "adaptive", b.ref, b.cls, o);
  const int ns[] = {1, 16, 64};
  std::vector<TileCosts> ratio;
  for (int n : ns)
    ratio.push_back(tile_costs(b.scene, "ratio-" + std::to_string(n), b.ref, b.cls, o));
  // A tile's ratio-estimator seconds at n samples: piecewise linear through 1, 16 and 64.
  auto ratio_seconds = [&](size_t t, double n) {
    const double s1 = ratio[0].seconds[t], s16 = ratio[1].seconds[t], s64 = ratio[2].seconds[t];
    return n <= 16 ? s1 + (s16 - s1) * (n - 1) / 15 : s16 + (s64 - s16) * (n - 16) / 48;
  };
  double adaptive = 0, oracle = 0, ratio_alone = 0;
  size_t switched = 0, switched_penumbra = 0, tiles_penumbra = 0;
  const size_t tiles = a.seconds.size();
  for (size_t t = 0; t < tiles; ++t) {
    adaptive += a.seconds[t];
    tiles_penumbra += a.penumbra[t];
    const double sa = a.squared_error[t], sr = ratio[1].squared_error[t];
    // Samples for the adaptive's error: one where neither errs (lit or umbra throughout),
    // none can do where the adaptive is exact and the ratio's 16 samples are not.
    double n = 1;
    if (sr > 0) n = sa > 0 ? std::max(1.0, std::ceil(16 * sr / sa)) : INFINITY;
    const double r = std::isfinite(n) ? ratio_seconds(t, n) : INFINITY;
    ratio_alone += r;
    if (r < a.seconds[t]) {
      oracle += r;
      ++switched;
      switched_penumbra += a.penumbra[t];
    } else {
      oracle += a.seconds[t];
    }
  }
  char alone[32] = "- (some tile it cannot match)";
  if (std::isfinite(ratio_alone)) std::snprintf(alone, sizeof alone, "%.3f", ratio_alone);
  std::printf(
      "| %s | %.3f | %s | %.3f (%.1f%%) | %zu of %zu (%zu of the %zu with penumbra) | %.2f / "
      "%.2f / %.2f / %.2f |\n",
      name.c_str(), adaptive, alone, oracle, 100 * (1 - oracle / adaptive), switched, tiles,
      switched_penumbra, tiles_penumbra, a.tests_per_pixel, ratio[0].tests_per_pixel,
      ratio[1].tests_per_pixel, ratio[2].tests_per_pixel);
  std::fflush(stdout);
}

bool parse(int argc, char** argv, Options& o, int& exit_code) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--size")
      o.size = std::stoi(next());
    else if (a == "--reference")
      o.reference = std::stoi(next());
    else if (a == "--threads")
      o.threads = std::stoi(next());
    else if (a == "--repeat")
      o.repeat = std::max(1, std::stoi(next()));
    else if (a == "--scenes")
      o.scenes = bench::split(next(), ',');
    else if (a == "--variants")
      o.variants = bench::split(next(), ' ');
    else if (a == "--cache")
      o.cache = next();
    else if (a == "--quick")
      o.quick = true;
    else if (a == "--hybrid")
      o.hybrid = true;
    else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: visibility_classes [--size 512] [--reference 1024] [--threads N] [--repeat R]\n"
          "                          [--scenes a,b,...] [--variants 'v1 v2 ...'] [--cache DIR]\n"
          "                          [--quick] [--hybrid]\n"
          "Sorts each bench scene's pixels into lit, umbra and penumbra by a brute-force\n"
          "reference and prints, per variant (brute-100, adaptive, adaptive-NAME=VALUE,...),\n"
          "the tests per pixel in each class, the errors and the shaft counters.\n"
          "--hybrid: instead, one-thread renders timed tile by tile: the adaptive estimator\n"
          "against the ratio estimator at the samples that match its error in each tile, and\n"
          "what an oracle choosing per tile would save (the seed's hybrid).\n");
      exit_code = 0;
      return false;
    } else
      throw Error("unknown option '" + a + "' (see --help)");
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    int exit_code = 0;
    if (!parse(argc, argv, o, exit_code)) return exit_code;
    fs::create_directories(o.cache);
    std::printf("Reference: brute force, %d samples per light; one camera sample per pixel.\n",
                o.reference);
    if (o.hybrid)
      std::printf(
          "\n| scene | adaptive s | ratio alone s | oracle hybrid s (saved) | tiles switched to "
          "ratio | tests/px: adaptive / ratio-1 / ratio-16 / ratio-64 |\n"
          "|---|---:|---:|---:|---|---|\n");
    for (const std::string& name : o.scenes)
      o.hybrid ? bench_hybrid(name, o) : bench_scene(name, o);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "visibility_classes: %s\n", e.what());
    return 1;
  }
}
