// The sky's adaptive estimate against cosine-weighted Monte Carlo at equal error. Per scene (its
// lights removed, lit by a uniform sky alone): a brute-force reference with many directions,
// the adaptive estimate's RMSE and visibility tests, and brute force at a ladder of sample
// counts; the tests brute force needs for the adaptive error follow from its error falling as
// 1/sqrt(samples), fitted on the ladder. Prints a Markdown table.
//
//   build/bench/sky [--width 160] [--reference 8192] [SCENE_OR_MESH...]

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "penumbra/penumbra.h"

using namespace penumbra;

namespace {

RenderResult render_sky(const Scene& scene, const std::string& type, int samples, int width,
                        const IntegratorSettings& extra = {}) {
  RenderParams p;
  p.width = width;
  p.pixel_samples = 1;  // the estimators alone
  p.settings = extra;
  p.settings.type = type;
  if (type != "adaptive") p.settings.set("sky_samples", samples);
  p.settings.seed = type == "brute" && samples >= 1024 ? 4242 : 0;
  return render(scene, p);
}

}  // namespace

int main(int argc, char** argv) {
  int width = 160, reference = 8192;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--width" && i + 1 < argc)
      width = std::stoi(argv[++i]);
    else if (a == "--reference" && i + 1 < argc)
      reference = std::stoi(argv[++i]);
    else if (a == "--help" || a == "-h") {
      std::puts("usage: sky [--width W] [--reference N] [SCENE_OR_MESH...]");
      return 0;
    } else
      inputs.push_back(a);
  }
  if (inputs.empty())
    inputs = {PENUMBRA_SOURCE_DIR "/data/meshes/bunny.obj",
              PENUMBRA_SOURCE_DIR "/data/scenes/default.json"};
  try {
    std::printf(
        "| scene | adaptive RMSE (less the reference's noise) | adaptive tests/px | adaptive s | "
        "brute RMSE at 16 / 64 / 256 | "
        "brute tests/px at the adaptive RMSE | tests ratio | time ratio |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const std::string& input : inputs) {
      Scene scene = load_scene(input);
      scene.lights.clear();
      scene.sky = scene.background = Vec3{1, 1, 1};
      const double pixels =
          double(width) * std::round(width * double(scene.camera.height) / scene.camera.width);
      std::fprintf(stderr, "%s: reference (%d directions)...\n", input.c_str(), reference);
      const Image ref = render_sky(scene, "brute", reference, width).image;
      const RenderResult adaptive = render_sky(scene, "adaptive", 0, width);
      // Errors against the reference hold its own noise: fit_monte_carlo takes it out.
      std::vector<std::pair<int, double>> errors;
      double tests_per_sample = 0, seconds_per_test = 0;
      std::string ladder;
      for (int n : {16, 64, 256}) {
        const RenderResult b = render_sky(scene, "brute", n, width);
        errors.emplace_back(n, compare_images(b.image, ref).rmse);
        tests_per_sample += double(b.stats.visibility_tests) / pixels / n / 3;
        seconds_per_test += b.stats.render_seconds / double(b.stats.visibility_tests) / 3;
        ladder += (ladder.empty() ? "" : " / ") + std::to_string(errors.back().second).substr(0, 6);
      }
      const MonteCarloFit fit = fit_monte_carlo(errors, reference);
      const double e_a = fit.without_reference_noise(compare_images(adaptive.image, ref).rmse);
      const double n_equal = fit.samples_for(e_a);
      const double brute_tests = n_equal * tests_per_sample;
      const double a_tests = double(adaptive.stats.visibility_tests) / pixels;
      const double brute_seconds = seconds_per_test * brute_tests * pixels;
      const char* name = std::strrchr(input.c_str(), '/');
      std::printf("| %s | %.4f | %.1f | %.3f | %s | %.0f | %.1fx | %.1fx |\n",
                  name ? name + 1 : input.c_str(), e_a, a_tests, adaptive.stats.render_seconds,
                  ladder.c_str(), brute_tests, brute_tests / a_tests,
                  brute_seconds / adaptive.stats.render_seconds);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sky: %s\n", e.what());
    return 1;
  }
  return 0;
}
