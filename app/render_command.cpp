// penumbra render: scene or mesh in, linear EXR (+ display PNG, + stats JSON) out.
// Everything that can be checked before rendering is checked first (the OCIO config, display and
// view, output paths), so a bad option costs no render time and no file is touched.

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "options.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/penumbra.h"
#include "progress.h"

namespace penumbra::app {
namespace po = boost::program_options;

namespace {

std::atomic<bool> g_cancel{false};
extern "C" void on_signal(int) {
  g_cancel = true;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

nlohmann::json stats_json(const RenderStats& s, double load, double output,
                          const std::string& scene) {
  nlohmann::json j = {
      {"scene", scene},
      {"integrator", s.integrator},
      {"width", s.width},
      {"height", s.height},
      {"spp", s.samples_per_pixel},
      {"seed", s.seed},
      {"reflection_depth", s.reflection_depth},
      {"threads", s.threads},
      {"triangles", s.triangles},
      {"visibility_tests", s.visibility_tests},
      {"visibility_tests_per_pixel", double(s.visibility_tests) / (double(s.width) * s.height)},
      {"camera_rays", s.camera_rays},
      {"reflection_rays", s.reflection_rays},
      {"seconds",
       {{"load", load},
        {"build", s.build_seconds},
        {"render", s.render_seconds},
        {"output", output}}},
      {"thread_seconds",
       {{"tracing", s.trace_thread_seconds}, {"estimating", s.estimate_thread_seconds}}}};
  if (s.integrator == "adaptive") {
    const AdaptiveParams& a = s.adaptive;
    j["adaptive"] = {
        {"patch_samples", a.patch_samples == PatchSamples::corner ? "corner" : "jittered"},
        {"split", a.split == PatchSplit::midpoint ? "midpoint" : "even"},
        {"initial_patches", a.initial_patches},
        {"illumination_threshold", a.illumination_threshold},
        {"noise_threshold", a.noise_threshold},
        {"max_depth", a.max_depth},
        {"samples_per_patch", a.samples_per_patch},
        {"packets", a.packets},
        {"blocks", a.block_size},
        {"boundary_value", a.boundary_value},
        {"complex_samples", a.complex_samples},
        {"complex_probes", a.complex_probes},
        {"patches_visited", s.patches_visited},
        {"subdivisions", s.subdivisions},
        {"coherent_packets", s.coherent_packets},
        {"split_packets", s.split_packets},
        {"interpolated_points", s.interpolated_points},
        {"classified_points", s.classified_points},
        {"complex_points", s.complex_points}};
  }
  return j;
}

}  // namespace

int render_command(const std::vector<std::string>& args) {
  std::string input, exr_path, png_path, stats_path, integrator, config, display, view, light;
  std::string patch_samples, split, boundary_value, packets, blocks;
  std::vector<std::string> looks;
  int width = 0, height = 0, spp = 0, threads = 0, reflection_depth = -1;
  int initial_patches = 0, max_depth = 0, samples_per_patch = 0, complex_samples = 0,
      complex_probes = 0;
  double illumination_threshold = 0, noise_threshold = 0;
  uint64_t seed = 0;
  bool half = false, quiet = false;

  po::options_description opts(
      "usage: penumbra render SCENE_OR_MESH -o OUT.exr [options]\n\n"
      "Renders a JSON scene or a bare mesh (OBJ, PLY, OFF, STL, OM: auto-framed camera, ground\n"
      "plane, default light) to a linear scene-referred OpenEXR, optionally a display "
      "PNG.\n\noptions");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add("output,o", po::value(&exr_path), "linear OpenEXR output (R G B A + AOVs)");
  add("png", po::value(&png_path), "display-encoded 8-bit PNG output");
  add("stats", po::value(&stats_path), "write render statistics as JSON");
  add("width", po::value(&width), "image width (default: the scene's)");
  add("height", po::value(&height), "image height (default: the scene's)");
  add("integrator", po::value(&integrator),
      "adaptive, brute or ratio (default: the scene's, else adaptive)");
  add("spp", po::value(&spp), "brute, ratio: light samples per pixel per light (default 100)");
  add("patch-samples", po::value(&patch_samples), "adaptive: corner (default) or jittered");
  add("split", po::value(&split),
      "adaptive: midpoint (default) or even (equal angle / form factor for the pivot)");
  // Defaults shown in the help come from the parameters themselves, so they cannot drift.
  const AdaptiveParams defaults;
  auto number = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  add("initial-patches", po::value(&initial_patches),
      ("adaptive: initial patches per light (default " + number(defaults.initial_patches) + ")")
          .c_str());
  add("illumination-threshold", po::value(&illumination_threshold),
      "adaptive: form factor per initial patch; > 0 replaces --initial-patches (default 0)");
  add("max-depth", po::value(&max_depth),
      ("adaptive: bisections of a partly visible patch below its initial size (default " +
       number(defaults.max_depth) + ")")
          .c_str());
  add("noise-threshold", po::value(&noise_threshold),
      ("adaptive: past --max-depth, up to " + number(defaults.noise_extra_depth) +
       " more bisections while discontinuities/sample exceed this (default " +
       number(defaults.noise_threshold) + ")")
          .c_str());
  add("samples-per-patch", po::value(&samples_per_patch),
      "adaptive: samples per patch side (corner: 1 = the corners; jittered: default 2)");
  add("packets", po::value(&packets), "adaptive: on (default) or off: 4x4 points share decisions");
  add("blocks", po::value(&blocks),
      ("adaptive: block classification size 4, 8, 16 or off (default " +
       (defaults.block_size ? number(defaults.block_size) : std::string("off")) + ")")
          .c_str());
  add("boundary-value", po::value(&boundary_value),
      "adaptive: on or off (default): boundary-value illumination");
  add("complex-samples", po::value(&complex_samples),
      ("adaptive: samples of the ratio-estimator fallback where corners can miss thin "
       "occluders; 0 = off (default " +
       number(defaults.complex_samples) + ")")
          .c_str());
  add("complex-probes", po::value(&complex_probes),
      ("adaptive: Sobol' probes per packet (from its pivot) that check the corners' "
       "classification (default " +
       number(defaults.complex_probes) + ")")
          .c_str());
  add("reflection-depth", po::value(&reflection_depth), "mirror bounces (default 1)");
  add("threads", po::value(&threads), "render threads (default: all cores)");
  add("seed", po::value(&seed), "sampler seed (default: the scene's, else 0)");
  add("light", po::value(&light), "default light of a bare mesh: rect (default) or linear");
  add("config", po::value(&config), "OCIO config (default: $OCIO, else the bundled config)");
  add("display", po::value(&display), "OCIO display for the PNG (default: the config's)");
  add("view", po::value(&view), "OCIO view for the PNG (default: the display's)");
  add("look", po::value(&looks)->composing(), "OCIO look for the PNG (repeatable, in order)");
  add("half", po::bool_switch(&half), "write the EXR as half floats (default float)");
  add("quiet,q", po::bool_switch(&quiet), "no progress output");
  po::variables_map vm;
  if (auto exit = parse_command_line("render", args, opts, {{"input", &input}}, vm)) return *exit;
  auto usage_error = [](const std::string& what) { return app::usage_error("render", what); };
  if (input.empty()) return usage_error("no scene or mesh file given");
  if (exr_path.empty()) return usage_error("no output given (-o OUT.exr)");
  if (file_extension(exr_path) != "exr")
    return usage_error("-o must name an .exr file: " + exr_path);
  if (!png_path.empty() && file_extension(png_path) != "png")
    return usage_error("--png must name a .png file: " + png_path);
  if (!light.empty() && light != "rect" && light != "linear")
    return usage_error("--light must be rect or linear, not '" + light + "'");

  // From here on a signal asks the render to stop (it may arrive while the scene still loads).
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    RenderParams params;
    IntegratorSettings& set = params.settings;
    auto on_off = [](const std::string& option, const std::string& value) {
      if (value == "on") return true;
      if (value == "off") return false;
      throw InputError("--" + option + " must be on or off, not '" + value + "'");
    };
    if (vm.count("integrator")) set.type = parse_integrator(integrator);
    if (vm.count("spp")) set.samples_per_pixel = spp;
    if (vm.count("seed")) set.seed = seed;
    if (vm.count("reflection-depth")) set.reflection_depth = reflection_depth;
    if (vm.count("patch-samples")) set.patch_samples = parse_patch_samples(patch_samples);
    if (vm.count("split")) set.split = parse_patch_split(split);
    if (vm.count("initial-patches")) set.initial_patches = initial_patches;
    if (vm.count("illumination-threshold")) set.illumination_threshold = illumination_threshold;
    if (vm.count("noise-threshold")) set.noise_threshold = noise_threshold;
    if (vm.count("max-depth")) set.max_depth = max_depth;
    if (vm.count("samples-per-patch")) set.samples_per_patch = samples_per_patch;
    if (vm.count("packets")) set.packets = on_off("packets", packets);
    if (vm.count("boundary-value")) set.boundary_value = on_off("boundary-value", boundary_value);
    if (vm.count("blocks")) set.block_size = parse_block_size(blocks);
    if (vm.count("complex-samples")) set.complex_samples = complex_samples;
    if (vm.count("complex-probes")) set.complex_probes = complex_probes;
    if (vm.count("width")) params.width = width;
    if (vm.count("height")) params.height = height;
    params.threads = threads;
    if (threads < 0) return usage_error("--threads must be >= 0");

    // The display transform first: a bad config, display or view fails before any work.
    std::optional<color::OutputTransform> display_transform;
    if (!png_path.empty()) {
      color::OutputTransformParams display_params;
      display_params.config = config;
      display_params.display = display;
      display_params.view = view;
      display_params.looks = looks;
      display_transform.emplace(display_params);
    }

    auto t0 = Clock::now();
    SceneLoadOptions load_options;
    load_options.default_light = light == "linear" ? DefaultLight::linear : DefaultLight::rect;
    Scene scene = load_scene(input, load_options);
    const double load_seconds = seconds_since(t0);

    ProgressBar bar("rendering", !quiet && stderr_is_terminal());
    params.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
    params.cancel = &g_cancel;
    RenderResult result = render(scene, params);
    bar.finish();

    t0 = Clock::now();
    color::ExrMetadata exr_meta;
    exr_meta.strings["software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
    exr_meta.strings["penumbra:integrator"] = result.stats.integrator;
    exr_meta.strings["penumbra:colorspace"] = "Linear Rec.709 (sRGB)";
    color::write_exr(exr_path, result.image,
                     half ? color::ExrPixelType::half : color::ExrPixelType::float32, exr_meta);
    std::printf("wrote %s\n", exr_path.c_str());
    if (display_transform) {
      color::PngMetadata png_meta;
      png_meta.srgb = display_transform->display() == "sRGB";
      png_meta.text["Software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
      png_meta.text["penumbra:display"] = display_transform->display();
      png_meta.text["penumbra:view"] = display_transform->view();
      png_meta.text["penumbra:transform"] = display_transform->description();
      color::write_png(png_path, result.image.width, result.image.height,
                       display_transform->to_8bit(result.image), png_meta);
      std::printf("wrote %s\n", png_path.c_str());
    }
    const double output_seconds = seconds_since(t0);
    if (!stats_path.empty()) {
      write_text_file_atomically(
          stats_path, stats_json(result.stats, load_seconds, output_seconds, input).dump(2) + "\n");
      std::printf("wrote %s\n", stats_path.c_str());
    }
    if (!quiet) {
      const RenderStats& s = result.stats;
      std::fprintf(stderr, "%dx%d, %s, %.2f visibility tests/pixel, render %.2fs on %d threads\n",
                   s.width, s.height, s.integrator.c_str(),
                   double(s.visibility_tests) / (double(s.width) * s.height), s.render_seconds,
                   s.threads);
    }
    return kOk;
  } catch (const CancelledError&) {
    std::fprintf(stderr, "\npenumbra render: cancelled; no output written\n");
    return kCancelled;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra render: %s\n", e.what());
    return kFailure;
  }
}

}  // namespace penumbra::app
