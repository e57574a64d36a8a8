// Many lights at equal error (docs/BENCHMARKS_HISTORY.md, "Many lights"). Per scene: a reference (the ratio
// estimator, every light, --reference samples each: exact where lit, its noise only in penumbrae;
// cached in bench/cache; its own noise measured by a render at a quarter of the samples and taken
// out of every error), then two ladders of settings: the per-light adaptive estimate (light
// selection off) from its defaults down to its coarsest, and the light selection from many major
// lights to none. "At equal error" is each ladder's fastest run whose RMSE relative to the
// reference's mean is at most --target; brute force at 100 samples with and without the selection
// are shown beside. Then the grid scenes (one tube repeated N times, the same total power): time
// at the target against N. Camera samples are 1 throughout: the estimators alone. Renders of one
// scene run back to back in this one process, so their times compare.
//
//   build/bench/many_lights [--size 1024] [--reference 128] [--grid-size 256] [--target 0.01]
//                           [--threads N] [--scenes office,corridor|none] [--grid 1,...|none]
//                           [--no-brute] [--cache DIR]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fstream>
#include <sstream>
#include "bench_cache.h"
#include "penumbra/color/image_io.h"
#include "penumbra/penumbra.h"
#include "penumbra/text.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

struct Options {
  int size = 1024, reference = 128, grid_size = 256, threads = 0;
  double target = 0.01;
  bool brute = true;  // brute force at 100 samples beside (the slowest runs)
  std::vector<std::string> scenes = {"office", "corridor"};
  std::vector<int> grid = {1, 4, 16, 64, 256};
  std::string cache = "bench/cache";
};

struct Run {
  std::string name;
  double seconds = 0, tests_per_pixel = 0, rmse = 0, relative = 0, majors = 0;
};

RenderResult render_at(const Scene& scene, const IntegratorSettings& settings, int size,
                       const Options& o) {
  RenderParams p;
  p.width = size;
  p.height = size;
  p.pixel_samples = 1;
  p.threads = o.threads;
  p.settings = settings;
  return render(scene, p);
}

IntegratorSettings estimator(const std::string& type, int samples, bool selection,
                             uint64_t seed = 0) {
  IntegratorSettings s;
  s.type = type;
  s.set("light_samples", int64_t(samples));
  s.set("light_selection", selection);
  s.seed = seed;
  return s;
}

// The reference and its noise (the RMSE it has against the truth), cached per scene text,
// size and samples.
struct Reference {
  Image image;
  double noise = 0;
  double mean = 0;  // of the image's R, G, B
};
Reference reference(const std::string& path, const Scene& scene, int size, const Options& o) {
  const std::string key = bench::read_text(path) + "|" + std::to_string(size) + "|" +
                          std::to_string(o.reference) + "|many-lights-v1";
  const std::string base =
      o.cache + "/" + fs::path(path).stem().string() + "-" + bench::cache_key(key);
  Reference r;
  if (!fs::exists(base + ".exr") || !fs::exists(base + "-quarter.exr")) {
    std::fprintf(stderr, "  reference (%d samples per light)...\n", o.reference);
    fs::create_directories(o.cache);
    color::write_exr(base + ".exr",
                     render_at(scene, estimator("ratio", o.reference, false, 4242), size, o).image);
    color::write_exr(
        base + "-quarter.exr",
        render_at(scene, estimator("ratio", std::max(1, o.reference / 4), false, 77), size, o)
            .image);
  }
  r.image = color::read_exr(base + ".exr");
  // e_q^2 = s^2 (4 / R + 1 / R): the reference's own noise is s^2 / R = e_q^2 / 5.
  const double e_q = compare_images(color::read_exr(base + "-quarter.exr"), r.image).rmse;
  r.noise = e_q / std::sqrt(5.0);
  double sum = 0, count = 0;
  for (const char* c : {"R", "G", "B"})
    for (float v : r.image.at(c).values) sum += v, ++count;
  r.mean = sum / std::max(1.0, count);
  return r;
}

