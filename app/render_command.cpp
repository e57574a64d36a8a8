// penumbra render: scene or mesh in, linear EXR (+ display PNG, + stats JSON) out.
// Three steps: parse the command line (integrator parameters come from the integrators' own
// tables), check what can be checked before rendering (the output paths, the OCIO config,
// display and view), then render and write the outputs as one set (penumbra/output_set.h). A bad
// option costs no render time, and a failed or cancelled run touches no file.

#include <tbb/parallel_invoke.h>
#include <boost/program_options.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <tuple>

#include "commands.h"
#include "distributed/same_inputs.h"
#include "distributed/world.h"
#include "options.h"
#include "penumbra/cancel.h"
#include "penumbra/color/display_image.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/output_pattern.h"
#include "penumbra/output_set.h"
#include "penumbra/penumbra.h"
#include "penumbra/render_report.h"
#include "penumbra/stopwatch.h"
#include "progress.h"
#include "signals.h"

namespace penumbra::app {
namespace po = boost::program_options;

namespace {

// What the command line asks for.
struct RenderOptions {
  std::string input, exr_path, png_path, stats_path, integrator, config, display, view, light;
  std::string light_from = "camera";
  std::string dither = "on";
  int bit_depth = 8;
  std::string up = "y";
  std::string orbit;  // "AZIMUTH,ELEVATION"
  std::string sky;    // "L" or "R,G,B"
  std::string sky_map;
  std::string frames;                    // "A:B[:STEP]"
  std::vector<std::string> more_inputs;  // a batch: every input after the first
  int turntable = 0;
  double fov = 0, fit = 0, distance = 0;
  std::string exr_compression = "zip";
  std::string bvh_quality = "auto";
  std::vector<std::string> looks;
  double exposure = 0;
  double target_error = 0, budget = 0;
  bool strict = false;
  int width = 0, height = 0, threads = 0, reflection_depth = -1;
  int pixel_samples = RenderParams::kDefaultPixelSamples;
  std::string seed;
  bool half = false, quiet = false, flat = false;
  std::string terminator = "on";
  std::string alpha = "flatten";  // the PNG's alpha: flatten or keep
  double smooth_angle = -1;       // given: in [0, 180]
  // Integrator parameters by key: the flag that sets one, and its text when given.
  struct ParameterOption {
    std::string flag, text;
  };
  std::map<std::string, ParameterOption> parameters;
};

// Where the output time went: the display transform, and encoding and writing each file.
struct OutputTimes {
  double transform = 0, exr = 0, png = 0;  // each part's own time
  double wall = 0;                         // all of them, side by side
};

// The format of the display image (--png, or -o OUT.png): by its extension, checked when the
// options were read; a PNG on standard output.
color::DisplayFormat display_image_format(const RenderOptions& o) {
  return o.png_path == "-" ? color::DisplayFormat::png : *color::display_format_of(o.png_path);
}

// Options given that do nothing for this input and these outputs: said, since a user who gives
// one expects it to matter.
std::vector<std::string> options_without_effect(const RenderOptions& o, const po::variables_map& vm,
                                                const Scene& scene) {
  std::vector<std::string> out;
  if (vm.count("light") && file_extension(o.input) == "json")
    out.push_back("--light has no effect on a JSON scene (it picks a bare mesh's default light)");
  if (vm.count("light-from") && file_extension(o.input) == "json")
    out.push_back("--light-from has no effect on a JSON scene (it places a bare mesh's light)");
  if (vm.count("up") && file_extension(o.input) == "json")
    out.push_back("--up has no effect on a JSON scene (it turns a bare mesh)");
  if (vm.count("frames") && !scene.has_camera_path())
    out.push_back(
        "--frames: the scene has no camera path (--turntable, or a JSON camera's "
        "\"turntable\"), so every frame is the same picture");
  if (vm.count("fit") && vm.count("distance"))
    out.push_back("--fit has no effect with --distance (the distance places the camera)");
  if (o.png_path.empty())
    for (const char* flag : {"display", "view", "look", "exposure", "config", "alpha", "dither"})
      if (vm.count(flag))
        out.push_back(std::string("--") + flag +
                      " has no effect without --png (the EXR is scene-linear)");
  if (o.exr_path.empty())
    for (const char* flag : {"half", "exr-compression"})
      if (vm.count(flag) && !vm[flag].defaulted())
        out.push_back(std::string("--") + flag + " has no effect: -o " + o.png_path +
                      " writes no EXR");
  if (!o.png_path.empty() && color::is_scene_linear(display_image_format(o)))
    for (const char* flag : {"display", "view", "look", "exposure", "dither"})
      if (vm.count(flag))
        out.push_back(std::string("--") + flag + " has no effect on " + o.png_path +
                      " (a Radiance HDR holds the light as rendered)");
  if (scene.lights.empty() && !scene.has_sky())
    out.push_back("the scene has no lights: only the background shows");
  if (!scene.has_sky())
    for (const auto& [key, option] : o.parameters)
      if (key.rfind("sky_", 0) == 0 && vm.count(option.flag))
        out.push_back("--" + option.flag + " has no effect: the scene has no sky (--sky)");
  return out;
}

// The first output path given (standard output aside) that `has` is false for, or null.
const std::string* output_without(const RenderOptions& o, bool (*has)(const std::string&)) {
  for (const std::string* path : {&o.exr_path, &o.png_path, &o.stats_path})
    if (!path->empty() && *path != "-" && !has(*path)) return path;
  return nullptr;
}

// A whole integer in [-kMaxFrameNumber, kMaxFrameNumber], nothing else (no "1e3", no "0x10",
// no overflow).
std::optional<int64_t> parse_frame_number(const std::string& text) {
  if (text.empty() || text.size() > 11) return std::nullopt;
  const size_t digits = text[0] == '-' || text[0] == '+' ? 1 : 0;
  if (digits == text.size() || text.find_first_not_of("0123456789", digits) != std::string::npos)
    return std::nullopt;
  const int64_t v = std::stoll(text);
  if (v > kMaxFrameNumber || v < -kMaxFrameNumber) return std::nullopt;
  return v;
}

// "A:B" or "A:B:STEP": the frames A, A + STEP, ... up to B (at most a million).
std::optional<std::vector<int>> parse_frames(const std::string& text) {
  std::vector<std::string> parts{""};
  for (char c : text)
    if (c == ':')
      parts.emplace_back();
    else
      parts.back().push_back(c);
  if (parts.size() != 2 && parts.size() != 3) return std::nullopt;
  std::vector<int64_t> v;
  for (const std::string& part : parts)
    if (const auto n = parse_frame_number(part))
      v.push_back(*n);
    else
      return std::nullopt;
  const int64_t a = v[0], b = v[1], step = v.size() == 3 ? v[2] : 1;
  if (a > b || step < 1 || (b - a) / step >= 1000000) return std::nullopt;
  std::vector<int> frames;
  for (int64_t f = a; f <= b; f += step) frames.push_back(int(f));
  return frames;
}

// "AZIMUTH,ELEVATION" in degrees, each in range.
std::optional<std::pair<float, float>> parse_orbit(const std::string& text) {
  const size_t comma = text.find(',');
  if (comma == std::string::npos) return std::nullopt;
  try {
    size_t used_a = 0, used_e = 0;
    const std::string a = text.substr(0, comma), e = text.substr(comma + 1);
    const double az = std::stod(a, &used_a), el = std::stod(e, &used_e);
    if (used_a != a.size() || used_e != e.size()) return std::nullopt;
    if (!(std::abs(az) <= 360) || !(std::abs(el) <= 89)) return std::nullopt;
    return std::pair{float(az), float(el)};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// "L" or "R,G,B": finite, non-negative.
std::optional<Vec3> parse_sky(const std::string& text) {
  std::vector<float> v;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string part = text.substr(start, comma - start);
    try {
      size_t used = 0;
      const double x = std::stod(part, &used);
      if (used != part.size() || !(x >= 0) || !(x <= 1e30)) return std::nullopt;
      v.push_back(float(x));
    } catch (const std::exception&) {
      return std::nullopt;
    }
    start = comma + 1;
  }
  if (v.size() == 1) return Vec3{v[0], v[0], v[0]};
  if (v.size() == 3) return Vec3{v[0], v[1], v[2]};
  return std::nullopt;
}

std::string text_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Digits only, and at most 2^64 - 1 (std::stoull alone takes "-1" and wraps it).
bool is_unsigned_integer(const std::string& text) {
  if (text.empty() || text.size() > 20 || text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  return text.size() < 20 || text <= "18446744073709551615";
}

// Every integrator's parameters as options; a key several integrators share is one option.
void add_integrator_options(po::options_description_easy_init& add, RenderOptions& o) {
  std::vector<std::string> keys;
  std::map<std::string, std::pair<ParameterInfo, std::vector<std::string>>> by_key;
  for (const std::string& name : integrator_names())
    for (const ParameterInfo& p : integrator_parameters(name)) {
      auto [it, is_new] = by_key.try_emplace(p.key, p, std::vector<std::string>{});
      it->second.second.push_back(name);
      if (is_new) keys.push_back(p.key);
    }
  for (const std::string& key : keys) {
    const auto& [info, users] = by_key.at(key);
    std::string help = join(users) + ": " + info.help;
    if (info.kind == ParameterKind::choice) help += " (" + join(info.choices, ", ") + ")";
    if (info.kind == ParameterKind::boolean) help += " (on, off)";
    if (info.kind == ParameterKind::integer)
      help += " (" + std::to_string(int64_t(info.min)) + " to " +
              std::to_string(int64_t(info.max)) + ")";
    if (info.kind == ParameterKind::real)
      help += " (" + text_number(info.min) + " to " + text_number(info.max) + ")";
    help += " (default " + info.default_text + ")";
    RenderOptions::ParameterOption& option = o.parameters[key];
    option.flag = info.flag();
    add(option.flag.c_str(), po::value(&option.text), help.c_str());
  }
  // Old names still work, and warn (the render's warnings say the new name).
  for (const auto& [old_key, new_key] : renamed_parameters()) {
    if (!by_key.count(new_key)) continue;
    RenderOptions::ParameterOption& option = o.parameters[old_key];
    option.flag = parameter_flag(old_key);
    const std::string help = "old name of --" + parameter_flag(new_key) + " (warns)";
    add(option.flag.c_str(), po::value(&option.text), help.c_str());
  }
}

// Parses the command line; returns the exit code when the command should stop now.
std::optional<int> parse_render_options(const std::vector<std::string>& args, RenderOptions& o,
                                        po::variables_map& vm) {
  po::options_description opts(
      "usage: penumbra render SCENE_OR_MESH... -o OUT.exr [options]\n\n"
      "Renders a JSON scene or a bare mesh (OBJ, PLY, OFF, STL, OM, glTF: auto-framed camera or\n"
      "the glTF's, ground plane, default light) to a linear scene-referred OpenEXR and, with\n"
      "--png, a display image (PNG, TIFF, JPEG or Radiance HDR); or, with -o OUT.png, to the\n"
      "display image alone.\n\noptions");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add("output,o", po::value(&o.exr_path),
      "the output: a linear OpenEXR (.exr: R G B A + AOVs), or a display image alone (.png, "
      ".tif, .jpg through the view; .hdr scene-linear)");
  add("png", po::value(&o.png_path),
      "a display image beside the EXR: .png, .tif or .jpg (through the view) or .hdr "
      "(scene-linear), by its extension; - is a PNG on standard output");
  add("display-image", po::value(&o.png_path), "the same as --png (its name says more)");
  add("bit-depth", po::value(&o.bit_depth),
      "bits a channel of a PNG or TIFF display image: 8 (default) or 16; a JPEG holds 8");
  add("dither", po::value(&o.dither),
      "8-bit display images: on (default: a fine deterministic noise of a step, so gradients "
      "show no contours) or off");
  add("stats", po::value(&o.stats_path), "write render statistics as JSON");
  const std::string sides = "1 to " + std::to_string(RenderLimits::kMaxResolution);
  add("width", po::value(&o.width),
      ("image width (" + sides +
       "; default: the scene's; given alone, the height keeps the aspect ratio)")
          .c_str());
  add("height", po::value(&o.height),
      ("image height (" + sides + "; default: the scene's; alone, likewise)").c_str());
  add("pixel-samples", po::value(&o.pixel_samples),
      ("camera samples in a pixel on an edge (adaptive anti-aliasing, box filter; 1 to " +
       std::to_string(RenderParams::kMaxPixelSamples) + "; 1: off; default " +
       std::to_string(RenderParams::kDefaultPixelSamples) + ")")
          .c_str());
  add("terminator-offset", po::value(&o.terminator),
      "on (default): shadow rays start on the smooth surface the vertex normals describe, so "
      "low-poly smooth meshes show no faceted self-shadow (Hanika 2021); off: on the triangles");
  add("integrator", po::value(&o.integrator),
      ("integrator: " + join(integrator_names()) + " (default: the scene's, else " +
       kDefaultIntegrator + ")")
          .c_str());
  add("target-error", po::value(&o.target_error),
      "quality as the one knob: the penumbra's relative RMSE to reach (0.01 = 1%); a pilot "
      "of the image's tiles sets the integrator's quality parameter (adaptive: "
      "split_tolerance; brute, ratio: light_samples)");
  add("budget", po::value(&o.budget),
      "quality by cost: the render's mean visibility tests per pixel (the pilot's, reported "
      "apart, come on top); a pilot sets the quality parameter as --target-error does, and the "
      "render keeps to the budget in waves of tiles");
  add_integrator_options(add, o);
  add("reflection-depth", po::value(&o.reflection_depth),
      ("mirror bounces (0 to " + std::to_string(RenderLimits::kMaxReflectionDepth) + "; default 1)")
          .c_str());
  add("threads", po::value(&o.threads),
      ("render threads (0 to " + std::to_string(RenderParams::kMaxThreads) +
       "; default 0: all cores)")
          .c_str());
  add("seed", po::value(&o.seed), "sampler seed (default: the scene's, else 0)");
  add("light", po::value(&o.light), "default light of a bare mesh: rect (default) or linear");
  add("light-from", po::value(&o.light_from),
      "where a bare mesh's light stands: camera (default: it turns with --orbit's azimuth, "
      "above and to the camera's right, so the side the camera sees is lit) or fixed (to the "
      "mesh, as --orbit -30 puts it)");
  add("up", po::value(&o.up),
      "a bare mesh's up axis: x, y (default), z (Blender's: -y faces the viewer), -x, -y, -z "
      "(either case)");
  add("smooth-angle", po::value(&o.smooth_angle),
      "meshes without normals of their own: edges bending by more than DEG degrees stay sharp "
      "(0: flat, 180: smooth everywhere; default auto: 30 where that separates the mesh's "
      "edges cleanly, else 180)");
  add("flat", po::bool_switch(&o.flat), "shade every face flat, ignoring the files' normals");
  add("orbit", po::value(&o.orbit),
      "frame the camera from AZIMUTH,ELEVATION in degrees around the up axis (0: the front, "
      "positive to the right; default for a bare mesh -30,20: front-left, above); on a JSON "
      "scene this frames its camera too");
  add("fov", po::value(&o.fov), "vertical field of view in degrees (default: the scene's; 35)");
  add("fit", po::value(&o.fit),
      "framing margin: the bounding sphere times this fits the image (default 1)");
  add("distance", po::value(&o.distance),
      "framing distance from the bounds' centre (default: as --fit makes it)");
  add("sky", po::value(&o.sky),
      ("uniform sky radiance L or R,G,B lighting the scene and seen behind it (0: none; "
       "default: the scene's, for a bare mesh " +
       text_number(kBareMeshSky) + ")")
          .c_str());
  add("sky-map", po::value(&o.sky_map),
      "latitude-longitude EXR of the sky's radiance (top row up, centre column -z), scaled by "
      "--sky (default 1); lights the scene and is seen behind it");
  add("frames", po::value(&o.frames),
      "render frames A to B (inclusive) in steps of STEP of the scene's camera path; outputs "
      "name the frame with a run of # (out_####.exr)");
  add("turntable", po::value(&o.turntable),
      "a camera path of FRAMES frames turning once around the up axis through what the camera "
      "looks at (over the scene's)");
  add("config", po::value(&o.config), "OCIO config (default: $OCIO, else the bundled config)");
  add("display", po::value(&o.display), "OCIO display for the PNG (default: the config's)");
  add("view", po::value(&o.view), "OCIO view for the PNG (default: the display's)");
  add("look", po::value(&o.looks)->composing(), "OCIO look for the PNG (repeatable, in order)");
  add("exposure", po::value(&o.exposure),
      "exposure of the PNG in stops, in scene-linear before the view (the EXR stays as "
      "rendered; default 0)");
  add("half", po::bool_switch(&o.half), "write the EXR as half floats (default float)");
  add("alpha", po::value(&o.alpha),
      "the PNG's alpha: flatten (default: opaque, the background as rendered) or keep (the "
      "render's coverage: the background transparent); as color's --alpha");
  add("exr-compression", po::value(&o.exr_compression),
      "EXR compression: none, zip (default), piz, dwaa (lossy)");
  add("bvh-quality", po::value(&o.bvh_quality),
      "BVH build: auto (default: low when the triangles outnumber half the pixels times the "
      "lights, else medium), low, medium, high");
  add("strict", po::bool_switch(&o.strict), "treat warnings as errors (no output is written)");
  add("quiet,q", po::bool_switch(&o.quiet), "no progress output, no \"wrote\" lines");
  if (auto exit =
          parse_command_line("render", args, opts, {{"input", &o.input}}, vm, &o.more_inputs))
    return exit;
  auto usage_error = [](const std::string& what) { return app::usage_error("render", what); };
  if (o.input.empty()) return usage_error("no scene or mesh file given");
  if (o.exr_path.empty()) return usage_error("no output given (-o OUT.exr)");
  if (vm.count("png") && vm.count("display-image"))
    return usage_error("--png and --display-image are the same option: give one");
  if (file_extension(o.exr_path) != "exr") {
    // -o OUT.png: the display image alone, no EXR.
    if (!color::display_format_of(o.exr_path))
      return usage_error(std::string("-o must name an .exr file or a display image (") +
                         color::display_format_list() + "): " + o.exr_path);
    if (!o.png_path.empty())
      return usage_error("-o " + o.exr_path +
                         " is the display image; --png names another: give one of them");
    o.png_path = o.exr_path;
    o.exr_path.clear();
  }
  if (!o.png_path.empty() && o.png_path != "-" && !color::display_format_of(o.png_path))
    return usage_error(std::string("--png must name a display image (") +
                       color::display_format_list() +
                       ", or - for a PNG on standard output): " + o.png_path);
  if (o.dither != "on" && o.dither != "off")
    return usage_error("--dither must be on or off, not '" + o.dither + "'");
  if (vm.count("bit-depth") && o.png_path.empty())
    return usage_error("--bit-depth is for a display image (--png, or -o OUT.png)");
  if (vm.count("bit-depth") && !color::holds_bit_depth(display_image_format(o), o.bit_depth))
    return usage_error("--bit-depth " + std::to_string(o.bit_depth) + ": a " +
                       color::display_format_name(display_image_format(o)) + " holds " +
                       color::bit_depths_text(display_image_format(o)));
  if (!color::exr_compression_named(o.exr_compression))
    return usage_error("--exr-compression must be none, zip, piz or dwaa, not '" +
                       o.exr_compression + "'");
  if (!color::is_valid_exposure(o.exposure))
    return usage_error("--exposure must be a finite number of stops within +-64");
  if (!bvh_quality_named(o.bvh_quality))
    return usage_error("--bvh-quality must be auto, low, medium or high, not '" + o.bvh_quality +
                       "'");
  if (!up_axis_named(o.up))
    return usage_error("--up must be x, y, z, -x, -y or -z, not '" + o.up + "'");
  if (o.alpha != "flatten" && o.alpha != "keep")
    return usage_error("--alpha must be flatten or keep, not '" + o.alpha + "'");
  if (o.terminator != "on" && o.terminator != "off")
    return usage_error("--terminator-offset must be on or off, not '" + o.terminator + "'");
  if (vm.count("smooth-angle") && !(o.smooth_angle >= 0 && o.smooth_angle <= 180))
    return usage_error("--smooth-angle must be in [0, 180] degrees");
  if (vm.count("smooth-angle") && o.flat)
    return usage_error("--smooth-angle and --flat are alternatives");
  if (!o.more_inputs.empty())
    if (const std::string* path = output_without(o, pattern_has_stem))
      return usage_error(
          "with several inputs, every output names its input with {stem} "
          "(thumbs/{stem}.png), not '" +
          *path + "'");
  if (vm.count("frames") && !parse_frames(o.frames))
    return usage_error("--frames must be A:B or A:B:STEP (integers within +-" +
                       std::to_string(kMaxFrameNumber) +
                       ", A <= B, STEP >= 1, at most 1000000 frames), not '" + o.frames + "'");
  if (vm.count("turntable") && (o.turntable < 1 || o.turntable > 1000000))
    return usage_error("--turntable must be in [1, 1000000], not " + std::to_string(o.turntable));
  if (vm.count("frames") && parse_frames(o.frames)->size() > 1)
    if (const std::string* path = output_without(o, pattern_has_frame))
      return usage_error(
          "with several --frames, every output names its frame with a run of # "
          "(out_####.exr), not '" +
          *path + "'");
  if (vm.count("sky") && !parse_sky(o.sky))
    return usage_error("--sky must be a radiance L or R,G,B (finite, >= 0), not '" + o.sky + "'");
  if (vm.count("orbit") && !parse_orbit(o.orbit))
    return usage_error(
        "--orbit must be AZIMUTH,ELEVATION in degrees (azimuth within +-360, "
        "elevation within +-89), not '" +
        o.orbit + "'");
  for (auto [flag, value, lo, hi] :
       {std::tuple{"--fov", o.fov, 0.1, 179.0}, std::tuple{"--fit", o.fit, 0.01, 100.0},
        std::tuple{"--distance", o.distance, 1e-6, 1e18}})
    if (vm.count(flag + 2) && !(value >= lo && value <= hi))
      return usage_error(std::string(flag) + " must be in [" + text_number(lo) + ", " +
                         text_number(hi) + "], not " + text_number(value));
  if (!o.light.empty() && o.light != "rect" && o.light != "linear")
    return usage_error("--light must be rect or linear, not '" + o.light + "'");
  if (o.light_from != "camera" && o.light_from != "fixed")
    return usage_error("--light-from must be camera or fixed, not '" + o.light_from + "'");
  // Every value is checked here, so that a bad one is a usage error (exit 2) before any work.
  const int max_side = RenderLimits::kMaxResolution;
  for (auto [flag, value, lo, hi] :
       {std::tuple{"--width", o.width, 1, max_side}, std::tuple{"--height", o.height, 1, max_side},
        std::tuple{"--threads", o.threads, 0, RenderParams::kMaxThreads},
        std::tuple{"--pixel-samples", o.pixel_samples, 1, RenderParams::kMaxPixelSamples},
        std::tuple{"--reflection-depth", o.reflection_depth, 0, RenderLimits::kMaxReflectionDepth}})
    if (vm.count(flag + 2) && (value < lo || value > hi))
      return usage_error(std::string(flag) + " must be in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], not " + std::to_string(value));
  if (vm.count("target-error") && vm.count("budget"))
    return usage_error("give --target-error or --budget, not both");
  for (auto [flag, value, lo, hi] :
       {std::tuple{"--target-error", o.target_error, QualityGoal::kMinError,
                   QualityGoal::kMaxError},
        std::tuple{"--budget", o.budget, QualityGoal::kMinBudget, QualityGoal::kMaxBudget}})
    if (vm.count(flag + 2) && !(value >= lo && value <= hi))
      return usage_error(std::string(flag) + " must be in [" + text_number(lo) + ", " +
                         text_number(hi) + "], not " + text_number(value));
  if (vm.count("seed") && !is_unsigned_integer(o.seed))
    return usage_error("--seed must be an integer in [0, 18446744073709551615], not '" + o.seed +
                       "'");
  return std::nullopt;
}

// How the options say to load the scene (every rank loads it the same way).
SceneLoadOptions scene_load_options(const RenderOptions& o, const po::variables_map& vm) {
  SceneLoadOptions load_options;
  load_options.default_light = o.light == "linear" ? DefaultLight::linear : DefaultLight::rect;
  load_options.light_from = o.light_from == "fixed" ? LightFrom::fixed : LightFrom::camera;
  load_options.up = *up_axis_named(o.up);  // checked by parse_render_options
  if (vm.count("smooth-angle")) load_options.smoothing.smooth_angle_degrees = float(o.smooth_angle);
  load_options.smoothing.flat = o.flat;
  FramingOptions& framing = load_options.framing;
  if (vm.count("orbit"))
    std::tie(framing.azimuth_degrees, framing.elevation_degrees) = *parse_orbit(o.orbit);
  if (vm.count("fov")) framing.vertical_fov_degrees = float(o.fov);
  if (vm.count("fit")) framing.margin = float(o.fit);
  if (vm.count("distance")) framing.distance = float(o.distance);
  if (vm.count("sky")) load_options.sky = *parse_sky(o.sky);
  if (vm.count("sky-map")) {
    load_options.sky_map = o.sky_map;
    if (!vm.count("sky")) load_options.sky = Vec3{1, 1, 1};
  }
  return load_options;
}

// The options of a batch's input: the same patterns, another input.
RenderOptions batch_options(const RenderOptions& o, const std::string& input) {
  RenderOptions oi = o;
  oi.input = input;
  oi.more_inputs.clear();
  return oi;
}

// The frames to render: --frames', or the one frame 0 (the scene's camera as it is).
std::vector<int> frames_of(const RenderOptions& o, const po::variables_map& vm) {
  return vm.count("frames") ? *parse_frames(o.frames) : std::vector<int>{0};
}
// The options of one frame of one input: each output's pattern expanded once (penumbra/
// output_pattern.h): {stem} is the input's, and with --frames the last run of # the frame's.
RenderOptions frame_options(const RenderOptions& o, const po::variables_map& vm, int frame) {
  RenderOptions of = o;
  std::optional<std::string> stem;
  const std::optional<int64_t> number =
      vm.count("frames") ? std::optional<int64_t>(frame) : std::nullopt;
  for (std::string* path : {&of.exr_path, &of.png_path, &of.stats_path}) {
    if (path->empty() || *path == "-") continue;
    if (!stem && pattern_has_stem(*path)) stem = output_stem(o.input);
    *path = expand_output_pattern(*path, stem, number);
  }
  return of;
}

// The scene as the options say to load it, with --turntable's camera path (every rank loads it
// the same way).
Scene load_render_scene(const RenderOptions& o, const po::variables_map& vm) {
  Scene scene = load_scene(o.input, scene_load_options(o, vm));
  if (vm.count("turntable"))
    scene.turntable = Turntable{o.turntable, scene.camera.up, scene.camera.look_at};
  return scene;
}

// A failure already said on stderr (rank 0's report of another rank's): the command just ends.
struct AlreadyReported : std::runtime_error {
  AlreadyReported() : std::runtime_error("already reported") {}
};

// Loads the scene on every rank of a distributed render and has the ranks agree on what they
// loaded (distributed/same_inputs.h): the first rank that failed, or read other contents, is
// named by rank 0, and every rank ends before rendering. Returns the scene when all agree.
Scene load_on_every_rank(const RenderOptions& o, const po::variables_map& vm, World& world) {
  std::optional<Scene> scene;
  std::string error;
  try {
    scene = load_render_scene(o, vm);
  } catch (const CancelledError&) {
    throw;
  } catch (const std::exception& e) {
    error = e.what();
  }
  const std::string problem =
      load_disagreement(world.gather_all(load_report(scene ? &*scene : nullptr, error)));
  if (problem.empty()) return std::move(*scene);
  if (world.rank() == 0) std::fprintf(stderr, "penumbra render: %s\n", problem.c_str());
  world.barrier();  // the message is out before any rank ends (mpirun then ends the job)
  throw AlreadyReported();
}

// A rank other than 0 of a distributed render: load, render the tiles it is given, send them;
// rank 0 writes. An error ends the whole job, naming the rank.
int render_as_rank(const RenderOptions& o, const po::variables_map& vm, RenderParams params,
                   World& world) {
  try {
    Scene scene = load_on_every_rank(o, vm, world);
    const Camera still = scene.camera;
    for (int frame : frames_of(o, vm)) {  // as rank 0 does, frame by frame
      scene.camera = still;
      scene.camera = scene.camera_at(frame);
      world.render(scene, params, nullptr);
    }
    return kOk;
  } catch (const AlreadyReported&) {
    return kFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra render: rank %d: %s\n", world.rank(), e.what());
    return world.abort(dynamic_cast<const CancelledError*>(&e) ? kCancelled : kFailure);
  }
}

// The render parameters the options give (values are checked when the render starts).
RenderParams render_params(const RenderOptions& o, const po::variables_map& vm) {
  RenderParams params;
  IntegratorSettings& set = params.settings;
  if (vm.count("integrator")) set.type = o.integrator, set.type_origin = "--integrator";
  if (vm.count("seed")) set.seed = std::stoull(o.seed);  // checked by parse_render_options
  if (vm.count("reflection-depth")) set.reflection_depth = o.reflection_depth;
  if (vm.count("target-error"))
    set.goal = QualityGoal{QualityGoal::Kind::target_error, o.target_error, "--target-error"};
  if (vm.count("budget")) set.goal = QualityGoal{QualityGoal::Kind::budget, o.budget, "--budget"};
  for (const auto& [key, option] : o.parameters)
    if (vm.count(option.flag)) set.set(key, option.text, "", "--" + option.flag);
  if (vm.count("width")) params.width = o.width;
  params.bvh_quality = *bvh_quality_named(o.bvh_quality);  // checked by parse_render_options
  if (vm.count("height")) params.height = o.height;
  params.threads = o.threads;
  params.pixel_samples = o.pixel_samples;
  params.terminator_offset = o.terminator == "on";
  params.cancel = &cancel_flag();
  return params;
}

// Every output, checked before any work: a path that cannot be written fails now, not after the
// render, and no output may replace an input. `owner`: the batch input they belong to.
void add_outputs(const RenderOptions& o, OutputSet& outputs, const std::string& owner = "") {
  outputs.add_input(o.input);
  if (!o.exr_path.empty()) outputs.add(o.exr_path, OutputSet::no_stdout, owner);
  if (!o.png_path.empty()) outputs.add(o.png_path, OutputSet::allow_stdout, owner);
  if (!o.stats_path.empty()) outputs.add(o.stats_path, OutputSet::allow_stdout, owner);
}

// Every output of the run, of every input and every frame, checked against each other and
// against every input of the run before any work: a batch whose outputs would replace one
// another, or an input of another item, fails whole, now.
void check_run_outputs(const RenderOptions& o, const po::variables_map& vm,
                       const std::vector<std::string>& items,
                       const std::vector<std::string>& run_inputs) {
  OutputSet plan;
  for (const std::string& input : run_inputs) plan.add_input(input);
  std::vector<int> frames = frames_of(o, vm);
  // A sequence of a million frames would hold millions of paths here: beyond the first
  // kPlannedFrames, each frame's outputs are checked when it starts (its own set).
  constexpr size_t kPlannedFrames = 10000;
  if (frames.size() > kPlannedFrames) frames.resize(kPlannedFrames);
  for (const std::string& item : items) {
    const RenderOptions oi = batch_options(o, item);
    for (int frame : frames)
      add_outputs(frame_options(oi, vm, frame), plan, items.size() > 1 ? item : "");
  }
}

// Encodes the EXR and the PNG and writes them to their temporaries, at the same time (each is
// compressed on its own: the PNG by zlib on one thread, the EXR by OpenEXR's pool); returns
// what each part took.
OutputTimes write_images(const RenderOptions& o, const Image& image, const std::string& integrator,
                         const std::optional<color::OutputTransform>& display, OutputSet& outputs) {
  OutputTimes times;
  auto write_exr = [&] {
    if (o.exr_path.empty()) return;  // -o OUT.png: the display image alone
    const Stopwatch clock;
    color::ExrMetadata meta;
    meta.strings["software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
    meta.strings["penumbra:integrator"] = integrator;
    meta.strings["penumbra:colorspace"] = "Linear Rec.709 (sRGB)";
    meta.compression = *color::exr_compression_named(o.exr_compression);
    outputs.write(
        o.exr_path,
        color::encode_exr(image, o.half ? color::ExrPixelType::half : color::ExrPixelType::float32,
                          meta));
    times.exr = clock.seconds();
  };
  auto write_png = [&] {
    if (!display) return;
    Stopwatch clock;
    const color::DisplayFormat format = display_image_format(o);
    const bool keep_alpha = o.alpha == "keep";
    // An HDR holds the light as rendered; the others the view's display-encoded pixels.
    const color::DisplayPixels pixels = color::is_scene_linear(format)
                                            ? color::display_pixels_of(image, keep_alpha)
                                            : display->to_display(image, keep_alpha);
    times.transform = clock.seconds();
    clock.restart();
    color::DisplayImageOptions options;
    options.srgb = display->display() == "sRGB" && !color::is_scene_linear(format);
    options.bit_depth = o.bit_depth;
    options.dither = o.dither == "on";
    options.text["Software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
    if (!color::is_scene_linear(format)) {
      options.text["penumbra:display"] = display->display();
      options.text["penumbra:view"] = display->view();
      options.text["penumbra:transform"] = display->description();
    }
    outputs.write(o.png_path, color::encode_display_image(format, pixels, options));
    times.png = clock.seconds();
  };
  const Stopwatch wall;
  tbb::parallel_invoke(write_exr, write_png);
  times.wall = wall.seconds();
  return times;
}

// Renders one input (every frame of it) and writes its outputs; throws on failure. `world`:
// the ranks sharing its tiles, or none (a batch's input, rendered here alone).
void render_input(const RenderOptions& o, const po::variables_map& vm, RenderParams params,
                  World* world, const std::vector<std::string>& run_inputs) {
  // The display transform first (the outputs were checked by check_run_outputs): a bad config,
  // display or view fails before any work.
  std::optional<color::OutputTransform> display;
  color::OutputTransformParams display_params;
  if (!o.png_path.empty()) {
    display_params.config = o.config;
    display_params.display = o.display;
    display_params.view = o.view;
    display_params.looks = o.looks;
    display_params.exposure = o.exposure;
    display.emplace(display_params);
  }

  Stopwatch load;
  Scene scene = world ? load_on_every_rank(o, vm, *world) : load_render_scene(o, vm);
  // The scene's own exposure (the bare-mesh rig's), unless --exposure says otherwise: the
  // display is built again, which costs milliseconds.
  if (display && !vm.count("exposure") && scene.exposure != 0) {
    color::OutputTransformParams exposed = display_params;
    exposed.exposure = scene.exposure;
    display.emplace(exposed);
  }
  const double load_seconds = load.seconds();

  // One frame, or each of --frames: its camera on the scene's path, its outputs a set of
  // their own (a failure leaves the frames before it complete).
  const Camera still = scene.camera;
  for (int frame : frames_of(o, vm)) {
    const RenderOptions of = frame_options(o, vm, frame);
    scene.camera = still;
    scene.camera = scene.camera_at(frame);
    OutputSet outputs;
    for (const std::string& file : run_inputs) outputs.add_input(file);
    for (const std::string& file : scene.files) outputs.add_input(file);
    add_outputs(of, outputs);

    ProgressBar bar(vm.count("frames") ? "frame " + std::to_string(frame) : "rendering",
                    progress_style(o.quiet));
    params.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
    // The pilot's trials, once (every rank runs the same pilot).
    if (!o.quiet && (!world || world->rank() == 0))
      params.status = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    std::vector<RankStats> ranks;
    RenderResult result = world ? world->render(scene, params, &ranks) : render(scene, params);
    bar.finish();
    std::vector<std::string>& warnings = result.stats.warnings;
    warnings.insert(warnings.begin(), scene.warnings.begin(), scene.warnings.end());
    const std::vector<std::string> unused = options_without_effect(o, vm, scene);
    warnings.insert(warnings.begin(), unused.begin(), unused.end());
    // render() checked its own tiles; the image gathered from the other ranks is checked too.
    if (world)
      require_finite_image(result.image,
                           scene.files.empty() ? std::string("the scene") : scene.files.front());
    // Half floats end at 65504: larger values are clamped, and said, rather than made infinite.
    if (o.half)
      if (const size_t clamped = color::clamp_for_half(result.image))
        warnings.push_back(std::to_string(clamped) +
                           " values beyond half's range clamped to +-65504 in the --half EXR "
                           "(drop --half to keep them)");
    for (const std::string& w : warnings)
      if (!o.quiet) std::fprintf(stderr, "penumbra render: warning: %s\n", w.c_str());
    // --strict: a warning fails the run, before any output is written.
    if (o.strict && !warnings.empty())
      throw Error("--strict: " + std::to_string(warnings.size()) +
                  " warning(s), the first: " + warnings.front());

    const OutputTimes output_times =
        write_images(of, result.image, result.stats.integrator, display, outputs);
    if (!of.stats_path.empty()) {
      RunReport run;
      run.scene = o.input;
      run.load_seconds = load_seconds;
      run.load_parts = scene.load_times;
      run.output_seconds = output_times.wall;
      run.display_transform_seconds = output_times.transform;
      run.exr_seconds = output_times.exr;
      run.display_image_seconds = output_times.png;
      run.ranks = ranks;
      outputs.write(of.stats_path, render_stats_json(result.stats, run));
    }
    outputs.commit();
    // "wrote" goes to stdout, unless stdout is one of the outputs; --quiet drops it.
    FILE* report = outputs.writes_stdout() ? stderr : stdout;
    for (const std::string* path : {&of.exr_path, &of.png_path, &of.stats_path})
      if (!o.quiet && !path->empty() && *path != "-")
        std::fprintf(report, "wrote %s\n", path->c_str());
    if (!o.quiet) {
      const RenderStats& s = result.stats;
      std::fprintf(stderr, "%dx%d, %s, %.2f visibility tests/pixel, render %.2fs on %d threads\n",
                   s.width, s.height, s.integrator.c_str(),
                   double(s.visibility_tests) / (double(s.width) * s.height), s.render_seconds,
                   s.threads);
      if (const std::optional<QualityPilotStats>& p = s.pilot) {
        const double pixels = double(s.width) * s.height;
        if (p->goal == "budget") {
          std::string waves;
          for (const QualityPilotStats::Wave& w : p->waves)
            waves += (waves.empty() ? "" : ", ") + text_number(w.value);
          std::fprintf(stderr,
                       "budget %g tests/pixel: %s %g, in %zu wave%s at %s; the pilot %.2f "
                       "tests/pixel more (%zu tiles, %zu trials, %.2fs)\n",
                       p->goal_value, p->parameter.c_str(), p->value, p->waves.size(),
                       p->waves.size() == 1 ? "" : "s", waves.c_str(),
                       double(p->visibility_tests) / pixels, p->tiles, p->trials.size(),
                       p->seconds);
        } else
          std::fprintf(
              stderr,
              "target error %g: %s %g, pilot's estimate %s; the pilot %.2f "
              "tests/pixel (%zu tiles, %zu trials, %.2fs)\n",
              p->goal_value, p->parameter.c_str(), p->value,
              p->predicted < 0 ? "none (an untried value)" : text_number(p->predicted).c_str(),
              double(p->visibility_tests) / pixels, p->tiles, p->trials.size(), p->seconds);
      }
    }
  }
}

}  // namespace

int render_command(const std::vector<std::string>& args) {
  RenderOptions o;
  po::variables_map vm;
  if (auto exit = parse_render_options(args, o, vm)) return *exit;
  RenderParams params = render_params(o, vm);
  try {
    check_settings(params.settings);  // the values given as options; the scene's come later
  } catch (const InputError& e) {
    return usage_error("render", e.what());
  }
  std::optional<World> joined;
  try {
    joined.emplace();  // under mpirun: this process's rank
  } catch (const std::exception& e) {
    return command_failed("render", e);
  }
  World& world = *joined;
  std::vector<std::string> items{o.input};
  items.insert(items.end(), o.more_inputs.begin(), o.more_inputs.end());
  // Every file the run reads: its inputs, the OCIO config and the LUTs it names (a FIFO among
  // them is refused here: OCIO would block on it), the sky map. No output may replace one.
  std::vector<std::string> run_inputs = items;
  // Every output of every input and frame, before any work. Every rank checks, only rank 0
  // says what is wrong, and the ranks end together when any failed (a rank that went on alone
  // would wait for the others forever).
  int plan_failed = 0;
  try {
    if (!o.png_path.empty()) {
      for (const std::string& file : color::config_files(o.config)) run_inputs.push_back(file);
    } else if (!o.config.empty()) {
      run_inputs.push_back(o.config);  // not read without --png, but still not an output
    }
    if (vm.count("sky-map")) run_inputs.push_back(o.sky_map);
    check_run_outputs(o, vm, items, run_inputs);
  } catch (const std::exception& e) {
    plan_failed = world.rank() == 0 ? command_failed("render", e) : kFailure;
  }
  if (world.sum(plan_failed ? 1 : 0) > 0)
    return world.rank() == 0 && plan_failed ? plan_failed : kFailure;
  // A batch: the inputs are the work items (across ranks, every size-th one here), each
  // rendered by one process; a failing input is said by name and the others go on. A cancel
  // ends the batch: the inputs done are kept, "cancelled" is said once, and the exit is 130.
  if (!o.more_inputs.empty()) {
    int failed = 0;
    for (size_t i = size_t(world.rank()); i < items.size(); i += size_t(world.size())) {
      try {
        render_input(batch_options(o, items[i]), vm, params, nullptr, run_inputs);
      } catch (const std::exception& e) {
        if (cancel_requested() || dynamic_cast<const CancelledError*>(&e)) break;
        command_failed("render", e);
        ++failed;
      }
    }
    if (cancel_requested()) {
      std::fprintf(stderr, "\npenumbra render: cancelled; the inputs rendered before are kept\n");
      return world.abort(kCancelled);
    }
    // Only rank 0 says how it went, once all are done: mpirun ends the whole job as soon as one
    // process exits non-zero, which would cut the others' inputs short.
    const int failures = world.sum(failed);
    if (world.rank() != 0) return kOk;
    if (failures)
      std::fprintf(stderr, "penumbra render: %d of %zu inputs failed\n", failures, items.size());
    return failures ? kFailure : kOk;
  }
  if (world.rank() != 0) return render_as_rank(o, vm, params, world);
  try {
    render_input(o, vm, params, world.distributed() ? &world : nullptr, run_inputs);
    return kOk;
  } catch (const AlreadyReported&) {
    return kFailure;
  } catch (const std::exception& e) {
    // Distributed: the other ranks wait on this one; end the job (mpirun exits non-zero).
    return world.abort(command_failed("render", e));
  }
}

}  // namespace penumbra::app
