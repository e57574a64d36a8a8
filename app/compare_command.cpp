// penumbra compare: quality of a render against a reference (docs/DESIGN.md §4), as numbers, as a
// verdict against thresholds (for regression tests, with idiff's exit codes) and as a
// false-colour error map.

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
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
namespace {

// Exit codes as OpenImageIO's idiff has them, so that scripts written for it work.
enum CompareExit { kPass = 0, kWarn = 1, kFail = 2, kDifferentSize = 3, kCompareError = 4 };

struct CompareOptions {
  std::string test, reference, heatmap, penumbra_from, metric = "rmse";
  double heatmap_max = 0.2;
  std::optional<double> fail, warn;
  bool as_json = false;
};

// The measure --fail and --warn apply to; nullopt when the images give none (no penumbra).
std::optional<double> measure(const ImageMetrics& m, const std::string& metric) {
  if (metric == "rmse") return m.rmse;
  if (metric == "relmse") return m.relmse;
  if (metric == "max") return m.max_error;
  return m.penumbra_relative_rmse;
}

// pass, warn or fail. A test with NaN or infinite pixels fails whatever the thresholds: a render
// that produced them is broken, and they are left out of the numbers.
CompareExit verdict(const ImageMetrics& m, const CompareOptions& o, std::string& why) {
  if (m.test_nonfinite_pixels > 0) {
    why = std::to_string(m.test_nonfinite_pixels) + " pixels of the test are NaN or infinite";
    return kFail;
  }
  if (m.compared_pixels == 0) {
    why = "no pixel is finite in both images";
    return kFail;
  }
  const std::optional<double> value = measure(m, o.metric);
  if ((o.fail || o.warn) && !value) {
    why = "the reference has no penumbra mask for --metric penumbra";
    return kFail;
  }
  char text[160];
  if (o.fail && !(*value <= *o.fail)) {
    std::snprintf(text, sizeof text, "%s %.6g is above --fail %.6g", o.metric.c_str(), *value,
                  *o.fail);
    why = text;
    return kFail;
  }
  if (o.warn && !(*value <= *o.warn)) {
    std::snprintf(text, sizeof text, "%s %.6g is above --warn %.6g", o.metric.c_str(), *value,
                  *o.warn);
    why = text;
    return kWarn;
  }
  return kPass;
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json();
}
nlohmann::json number_json(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

void print_metrics(FILE* out, const ImageMetrics& m, const char* result, const std::string& why,
                   bool as_json) {
  if (as_json) {
    nlohmann::json j = {{"rmse", number_json(m.rmse)},
                        {"relmse", number_json(m.relmse)},
                        {"ssim", number_json(m.ssim)},
                        {"max_error", number_json(m.max_error)},
                        {"penumbra_rmse", optional_json(m.penumbra_rmse)},
                        {"penumbra_relative_rmse", optional_json(m.penumbra_relative_rmse)},
                        {"penumbra_pixels", m.penumbra_pixels},
                        {"compared_pixels", m.compared_pixels},
                        {"test_nonfinite_pixels", m.test_nonfinite_pixels},
                        {"reference_nonfinite_pixels", m.reference_nonfinite_pixels},
                        {"result", result}};
    if (!why.empty()) j["reason"] = why;
    std::fprintf(out, "%s\n", j.dump().c_str());
    return;
  }
  if (m.compared_pixels == 0) {
    std::fprintf(out, "RMSE            n/a (no pixel is finite in both images)\n");
  } else {
    std::fprintf(out, "RMSE            %.6g\nrelMSE          %.6g\nSSIM            %.6f\n", m.rmse,
                 m.relmse, m.ssim);
    std::fprintf(out, "max error       %.6g\n", m.max_error);
    if (m.penumbra_rmse)
      std::fprintf(out, "penumbra RMSE   %.6g (relative %.4f%%, %zu pixels)\n", *m.penumbra_rmse,
                   100 * *m.penumbra_relative_rmse, m.penumbra_pixels);
    else
      std::fprintf(out, "penumbra RMSE   n/a (the reference has no visibility.fraction channel)\n");
  }
  if (m.test_nonfinite_pixels || m.reference_nonfinite_pixels)
    std::fprintf(out,
                 "non-finite      test %zu, reference %zu pixels (left out of every measure)\n",
                 m.test_nonfinite_pixels, m.reference_nonfinite_pixels);
  std::fprintf(out, "result          %s%s%s\n", result, why.empty() ? "" : ": ", why.c_str());
}

std::optional<int> parse_compare_options(const std::vector<std::string>& args, CompareOptions& o) {
  po::options_description opts(
      "usage: penumbra compare TEST.exr REFERENCE.exr [options]\n\n"
      "Compares a render with a reference on linear radiance: RMSE (over R, G, B of all pixels,\n"
      "as idiff), relMSE (epsilon 0.01), SSIM of display-encoded luminance, the largest channel\n"
      "difference, and RMSE over the penumbra (pixels whose reference visibility.fraction is in\n"
      "(0.01, 0.99)). Pixels with NaN or infinity are counted and left out; any in the test\n"
      "fails the comparison. Exit codes as idiff: 0 pass, 1 warn, 2 fail, 3 images of different\n"
      "sizes, 4 a bad file or option.\n\noptions");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add("json", po::bool_switch(&o.as_json),
      "print one JSON object: rmse, relmse, ssim, max_error, penumbra_rmse, result, ...");
  add("fail", po::value<double>(), "fail (exit 2) when the metric is above this");
  add("warn", po::value<double>(), "warn (exit 1) when the metric is above this");
  add("metric", po::value(&o.metric),
      "what --fail and --warn apply to: rmse (default), relmse, max, penumbra (relative)");
  add("heatmap", po::value(&o.heatmap), "write a false-colour relative-error map (PNG, or -)");
  add("heatmap-max", po::value(&o.heatmap_max), "relative error shown white (default 0.2)");
  add("penumbra-from", po::value(&o.penumbra_from),
      "take the penumbra mask (visibility.fraction) from this EXR (default: the reference)");
  po::variables_map vm;
  if (auto exit = parse_command_line("compare", args, opts,
                                     {{"test", &o.test}, {"reference", &o.reference}}, vm))
    return *exit == kUsage ? kCompareError : *exit;
  auto usage = [](const std::string& what) { return usage_error("compare", what), kCompareError; };
  if (o.test.empty() || o.reference.empty()) return usage("needs TEST.exr and REFERENCE.exr");
  if (!o.heatmap.empty() && o.heatmap != "-" && file_extension(o.heatmap) != "png")
    return usage("--heatmap writes a PNG: the name must end in .png, not " + o.heatmap);
  if (!(o.heatmap_max > 0) || !std::isfinite(o.heatmap_max))
    return usage("--heatmap-max must be a finite number > 0");
  if (o.metric != "rmse" && o.metric != "relmse" && o.metric != "max" && o.metric != "penumbra")
    return usage("--metric must be rmse, relmse, max or penumbra, not '" + o.metric + "'");
  for (const char* flag : {"fail", "warn"})
    if (vm.count(flag)) {
      const double t = vm[flag].as<double>();
      if (!(t >= 0) || !std::isfinite(t))
        return usage(std::string("--") + flag + " must be a finite number >= 0");
      (flag[0] == 'f' ? o.fail : o.warn) = t;
    }
  return std::nullopt;
}

}  // namespace

int compare_command(const std::vector<std::string>& args) {
  CompareOptions o;
  if (auto exit = parse_compare_options(args, o)) return *exit;
  try {
    OutputSet outputs;  // checked before anything is read; the heatmap may not replace an input
    for (const std::string* input : {&o.test, &o.reference, &o.penumbra_from})
      outputs.add_input(*input);
    if (!o.heatmap.empty()) outputs.add(o.heatmap, OutputSet::allow_stdout);
    const Image test = color::read_exr(o.test);
    const Image reference = color::read_exr(o.reference);
    if (test.width != reference.width || test.height != reference.height) {
      std::fprintf(stderr, "penumbra compare: %s: %dx%d, but the reference %s is %dx%d\n",
                   o.test.c_str(), test.width, test.height, o.reference.c_str(), reference.width,
                   reference.height);
      return kDifferentSize;
    }
    std::optional<Image> mask_source;
    if (!o.penumbra_from.empty()) mask_source = color::read_exr(o.penumbra_from);
    const Image& mask_image = mask_source ? *mask_source : reference;
    const ImageChannel* fraction = mask_image.find("visibility.fraction");
    if (mask_source && !fraction)
      throw InputError(o.penumbra_from, "", "has no visibility.fraction channel");
    if (mask_source &&
        (mask_image.width != reference.width || mask_image.height != reference.height))
      throw InputError(o.penumbra_from, "",
                       "is " + std::to_string(mask_image.width) + "x" +
                           std::to_string(mask_image.height) + ", but the images are " +
                           std::to_string(reference.width) + "x" +
                           std::to_string(reference.height));
    ImageMetrics m;
    try {
      m = compare_images(test, reference, fraction ? &fraction->values : nullptr);
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {
      throw InputError(o.test, "", std::string(e.what()) + " (reference " + o.reference + ")");
    }
    if (!o.heatmap.empty()) {
      const std::vector<uint8_t> heatmap = error_heatmap(test, reference, o.heatmap_max);
      outputs.write(o.heatmap, [&](const std::string& file) {
        color::write_png(file, test.width, test.height, heatmap);
      });
      outputs.commit();
    }
    std::string why;
    const CompareExit result = verdict(m, o, why);
    // The report goes to stderr when the heatmap takes stdout.
    print_metrics(outputs.writes_stdout() ? stderr : stdout, m,
                  result == kPass   ? "pass"
                  : result == kWarn ? "warn"
                                    : "fail",
                  why, o.as_json);
    return result;
  } catch (const std::exception& e) {
    const int code = command_failed("compare", e);
    return code == kCancelled ? code : kCompareError;
  }
}

}  // namespace penumbra::app
