// Where the visibility tests go (docs/BENCHMARKS.md, "Lit, umbra, penumbra"). Per bench scene, a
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
//                                  [--cache DIR] [--quick]
//
// Variants: brute-100, adaptive (the defaults), and adaptive-VAR=VALUE[,VAR=VALUE...] for any
// integrator parameter (e.g. adaptive-shaft_culling=off).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
  bool quick = false;  // the small dragon instead of the fetched one
  std::vector<std::string> scenes = {"dragon-rect", "bunny-teapot-linear", "armadillo-mixed-mirror",
                                     "grille-rect", "pebbles-small-light"};
  // Main's default before shaft culling, and the default now.
  std::vector<std::string> variants = {"brute-100", "adaptive-shaft_culling=off", "adaptive"};
  std::string cache = "bench/cache";
};

enum Class { kLit, kUmbra, kPenumbra, kUnlit, kClasses };
const char* const kClassNames[kClasses] = {"lit", "umbra", "penumbra", "unlit"};

// "brute-100", "adaptive", or "adaptive-NAME=VALUE,NAME=VALUE".
IntegratorSettings variant_settings(const std::string& name) {
  IntegratorSettings s;
  if (name == "brute-100") {
    s.type = "brute";
    s.set("light_samples", int64_t(100));
    return s;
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

RenderResult render_at(const Scene& scene, IntegratorSettings settings, const Options& o) {
  RenderParams p;
  p.width = o.size;
  p.height = o.size;
  p.pixel_samples = 1;
  p.threads = o.threads;
  p.settings = std::move(settings);
  return render(scene, p);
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

void bench_scene(const std::string& name, const Options& o) {
  const std::string path = "data/scenes/bench/" + name + ".json";
  const std::string text = bench::scene_text(path, o.quick);
  const Scene scene = parse_json_scene(text, path, "data/scenes/bench");
  const Image ref = reference(name, text, scene, o);
  const std::vector<int> cls = classify(ref);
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
    else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: visibility_classes [--size 512] [--reference 1024] [--threads N] [--repeat R]\n"
          "                          [--scenes a,b,...] [--variants 'v1 v2 ...'] [--cache DIR]\n"
          "                          [--quick]\n"
          "Sorts each bench scene's pixels into lit, umbra and penumbra by a brute-force\n"
          "reference and prints, per variant (brute-100, adaptive, adaptive-NAME=VALUE,...),\n"
          "the tests per pixel in each class, the errors and the shaft counters.\n");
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
    for (const std::string& name : o.scenes) bench_scene(name, o);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "visibility_classes: %s\n", e.what());
    return 1;
  }
}
