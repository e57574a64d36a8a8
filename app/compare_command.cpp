// penumbra compare: quality of a render against a reference (docs/DESIGN.md §4), as numbers and as
// a false-colour error map.

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "commands.h"
#include "options.h"
#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/metrics.h"
#include "penumbra/output_set.h"
#include "signals.h"

namespace penumbra::app {
namespace po = boost::program_options;

int compare_command(const std::vector<std::string>& args) {
  std::string test_path, reference_path, heatmap_path, penumbra_from;
  double heatmap_max = 0.2;
  bool as_json = false;
  po::options_description opts(
      "usage: penumbra compare TEST.exr REFERENCE.exr [options]\n\n"
      "Compares a render with a reference on linear radiance: RMSE (over R, G, B of all pixels,\n"
      "as idiff), relMSE (epsilon 0.01), SSIM of display-encoded luminance, and RMSE over the\n"
      "penumbra (pixels whose reference visibility.fraction is in (0.01, 0.99)).\n\noptions");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add("json", po::bool_switch(&as_json),
      "print one JSON object: rmse, relmse, ssim, penumbra_rmse, ...");
  add("heatmap", po::value(&heatmap_path), "write a false-colour relative-error map (PNG)");
  add("heatmap-max", po::value(&heatmap_max), "relative error shown white (default 0.2)");
  add("penumbra-from", po::value(&penumbra_from),
      "take the penumbra mask (visibility.fraction) from this EXR (default: the reference)");
  po::variables_map vm;
  if (auto exit = parse_command_line("compare", args, opts,
                                     {{"test", &test_path}, {"reference", &reference_path}}, vm))
    return *exit;
  if (test_path.empty() || reference_path.empty())
    return usage_error("compare", "needs TEST.exr and REFERENCE.exr");
  if (!heatmap_path.empty() && heatmap_path != "-" && file_extension(heatmap_path) != "png")
    return usage_error("compare",
                       "--heatmap writes a PNG: the name must end in .png, not " + heatmap_path);
  try {
    OutputSet outputs;  // checked before anything is read; the heatmap may not replace an input
    for (const std::string* input : {&test_path, &reference_path, &penumbra_from})
      outputs.add_input(*input);
    if (!heatmap_path.empty()) outputs.add(heatmap_path, OutputSet::allow_stdout);
    Image test = color::read_exr(test_path);
    Image reference = color::read_exr(reference_path);
    std::optional<Image> mask_source;
    if (!penumbra_from.empty()) mask_source = color::read_exr(penumbra_from);
    const Image& mask_image = mask_source ? *mask_source : reference;
    const ImageChannel* fraction = mask_image.find("visibility.fraction");
    if (!penumbra_from.empty() && !fraction)
      throw InputError(penumbra_from, "", "has no visibility.fraction channel");
    ImageMetrics m;
    try {
      m = compare_images(test, reference, fraction ? &fraction->values : nullptr);
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {
      throw InputError(test_path, "",
                       std::string(e.what()) + " (reference " + reference_path + ")");
    }
    if (!heatmap_path.empty()) {
      const std::vector<uint8_t> heatmap = error_heatmap(test, reference, heatmap_max);
      outputs.write(heatmap_path, [&](const std::string& file) {
        color::write_png(file, test.width, test.height, heatmap);
      });
      outputs.commit();
    }
    if (as_json) {
      nlohmann::json j = {
          {"rmse", m.rmse},
          {"relmse", m.relmse},
          {"ssim", m.ssim},
          {"penumbra_rmse", m.penumbra_rmse ? nlohmann::json(*m.penumbra_rmse) : nlohmann::json()},
          {"penumbra_relative_rmse",
           m.penumbra_relative_rmse ? nlohmann::json(*m.penumbra_relative_rmse) : nlohmann::json()},
          {"penumbra_pixels", m.penumbra_pixels}};
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("RMSE            %.6g\nrelMSE          %.6g\nSSIM            %.6f\n", m.rmse,
                  m.relmse, m.ssim);
      if (m.penumbra_rmse)
        std::printf("penumbra RMSE   %.6g (relative %.4f%%, %zu pixels)\n", *m.penumbra_rmse,
                    100 * *m.penumbra_relative_rmse, m.penumbra_pixels);
      else
        std::printf("penumbra RMSE   n/a (the reference has no visibility.fraction channel)\n");
    }
    return kOk;
  } catch (const std::exception& e) {
    return command_failed("compare", e);
  }
}

}  // namespace penumbra::app
