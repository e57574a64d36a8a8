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
#include "penumbra/flip.h"
#include "penumbra/math.h"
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
  bool default_threshold = false;  // no --fail or --warn: idiff's default --fail
  bool as_json = false;
  std::optional<FlipOptions> flip;  // FLIP is measured (and is the heatmap) when set
};

// idiff's default failure threshold.
constexpr double kDefaultFail = 1e-6;

bool is_flip_metric(const std::string& metric) {
  return metric == "flip" || metric == "flip-penumbra";
}

// The measure --fail and --warn apply to; nullopt when the images give none (no penumbra).
std::optional<double> measure(const ImageMetrics& m, const std::optional<FlipResult>& f,
                              const std::string& metric) {
  if (metric == "rmse") return m.rmse;
  if (metric == "relmse") return m.relmse;
  if (metric == "max") return m.max_error;
  if (metric == "flip") return f->mean;
  if (metric == "flip-penumbra") return f->penumbra_mean;
  return m.penumbra_relative_rmse;
}

const char* flip_name(const FlipOptions& o) {
  return o.mode == FlipMode::hdr ? "HDR-FLIP" : "LDR-FLIP";
}

// pass, warn or fail. A test with NaN or infinite pixels fails whatever the thresholds: a render
// that produced them is broken, and they are left out of the numbers.
CompareExit verdict(const ImageMetrics& m, const std::optional<FlipResult>& f,
                    const CompareOptions& o, std::string& why) {
  if (m.test_nonfinite_pixels > 0) {
    why = std::to_string(m.test_nonfinite_pixels) + " pixels of the test are NaN or infinite";
    return kFail;
  }
  if (m.compared_pixels == 0) {
    why = "no pixel is finite in both images";
    return kFail;
  }
  const std::optional<double> value = measure(m, f, o.metric);
  if ((o.fail || o.warn) && !value) {
    why = "the reference has no penumbra mask for --metric " + o.metric;
    return kFail;
  }
  char text[256];
  if (o.fail && !(*value <= *o.fail)) {
    std::snprintf(text, sizeof text, "%s %.6g is above --fail %.6g%s", o.metric.c_str(), *value,
                  *o.fail,
                  o.default_threshold ? " (idiff's default: give --fail or --warn to judge "
                                        "by another threshold)"
                                      : "");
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

nlohmann::json flip_json(const FlipResult& f, const FlipOptions& o) {
  nlohmann::json j = {{"mode", o.mode == FlipMode::hdr ? "hdr" : "ldr"},
                      {"mean", f.mean},
                      {"weighted_quartiles", {f.weighted_q1, f.weighted_median, f.weighted_q3}},
                      {"penumbra_mean", optional_json(f.penumbra_mean)},
                      {"penumbra_pixels", f.penumbra_pixels},
                      {"pixels_per_degree", o.pixels_per_degree}};
  if (o.mode == FlipMode::hdr)
    j["exposures"] = {
        {"start", f.start_exposure}, {"stop", f.stop_exposure}, {"count", f.exposures}};
  return j;
}

void print_flip(FILE* out, const FlipResult& f, const FlipOptions& o) {
  std::fprintf(out, "%-15s %.6f (weighted quartiles %.4f %.4f %.4f; %.1f pixels/degree",
               flip_name(o), f.mean, f.weighted_q1, f.weighted_median, f.weighted_q3,
               o.pixels_per_degree);
  if (o.mode == FlipMode::hdr)
    std::fprintf(out, "; %d exposures %+.2f to %+.2f", f.exposures, f.start_exposure,
                 f.stop_exposure);
  std::fprintf(out, ")\n");
  if (f.penumbra_mean)
    std::fprintf(out, "penumbra FLIP   %.6f (%zu pixels)\n", *f.penumbra_mean, f.penumbra_pixels);
  else
    std::fprintf(out, "penumbra FLIP   n/a (no penumbra mask, or no penumbra in it)\n");
}

void print_metrics(FILE* out, const ImageMetrics& m, const std::optional<FlipResult>& f,
                   const CompareOptions& o, const char* result, const std::string& why) {
  const bool as_json = o.as_json;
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
    if (f) j["flip"] = flip_json(*f, *o.flip);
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
    if (f) print_flip(out, *f, *o.flip);
  }
  if (m.test_nonfinite_pixels || m.reference_nonfinite_pixels)
    std::fprintf(out,
                 "non-finite      test %zu, reference %zu pixels (left out of every measure)\n",
                 m.test_nonfinite_pixels, m.reference_nonfinite_pixels);
  std::fprintf(out, "result          %s%s%s\n", result, why.empty() ? "" : ": ", why.c_str());
}

// FLIP's options; an error message when one is out of range.
std::optional<std::string> parse_flip_options(const po::variables_map& vm, CompareOptions& o) {
  const char* flags[] = {"flip",
                         "ppd",
                         "screen-distance",
                         "screen-width",
                         "screen-resolution",
                         "tone-mapper",
                         "start-exposure",
                         "stop-exposure",
                         "exposure"};
  bool any = is_flip_metric(o.metric);
  for (const char* f : flags) any = any || vm.count(f);
  if (!any) return std::nullopt;
  FlipOptions f;
  if (vm.count("flip")) {
    const std::string mode = vm["flip"].as<std::string>();
    if (mode != "hdr" && mode != "ldr") return "--flip must be hdr or ldr, not '" + mode + "'";
    f.mode = mode == "hdr" ? FlipMode::hdr : FlipMode::ldr;
  }
  const bool screen =
      vm.count("screen-distance") || vm.count("screen-width") || vm.count("screen-resolution");
  if (vm.count("ppd") && screen) return std::string("--ppd and --screen-* say the same: give one");
  auto positive = [&](const char* name, double fallback, double& out) -> bool {
    out = vm.count(name) ? vm[name].as<double>() : fallback;
    return out > 0 && std::isfinite(out);
  };
  double distance, width;
  if (!positive("screen-distance", 0.7, distance) || !positive("screen-width", 0.7, width))
    return std::string("--screen-distance and --screen-width must be finite numbers > 0");
  const int resolution = vm.count("screen-resolution") ? vm["screen-resolution"].as<int>() : 3840;
  if (resolution < 1) return std::string("--screen-resolution must be at least 1");
  f.pixels_per_degree = flip_pixels_per_degree(distance, width, resolution);
  if (vm.count("ppd")) f.pixels_per_degree = vm["ppd"].as<double>();
  if (!(f.pixels_per_degree > 0 && f.pixels_per_degree <= 1000))
    return std::string("FLIP's pixels per degree must be in (0, 1000]");
  if (vm.count("tone-mapper")) {
    const std::string t = vm["tone-mapper"].as<std::string>();
    if (t == "aces")
      f.tone_mapper = FlipToneMapper::aces;
    else if (t == "reinhard")
      f.tone_mapper = FlipToneMapper::reinhard;
    else if (t == "hable")
      f.tone_mapper = FlipToneMapper::hable;
    else
      return "--tone-mapper must be aces, reinhard or hable, not '" + t + "'";
  }
  for (auto [name, slot] : {std::pair{"start-exposure", &f.start_exposure},
                            std::pair{"stop-exposure", &f.stop_exposure}})
    if (vm.count(name)) {
      const double v = vm[name].as<double>();
      if (!std::isfinite(v) || std::fabs(v) > 64)
        return std::string("--") + name + " must be a number of stops in [-64, 64]";
      *slot = v;
    }
  if (f.start_exposure && f.stop_exposure && *f.stop_exposure < *f.start_exposure)
    return std::string("--stop-exposure must not be below --start-exposure");
  if (vm.count("exposure")) {
    f.exposure = vm["exposure"].as<double>();
    if (!std::isfinite(f.exposure) || std::fabs(f.exposure) > 64)
      return std::string("--exposure must be a number of stops in [-64, 64]");
  }
  if (f.mode == FlipMode::ldr && (vm.count("tone-mapper") || f.start_exposure || f.stop_exposure))
    return std::string("--tone-mapper and --start/stop-exposure are HDR-FLIP's (--flip hdr)");
  if (f.mode == FlipMode::hdr && vm.count("exposure"))
    return std::string("--exposure is LDR-FLIP's; HDR-FLIP takes --start/stop-exposure");
  o.flip = f;
  return std::nullopt;
}

std::optional<int> parse_compare_options(const std::vector<std::string>& args, CompareOptions& o) {
  po::options_description opts(
      "usage: penumbra compare TEST.exr REFERENCE.exr [options]\n\n"
      "Compares a render with a reference (EXR, or PNG decoded from sRGB) on linear radiance:\n"
      "RMSE (over R, G, B of all pixels, as idiff), relMSE (epsilon 0.01), SSIM of display-\n"
      "encoded luminance, the largest channel difference, and RMSE over the penumbra (pixels\n"
      "whose reference visibility.fraction is in (0.01, 0.99)). Pixels with NaN or infinity\n"
      "are counted and left out; any in the test fails the comparison. Exit codes as idiff:\n"
      "0 pass, 1 warn, 2 fail, 3 images of different sizes, 4 a bad file or option.\n\n"
      "FLIP (--metric flip, or any --flip option) adds the perceptual difference of\n"
      "Andersson et al. (HPG 2020; HDR-FLIP, EG 2021): its mean, the quartiles of the error\n"
      "weighted by itself, and its mean over the penumbra; --heatmap then draws the FLIP map\n"
      "(0 black to 1 white).\n\noptions");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add("json", po::bool_switch(&o.as_json),
      "print one JSON object: rmse, relmse, ssim, max_error, penumbra_rmse, result, ...");
  add("fail", po::value<double>(),
      "fail (exit 2) when the metric is above this (default, with neither --fail nor --warn: "
      "1e-6 on the largest difference, as idiff)");
  add("warn", po::value<double>(), "warn (exit 1) when the metric is above this");
  add("metric", po::value(&o.metric),
      "what --fail and --warn apply to: rmse (default), relmse, max, penumbra (relative), flip "
      "(mean FLIP), flip-penumbra (mean FLIP over the penumbra)");
  add("flip", po::value<std::string>(),
      "FLIP's kind: hdr (default; the images as rendered, tone mapped at several exposures) or "
      "ldr (the images clamped to [0, 1] as a display shows them)");
  add("ppd", po::value<double>(),
      "FLIP: the viewer's pixels per degree (default 67.02: 0.7 m from a 0.7 m wide 3840-pixel "
      "screen); or give the screen:");
  add("screen-distance", po::value<double>(), "FLIP: viewing distance in metres (default 0.7)");
  add("screen-width", po::value<double>(), "FLIP: screen width in metres (default 0.7)");
  add("screen-resolution", po::value<int>(), "FLIP: screen width in pixels (default 3840)");
  add("tone-mapper", po::value<std::string>(), "HDR-FLIP: aces (default), reinhard or hable");
  add("start-exposure", po::value<double>(),
      "HDR-FLIP: the first exposure in stops (default: the reference's brightest pixel at 0.85)");
  add("stop-exposure", po::value<double>(),
      "HDR-FLIP: the last exposure (default: the reference's median luminance at 0.85)");
  add("exposure", po::value<double>(), "LDR-FLIP: stops applied before the clamp (default 0)");
  add("heatmap", po::value(&o.heatmap),
      "write a false-colour map (PNG, or -): the relative error, or with FLIP the FLIP map");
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
  if (o.metric != "rmse" && o.metric != "relmse" && o.metric != "max" && o.metric != "penumbra" &&
      !is_flip_metric(o.metric))
    return usage("--metric must be rmse, relmse, max, penumbra, flip or flip-penumbra, not '" +
                 o.metric + "'");
  if (auto error = parse_flip_options(vm, o)) return usage(*error);
  for (const char* flag : {"fail", "warn"})
    if (vm.count(flag)) {
      const double t = vm[flag].as<double>();
      if (!(t >= 0) || !std::isfinite(t))
        return usage(std::string("--") + flag + " must be a finite number >= 0");
      (flag[0] == 'f' ? o.fail : o.warn) = t;
    }
  // No threshold given: idiff's default, a pixel that differs by more than 1e-6 fails (on the
  // largest difference, unless --metric says which measure).
  if (!o.fail && !o.warn) {
    o.fail = kDefaultFail;
    o.default_threshold = true;
    if (!vm.count("metric")) o.metric = "max";
  }
  return std::nullopt;
}

// An image to compare: an EXR as it is (scene-linear), a PNG decoded from sRGB to linear, so
// that every measure sees linear values (LDR-FLIP of two PNGs is then the paper's own input).
Image read_comparable(const std::string& path) {
  if (file_extension(path) != "png") return color::read_exr(path);
  Image image = color::read_png(path);
  for (const char* c : {"R", "G", "B"})
    for (float& v : image.find(c)->values) v = float(srgb_decode(v));
  return image;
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
    const Image test = read_comparable(o.test);
    const Image reference = read_comparable(o.reference);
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
    std::optional<FlipResult> f;
    if (o.flip) {
      try {
        f = flip(test, reference, *o.flip, fraction ? &fraction->values : nullptr);
      } catch (const InputError&) {
        throw;
      } catch (const Error& e) {
        throw InputError(o.test, "", std::string(e.what()) + " (reference " + o.reference + ")");
      }
    }
    if (!o.heatmap.empty()) {
      const std::vector<uint8_t> heatmap =
          f ? false_colour(f->map, 1.0) : error_heatmap(test, reference, o.heatmap_max);
      outputs.write(o.heatmap, color::encode_png(test.width, test.height, heatmap));
      outputs.commit();
    }
    std::string why;
    const CompareExit result = verdict(m, f, o, why);
    // The report goes to stderr when the heatmap takes stdout.
    print_metrics(outputs.writes_stdout() ? stderr : stdout, m, f, o,
                  result == kPass   ? "pass"
                  : result == kWarn ? "warn"
                                    : "fail",
                  why);
    return result;
  } catch (const std::exception& e) {
    const int code = command_failed("compare", e);
    return code == kCancelled ? code : kCompareError;
  }
}

}  // namespace penumbra::app
