// Many lights at equal error (docs/BENCHMARKS.md, "Many lights"). Per scene: a brute-force
// reference (every light, --reference samples each, cached in bench/cache; its own noise measured
// by a render at a quarter of the samples and taken out of every error), the per-light adaptive
// estimate (light selection off), the light selection at a ladder of tail picks, and brute force
// with the same selection. "At equal error" is the fastest selection whose error is at most the
// per-light adaptive's. Then the grid scenes (one tube repeated N times, the same total power):
// the time at a fixed error against N. Camera samples are 1 throughout: the estimators alone.
// Renders of one scene run back to back in this one process, so their times compare.
//
//   build/bench/many_lights [--size 1024] [--reference 256] [--grid-size 256] [--threads N]
//                           [--scenes office,corridor] [--grid 1,4,16,64,256] [--cache DIR]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fstream>
#include <sstream>
#include "penumbra/color/image_io.h"
#include "penumbra/penumbra.h"
#include "penumbra/text.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

struct Options {
  int size = 1024, reference = 256, grid_size = 256, threads = 0;
  std::vector<std::string> scenes = {"office", "corridor"};
  std::vector<int> grid = {1, 4, 16, 64, 256};
  std::vector<int> ladder = {16, 32, 64, 128, 256};
  std::string cache = "bench/cache";
};

struct Run {
  std::string name;
  double seconds = 0, tests_per_pixel = 0, rmse = 0, majors = 0;
};

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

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

IntegratorSettings brute(int samples, bool selection, uint64_t seed = 0) {
  IntegratorSettings s;
  s.type = "brute";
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
};
Reference reference(const std::string& path, const Scene& scene, int size, const Options& o) {
  const std::string key = read_text_file(path) + "|" + std::to_string(size) + "|" +
                          std::to_string(o.reference) + "|many-lights-v1";
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)fnv1a(key));
  const std::string base = o.cache + "/" + fs::path(path).stem().string() + "-" + hash;
  Reference r;
  if (!fs::exists(base + ".exr") || !fs::exists(base + "-quarter.exr")) {
    std::fprintf(stderr, "  reference (%d samples per light)...\n", o.reference);
    fs::create_directories(o.cache);
    color::write_exr(base + ".exr",
                     render_at(scene, brute(o.reference, false, 4242), size, o).image);
    color::write_exr(base + "-quarter.exr",
                     render_at(scene, brute(o.reference / 4, false, 77), size, o).image);
  }
  r.image = color::read_exr(base + ".exr");
  // e_q^2 = s^2 (4 / R + 1 / R): the reference's own noise is s^2 / R = e_q^2 / 5.
  const double e_q = compare_images(color::read_exr(base + "-quarter.exr"), r.image).rmse;
  r.noise = e_q / std::sqrt(5.0);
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
  r.majors = double(res.stats.counter("major_lights")) / (double(size) * size);
  std::fprintf(stderr, "  %-28s %7.3f s  %8.1f tests/px  rmse %.5f\n", name.c_str(), r.seconds,
               r.tests_per_pixel, r.rmse);
  return r;
}

IntegratorSettings adaptive(bool selection, int tail_samples = 0) {
  IntegratorSettings s;
  s.type = "adaptive";
  s.set("light_selection", selection);
  if (tail_samples > 0) s.set("tail_samples", int64_t(tail_samples));
  return s;
}

// The selection's ladder; the fastest run at or below `target` error (else the most accurate).
std::vector<Run> ladder(const Scene& scene, int size, const Reference& ref, const Options& o) {
  std::vector<Run> runs;
  for (int t : o.ladder)
    runs.push_back(measure("selection, " + std::to_string(t) + " tail picks", scene,
                           adaptive(true, t), size, ref, o));
  return runs;
}
const Run& at_equal_error(const std::vector<Run>& runs, double target) {
  const Run* best = nullptr;
  for (const Run& r : runs)
    if (r.rmse <= target && (!best || r.seconds < best->seconds)) best = &r;
  if (best) return *best;
  return *std::min_element(runs.begin(), runs.end(),
                           [](const Run& a, const Run& b) { return a.rmse < b.rmse; });
}

