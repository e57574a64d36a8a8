// penumbra render's command line (render_options.h): its options in groups, as --help lists
// them, and every value checked before any work.

#include "render_options.h"

#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "options.h"
#include "penumbra/color/display_image.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/output_pattern.h"
#include "penumbra/penumbra.h"
#include "penumbra/render_settings.h"

namespace penumbra::app {
namespace {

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

// Digits only, and at most 2^64 - 1 (std::stoull alone takes "-1" and wraps it).
bool is_unsigned_integer(const std::string& text) {
  if (text.empty() || text.size() > 20 || text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  return text.size() < 20 || text <= "18446744073709551615";
}

// Whether integrator parameter `key` changes only how the sky is estimated (for any integrator
// that has it).
bool needs_sky(const std::string& key) {
  for (const std::string& name : integrator_names())
    for (const ParameterInfo& p : integrator_parameters(name))
      if (p.key == key && p.needs_sky) return true;
  return false;
}

// Each integrator's quality parameter, integrators that share one together: "adaptive:
// split_tolerance; brute, ratio: light_samples".
std::string quality_parameters() {
  std::vector<std::pair<std::string, std::vector<std::string>>> by_parameter;
  for (const std::string& name : integrator_names()) {
    const std::string parameter = integrator_quality_parameter(name);
    if (parameter.empty()) continue;
    auto it = std::find_if(by_parameter.begin(), by_parameter.end(),
                           [&](const auto& e) { return e.first == parameter; });
    if (it == by_parameter.end()) it = by_parameter.insert(by_parameter.end(), {parameter, {}});
    it->second.push_back(name);
  }
  std::string text;
  for (const auto& [parameter, names] : by_parameter)
    text += (text.empty() ? "" : "; ") + join(names) + ": " + parameter;
  return text;
}

// A parameter's or render setting's --help line: its help, range and default.
std::string option_help(const ParameterInfo& info, const std::string& prefix = "") {
  std::string help = prefix + info.help;
  if (info.kind == ParameterKind::choice) help += " (" + join(info.choices, ", ") + ")";
  if (info.kind == ParameterKind::boolean) help += " (on, off)";
  if (info.kind == ParameterKind::integer)
    help +=
        " (" + std::to_string(int64_t(info.min)) + " to " + std::to_string(int64_t(info.max)) + ")";
  if (info.kind == ParameterKind::real)
    help += " (" + text_number(info.min) + " to " + text_number(info.max) + ")";
  return help + " (default " + info.default_text + ")";
}

// Render setting `key` (penumbra/render_settings.h) as an option.
void add_render_setting(po::options_description_easy_init& add, RenderOptions& o,
                        const std::string& key) {
  const ParameterInfo& info = *find_render_setting(key);
  RenderOptions::ParameterOption& option = o.settings[key];
  option.flag = info.flag();
  add(option.flag.c_str(), po::value(&option.text), option_help(info).c_str());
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
    const std::string help = option_help(info, join(users) + ": ");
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

}  // namespace

// The format of the display image (--png, or -o OUT.png): by its extension, checked when the
// options were read; a PNG on standard output.
color::DisplayFormat display_image_format(const RenderOptions& o) {
  return *color::display_format_of(o.png_path == "-" ? "out.png" : o.png_path);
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
  for (const char* key : {"roughness", "metallic", "specular"})
    if (vm.count(key) && file_extension(o.input) == "json")
      out.push_back(std::string("--") + key +
                    " has no effect on a JSON scene (it sets a bare mesh's material; a scene's "
                    "materials say their own)");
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
      if (needs_sky(key) && vm.count(option.flag))
        out.push_back("--" + option.flag + " has no effect: the scene has no sky (--sky)");
  return out;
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

namespace {

// The outputs: the EXR, the display image, the statistics.
void add_output_options(po::options_description_easy_init& add, RenderOptions& o) {
  const std::string through_view = color::display_format_list(false),
                    linear = color::display_format_list(true);
  add("output,o", po::value(&o.exr_path),
      ("the output: a linear OpenEXR (.exr: R G B A + AOVs), or a display image alone (" +
       through_view + " through the view; " + linear + " scene-linear)")
          .c_str());
  add("png", po::value(&o.png_path),
      ("a display image beside the EXR: " + through_view + " (through the view) or " + linear +
       " (scene-linear), by its extension; - is a PNG on standard output")
          .c_str());
  add("display-image", po::value(&o.png_path), "the same as --png (its name says more)");
  add("bit-depth", po::value(&o.bit_depth),
      "bits a channel of a PNG or TIFF display image: 8 (default) or 16; a JPEG holds 8");
  add("dither", po::value(&o.dither),
      "8-bit display images: on (default: a fine deterministic noise of a step, so gradients "
      "show no contours) or off");
  add("stats", po::value(&o.stats_path), "write render statistics as JSON");
}

// The image: its size, its pixel samples, the shadow rays' start.
void add_image_options(po::options_description_easy_init& add, RenderOptions& o) {
  for (const char* key : {"width", "height", "pixel_samples", "terminator_offset"})
    add_render_setting(add, o, key);
}

// The integrator, its quality goal and parameters, and the render's own settings.
void add_quality_options(po::options_description_easy_init& add, RenderOptions& o) {
  add("integrator", po::value(&o.integrator),
      ("integrator: " + join(integrator_names()) + " (default: the scene's, else " +
       kDefaultIntegrator + ")")
          .c_str());
  add("target-error", po::value(&o.target_error),
      ("quality as the one knob: the penumbra's relative RMSE to reach (0.01 = 1%); a pilot "
       "of the image's tiles sets the integrator's quality parameter (" +
       quality_parameters() + ")")
          .c_str());
  add("budget", po::value(&o.budget),
      "quality by cost: the render's mean visibility tests per pixel (the pilot's, reported "
      "apart, come on top); a pilot sets the quality parameter as --target-error does, and the "
      "render keeps to the budget in waves of tiles");
  add_integrator_options(add, o);
  for (const char* key : {"reflection_depth", "threads", "tile_size"})
    add_render_setting(add, o, key);
  add("seed", po::value(&o.seed), "sampler seed (default: the scene's, else 0)");
}

// A bare mesh's rig and any scene's camera, sky and frames.
void add_scene_options(po::options_description_easy_init& add, RenderOptions& o) {
  add("light", po::value(&o.light), "default light of a bare mesh: rect (default) or linear");
  add("light-from", po::value(&o.light_from),
      "where a bare mesh's light stands: camera (default: it turns with --orbit's azimuth, "
      "above and to the camera's right, so the side the camera sees is lit) or fixed (to the "
      "mesh, as --orbit -30 puts it)");
  add("up", po::value(&o.up),
      "a bare mesh's up axis: x, y (default), z (Blender's: -y faces the viewer), -x, -y, -z "
      "(either case)");
  add("roughness", po::value(&o.roughness),
      "a bare mesh's material: GGX roughness of its specular lobe, 0 to 1 (default 0.5; "
      "below 0.05 rendered as 0.05); with --specular or --metallic");
  add("metallic", po::value(&o.metallic),
      "a bare mesh's material: 0 (default: a dielectric) to 1 (a metal: its colour is the "
      "reflection's)");
  add("specular", po::value(&o.specular),
      "a bare mesh's material: a dielectric's reflectance head-on, 0 (default: Lambertian "
      "only) to 1; 0.04 is glass or plastic");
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
}

// The display image's colour, the EXR's encoding, the BVH and how the run reports.
void add_colour_options(po::options_description_easy_init& add, RenderOptions& o) {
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
  add_render_setting(add, o, "bvh_quality");
  add("strict", po::bool_switch(&o.strict), "treat warnings as errors (no output is written)");
  add("quiet,q", po::bool_switch(&o.quiet), "no progress output, no \"wrote\" lines");
}

// What is wrong with a render setting's text, in the words of the other checks ("--width must
// be in [1, 16384], not 0"), or none.
std::optional<std::string> setting_error(const ParameterInfo& info,
                                         const RenderOptions::ParameterOption& option) {
  const std::string flag = "--" + option.flag, &text = option.text;
  switch (info.kind) {
    case ParameterKind::integer: {
      const std::string range =
          "[" + std::to_string(int64_t(info.min)) + ", " + std::to_string(int64_t(info.max)) + "]";
      const size_t digits = text.find_first_not_of("+-") == 1 ? 1 : 0;
      if (text.empty() || text.size() > 12 || digits == text.size() ||
          text.find_first_not_of("0123456789", digits) != std::string::npos)
        return flag + " must be an integer in " + range + ", not '" + text + "'";
      const int64_t v = std::stoll(text);
      if (v < info.min || v > info.max)
        return flag + " must be in " + range + ", not " + std::to_string(v);
      return std::nullopt;
    }
    case ParameterKind::boolean:
      if (text == "on" || text == "off" || text == "true" || text == "false") return std::nullopt;
      return flag + " must be on or off, not '" + text + "'";
    case ParameterKind::choice:
      for (const std::string& c : info.choices)
        if (c == text) return std::nullopt;
      return flag + " must be " + join(info.choices) + ", not '" + text + "'";
    case ParameterKind::real:
      break;
  }
  RenderParams scratch;
  try {
    set_render_setting(scratch, info.key, text, flag);
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

// The outputs and the formats the options name.
std::optional<int> check_output_options(RenderOptions& o, const po::variables_map& vm) {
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
  return std::nullopt;
}

// The choices given as words, and the scene and camera values.
std::optional<int> check_choice_options(const RenderOptions& o, const po::variables_map& vm) {
  auto usage_error = [](const std::string& what) { return app::usage_error("render", what); };
  if (!up_axis_named(o.up))
    return usage_error("--up must be x, y, z, -x, -y or -z, not '" + o.up + "'");
  if (o.alpha != "flatten" && o.alpha != "keep")
    return usage_error("--alpha must be flatten or keep, not '" + o.alpha + "'");
  for (auto [key, value] :
       {std::pair{"roughness", o.roughness}, {"metallic", o.metallic}, {"specular", o.specular}})
    if (vm.count(key) && !(value >= 0 && value <= 1))
      return usage_error(std::string("--") + key + " must be in [0, 1]");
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
  return std::nullopt;
}

// The numbers, each in its range.
std::optional<int> check_number_options(const RenderOptions& o, const po::variables_map& vm) {
  auto usage_error = [](const std::string& what) { return app::usage_error("render", what); };
  // Every value is checked here, so that a bad one is a usage error (exit 2) before any work.
  for (const auto& [key, option] : o.settings)
    if (vm.count(option.flag))
      if (const std::optional<std::string> error = setting_error(*find_render_setting(key), option))
        return usage_error(*error);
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

}  // namespace

void apply_render_settings(const RenderOptions& o, const po::variables_map& vm,
                           RenderParams& params) {
  for (const auto& [key, option] : o.settings)
    if (vm.count(option.flag)) set_render_setting(params, key, option.text, "--" + option.flag);
}

std::optional<int> parse_render_options(const std::vector<std::string>& args, RenderOptions& o,
                                        po::variables_map& vm) {
  po::options_description opts(
      "usage: penumbra render SCENE_OR_MESH... -o OUT.exr [options]\n\n"
      "Renders a JSON scene or a bare mesh (OBJ, PLY, OFF, STL, OM, glTF: auto-framed camera or\n"
      "the glTF's, ground plane, default light) to a linear scene-referred OpenEXR and, with\n"
      "--png, a display image (" +
      color::display_format_names() +
      "); or, with -o OUT.png, to the\n"
      "display image alone.\n\noptions");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add_output_options(add, o);
  add_image_options(add, o);
  add_quality_options(add, o);
  add_scene_options(add, o);
  add_colour_options(add, o);
  if (auto exit =
          parse_command_line("render", args, opts, {{"input", &o.input}}, vm, &o.more_inputs))
    return exit;
  if (auto exit = check_output_options(o, vm)) return exit;
  if (auto exit = check_choice_options(o, vm)) return exit;
  return check_number_options(o, vm);
}

}  // namespace penumbra::app