Run measure(const std::string& name, const Scene& scene, const IntegratorSettings& settings,
            int size, const Reference& ref, const Options& o) {
  const RenderResult res = render_at(scene, settings, size, o);
  Run r;
  r.name = name;
  r.seconds = res.stats.render_seconds;
  r.tests_per_pixel = double(res.stats.visibility_tests) / (double(size) * size);
  const double e = compare_images(res.image, ref.image).rmse;
  r.rmse = std::sqrt(std::max(1e-14, e * e - ref.noise * ref.noise));
  r.relative = r.rmse / ref.mean;
  r.majors = double(res.stats.counter("major_lights")) / (double(size) * size);
  std::fprintf(stderr, "  %-44s %7.3f s  %8.1f tests/px  rmse %.5f (%.3f%%)\n", name.c_str(),
               r.seconds, r.tests_per_pixel, r.rmse, 100 * r.relative);
  return r;
}

// One run of a ladder: a label and the adaptive parameters it sets.
struct Step {
  const char* label;
  std::vector<std::pair<const char*, double>> values;
};

// The per-light adaptive estimate from its defaults to its coarsest (fewer initial patches,
// shallower splits, no thin-occluder guard), and the selection from many major lights to none.
const std::vector<Step> kPerLight = {
    {"defaults", {}},
    {"initial_patches 4, max_depth 2", {{"initial_patches", 4}, {"max_depth", 2}}},
    {"initial_patches 1, max_depth 1, no guard",
     {{"initial_patches", 1}, {"max_depth", 1}, {"complex_samples", 0}}},
};
const std::vector<Step> kSelection = {
    {"tail_share 0.05", {{"tail_share", 0.05}}},
    {"defaults (tail_share 0.1)", {}},
    {"tail_share 0.2", {{"tail_share", 0.2}}},
    {"tail_share 0.5", {{"tail_share", 0.5}}},
    {"cluster_share 0.01", {{"cluster_share", 0.01}}},
    {"tail_share 0.5, cluster_share 0.02", {{"tail_share", 0.5}, {"cluster_share", 0.02}}},
    {"tail_share 0.5, cluster_share 0.05", {{"tail_share", 0.5}, {"cluster_share", 0.05}}},
    {"tail_share 1 (every light coarse)", {{"tail_share", 1}}},
    {"minor lights stochastic", {{"stochastic_minor", 1}}},
};

IntegratorSettings adaptive(bool selection, const Step& step) {
  IntegratorSettings s;
  s.type = "adaptive";
  s.set("light_selection", selection);
  for (const auto& [key, value] : step.values) {
    if (std::string(key) == "stochastic_minor")
      s.set("minor_lights", std::string(value > 0 ? "stochastic" : "coarse"));
    else if (value == std::floor(value) && std::string(key) != "tail_share" &&
             std::string(key) != "cluster_share")
      s.set(key, int64_t(value));
    else
      s.set(key, value);
  }
  return s;
}

std::vector<Run> ladder(const Scene& scene, int size, const Reference& ref, const Options& o,
                        bool selection) {
  std::vector<Run> runs;
  for (const Step& step : selection ? kSelection : kPerLight)
    runs.push_back(measure(std::string(selection ? "selection" : "per-light") + ", " + step.label,
                           scene, adaptive(selection, step), size, ref, o));
  return runs;
}

// The fastest run at or below the target relative error; else the most accurate.
const Run& at_equal_error(const std::vector<Run>& runs, double target) {
  const Run* best = nullptr;
  for (const Run& r : runs)
    if (r.relative <= target && (!best || r.seconds < best->seconds)) best = &r;
  if (best) return *best;
  return *std::min_element(runs.begin(), runs.end(),
                           [](const Run& a, const Run& b) { return a.rmse < b.rmse; });
}