void scene_table(const Options& o) {
  std::printf("\n### Office and corridor, %dx%d, one camera sample per pixel\n\n", o.size, o.size);
  std::printf(
      "| scene | lights | run | render s | tests/px | majors/px | RMSE (less the reference's "
      "noise) | time vs per-light adaptive |\n|---|---:|---|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : o.scenes) {
    const std::string path =
        std::string(PENUMBRA_SOURCE_DIR) + "/data/scenes/bench/" + name + ".json";
    std::fprintf(stderr, "%s\n", name.c_str());
    const Scene scene = load_scene(path);
    const Reference ref = reference(path, scene, o.size, o);
    const Run every = measure("per-light adaptive", scene, adaptive(false), o.size, ref, o);
    const Run defaults = measure("selection, defaults", scene, adaptive(true), o.size, ref, o);
    const std::vector<Run> runs = ladder(scene, o.size, ref, o);
    const Run brute_sel =
        measure("brute-100 with the selection", scene, brute(100, true), o.size, ref, o);
    const Run brute_all = measure("brute-100", scene, brute(100, false), o.size, ref, o);
    const Run& equal = at_equal_error(runs, every.rmse);
    auto row = [&](const Run& r, const std::string& label) {
      std::printf("| %s | %zu | %s | %.2f | %.1f | %.1f | %.5f | %.2fx |\n", name.c_str(),
                  scene.lights.size(), label.c_str(), r.seconds, r.tests_per_pixel, r.majors,
                  r.rmse, every.seconds / r.seconds);
    };
    row(every, every.name);
    row(defaults, defaults.name);
    for (const Run& r : runs) row(r, r.name + (&r == &equal ? " (**equal error**)" : ""));
    row(brute_sel, brute_sel.name);
    row(brute_all, brute_all.name);
    std::fflush(stdout);
  }
}

void grid_table(const Options& o) {
  std::printf("\n### One tube repeated N times (data/scenes/many-lights/grid-N.json), %dx%d\n\n",
              o.grid_size, o.grid_size);
  std::printf(
      "| lights | per-light adaptive s | its RMSE | selection s at equal error | its RMSE | "
      "tail picks | speed-up |\n|---:|---:|---:|---:|---:|---:|---:|\n");
  double target = -1;
  for (int n : o.grid) {
    const std::string path = std::string(PENUMBRA_SOURCE_DIR) + "/data/scenes/many-lights/grid-" +
                             std::to_string(n) + ".json";
    std::fprintf(stderr, "grid-%d\n", n);
    const Scene scene = load_scene(path);
    const Reference ref = reference(path, scene, o.grid_size, o);
    const Run every = measure("per-light adaptive", scene, adaptive(false), o.grid_size, ref, o);
    // The error to meet: the per-light adaptive's at 16 lights (the power is the same at every
    // N, so the images are alike), or at its own N where the grid starts above 16.
    if (target < 0 && n >= 16) target = every.rmse;
    const double goal = target > 0 ? target : every.rmse;
    const std::vector<Run> runs = ladder(scene, o.grid_size, ref, o);
    const Run& equal = at_equal_error(runs, std::max(goal, every.rmse));
    std::printf("| %d | %.3f | %.5f | %.3f | %.5f | %s | %.2fx |\n", n, every.seconds, every.rmse,
                equal.seconds, equal.rmse, equal.name.substr(11).c_str(),
                every.seconds / equal.seconds);
    std::fflush(stdout);
  }
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  size_t at = 0;
  for (size_t comma; (comma = s.find(',', at)) != std::string::npos; at = comma + 1)
    out.push_back(s.substr(at, comma - at));
  out.push_back(s.substr(at));
  return out;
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
      else if (a == "--grid-size")
        o.grid_size = std::stoi(next());
      else if (a == "--threads")
        o.threads = std::stoi(next());
      else if (a == "--cache")
        o.cache = next();
      else if (a == "--scenes")
        o.scenes = next() == "none" ? std::vector<std::string>{} : split_list(argv[i]);
      else if (a == "--grid") {
        o.grid.clear();
        if (std::string(next()) != "none")
          for (const std::string& n : split_list(argv[i])) o.grid.push_back(std::stoi(n));
      } else if (a == "--help" || a == "-h") {
        std::puts(
            "usage: many_lights [--size 1024] [--reference 256] [--grid-size 256] [--threads N]\n"
            "                   [--scenes office,corridor|none] [--grid 1,4,16,64,256|none]\n"
            "                   [--cache DIR]\n"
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
