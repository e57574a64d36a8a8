// What adaptive anti-aliasing buys and costs: per scene, the silhouette pixels' RMSE against a
// 64-sample-per-pixel reference (8x8 supersampled, renderer/supersampled_reference.h), the rest
// of the pixels' RMSE (shading and shadows: should not change), render time and visibility
// tests, for --pixel-samples 1 and N, run alternately in one process so the ratios compare like
// with like on a noisy machine. Prints a Markdown table.
//
//   build/bench/antialiasing [--width W (default: the scene's)] [--samples 16] [--repeat 3]
//                            [SCENE_OR_MESH...]

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "penumbra/penumbra.h"
#include "render/supersampled_reference.h"

using namespace penumbra;

int main(int argc, char** argv) {
  int width = 0, samples = RenderParams::kDefaultPixelSamples, repeat = 3;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--width" && i + 1 < argc)
      width = std::stoi(argv[++i]);
    else if (a == "--samples" && i + 1 < argc)
      samples = std::stoi(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::stoi(argv[++i]);
    else if (a == "--help" || a == "-h") {
      std::puts("usage: antialiasing [--width W] [--samples N] [--repeat R] [SCENE_OR_MESH...]");
      return 0;
    } else
      inputs.push_back(a);
  }
  if (inputs.empty())
    inputs = {PENUMBRA_SOURCE_DIR "/data/scenes/default.json",
              PENUMBRA_SOURCE_DIR "/data/meshes/bunny.obj"};
  try {
    std::printf(
        "| scene | pixels on silhouettes | silhouette RMSE, 1 / %d samples | ratio | "
        "other pixels' RMSE, 1 / %d | render s, 1 / %d | time ratio | tests ratio | "
        "supersampled pixels |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        samples, samples, samples);
    for (const std::string& input : inputs) {
      const Scene scene = load_scene(input);
      RenderParams params;
      if (width > 0) params.width = width;  // else the scene's own resolution
      std::fprintf(stderr, "%s: reference...\n", input.c_str());
      const renderer::SupersampledReference ref = renderer::supersampled_reference(scene, params);
      RenderResult results[2];
      std::vector<double> seconds[2];
      for (int r = 0; r < repeat; ++r)
        for (int k = 0; k < 2; ++k) {
          params.pixel_samples = k == 0 ? 1 : samples;
          results[k] = render(scene, params);
          seconds[k].push_back(results[k].stats.render_seconds);
        }
      double edge[2], rest[2], best[2];
      for (int k = 0; k < 2; ++k) {
        edge[k] = renderer::masked_rmse(results[k].image, ref.image, ref.silhouette, 1);
        rest[k] = renderer::masked_rmse(results[k].image, ref.image, ref.silhouette, 0);
        best[k] = *std::min_element(seconds[k].begin(), seconds[k].end());
      }
      const size_t on_edges = size_t(std::count(ref.silhouette.begin(), ref.silhouette.end(), 1));
      const RenderStats& s = results[1].stats;
      const char* name = std::strrchr(input.c_str(), '/');
      std::printf(
          "| %s | %zu (%.1f%%) | %.4f / %.4f | %.1fx | %.4f / %.4f | %.3f / %.3f | %.2fx | "
          "%.3fx | %llu (%.1f%%) |\n",
          name ? name + 1 : input.c_str(), on_edges,
          100.0 * double(on_edges) / double(ref.silhouette.size()), edge[0], edge[1],
          edge[0] / edge[1], rest[0], rest[1], best[0], best[1], best[1] / best[0],
          double(s.visibility_tests) / double(results[0].stats.visibility_tests),
          (unsigned long long)s.supersampled_pixels,
          100.0 * double(s.supersampled_pixels) / (double(s.width) * s.height));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "antialiasing: %s\n", e.what());
    return 1;
  }
  return 0;
}