void scene_table(const Options& o) {
  std::printf("\n### Office and corridor, %dx%d, one camera sample per pixel, target %.2f%%\n\n",
              o.size, o.size, 100 * o.target);
  std::printf(
      "| scene | lights | run | render s | tests/px | majors/px | RMSE (less the reference's "
      "noise) | relative | time vs per-light adaptive at the target |\n"
      "|---|---:|---|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : o.scenes) {
    const std::string path =
        std::string(PENUMBRA_SOURCE_DIR) + "/data/scenes/bench/" + name + ".json";
    std::fprintf(stderr, "%s\n", name.c_str());
    const Scene scene = load_scene(path);
    const Reference ref = reference(path, scene, o.size, o);
    const std::vector<Run> every = ladder(scene, o.size, ref, o, false);
    const std::vector<Run> selected = ladder(scene, o.size, ref, o, true);
    std::vector<Run> brute;
    if (o.brute) {
      brute.push_back(measure("brute-100 with the selection", scene, estimator("brute", 100, true),
                              o.size, ref, o));
      brute.push_back(measure("brute-100", scene, estimator("brute", 100, false), o.size, ref, o));
    }
    const Run& every_equal = at_equal_error(every, o.target);
    const Run& selected_equal = at_equal_error(selected, o.target);
    auto row = [&](const Run& r, bool equal) {
      std::printf("| %s | %zu | %s%s | %.2f | %.1f | %.1f | %.5f | %.3f%% | %.2fx |\n",
                  name.c_str(), scene.lights.size(), r.name.c_str(),
                  equal ? " (**at the target**)" : "", r.seconds, r.tests_per_pixel, r.majors,
                  r.rmse, 100 * r.relative, every_equal.seconds / r.seconds);
    };
    for (const Run& r : every) row(r, &r == &every_equal);
    for (const Run& r : selected) row(r, &r == &selected_equal);
    for (const Run& r : brute) row(r, false);
    std::fflush(stdout);
  }
}

void grid_table(const Options& o) {
  std::printf(
      "\n### One tube repeated N times (data/scenes/many-lights/grid-N.json), %dx%d, target "
      "%.2f%%\n\n",
      o.grid_size, o.grid_size, 100 * o.target);
  std::printf(
      "| lights | per-light adaptive defaults s | its relative RMSE | per-light adaptive s at the "
      "target | its run | selection defaults s | its relative RMSE | selection s at the target | "
      "its run | relative RMSE | speed-up at the target |\n"
      "|---:|---:|---:|---:|---|---:|---:|---:|---|---:|---:|\n");
  for (int n : o.grid) {
    const std::string path = std::string(PENUMBRA_SOURCE_DIR) + "/data/scenes/many-lights/grid-" +
                             std::to_string(n) + ".json";
    std::fprintf(stderr, "grid-%d\n", n);
    const Scene scene = load_scene(path);
    const Reference ref = reference(path, scene, o.grid_size, o);
    const std::vector<Run> every = ladder(scene, o.grid_size, ref, o, false);
    const std::vector<Run> selected = ladder(scene, o.grid_size, ref, o, true);
    const Run& a = at_equal_error(every, o.target);
    const Run& b = at_equal_error(selected, o.target);
    std::printf("| %d | %.3f | %.3f%% | %.3f | %s | %.3f | %.3f%% | %.3f | %s | %.3f%% | %.2fx |\n",
                n, every[0].seconds, 100 * every[0].relative, a.seconds, a.name.c_str(),
                selected[1].seconds, 100 * selected[1].relative, b.seconds, b.name.c_str(),
                100 * b.relative, a.seconds / b.seconds);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--size")
        o.size = std::stoi(next());
      else if (a == "--reference")
        o.reference = std::stoi(next());
      else if (a == "--no-brute")
        o.brute = false;
      else if (a == "--target")
        o.target = std::stod(next());
      else if (a == "--grid-size")
        o.grid_size = std::stoi(next());
      else if (a == "--threads")
        o.threads = std::stoi(next());
      else if (a == "--cache")
        o.cache = next();
      else if (a == "--scenes")
        o.scenes = next() == "none" ? std::vector<std::string>{} : bench::split(argv[i], ',');
      else if (a == "--grid") {
        o.grid.clear();
        if (std::string(next()) != "none")
          for (const std::string& n : bench::split(argv[i], ',')) o.grid.push_back(std::stoi(n));
      } else if (a == "--help" || a == "-h") {
        std::puts(
            "usage: many_lights [--size 1024] [--reference 128] [--grid-size 256] [--target 0.01]\n"
            "                   [--threads N]\n"
            "                   [--scenes office,corridor|none] [--grid 1,4,16,64,256|none]\n"
            "                   [--no-brute] [--cache DIR]\n"
            "Per-light adaptive against the light selection at equal error (Markdown tables).");
        return 0;
      } else {
        std::fprintf(stderr, "many_lights: unknown option '%s' (see --help)\n", a.c_str());
        return 2;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "many_lights: %s\n", e.what());
      return 2;
    }
  }
  try {
    if (!o.scenes.empty()) scene_table(o);
    if (!o.grid.empty()) grid_table(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "many_lights: %s\n", e.what());
    return 1;
  }
  return 0;
}
