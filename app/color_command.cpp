// penumbra color: an OpenColorIO transform applied to an image, like ocioconvert. EXR in, EXR
// out keeps every channel but R, G, B untouched; PNGs are 8-bit RGBA. The processor is built
// once and applied to all pixels in parallel.

#include <boost/program_options.hpp>

#include <cstdio>
#include <iostream>

#include "commands.h"
#include "options.h"
#include "penumbra/color/display_image.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/error.h"
#include "penumbra/output_set.h"
#include "penumbra/version.h"
#include "signals.h"

namespace penumbra::app {
namespace po = boost::program_options;
namespace {

void print_config(const color::ConfigSummary& c) {
  std::printf("config: %s\n\ndisplays (default %s):\n", c.path.c_str(), c.default_display.c_str());
  for (const auto& d : c.displays) {
    std::printf("  %s\n", d.name.c_str());
    for (const auto& v : d.views)
      std::printf("    %s%s\n", v.c_str(), v == d.default_view ? "  (default)" : "");
  }
  std::printf("\ncolour spaces:\n");
  for (const auto& s : c.color_spaces)
    std::printf("  %s%s%s%s\n", s.name.c_str(),
                s.family.empty() ? "" : ("  [" + s.family + "]").c_str(),
                s.encoding.empty() ? "" : ("  encoding " + s.encoding).c_str(),
                s.is_data ? "  (data)" : "");
  std::printf("\nroles:\n");
  for (const auto& [role, space] : c.roles) std::printf("  %s: %s\n", role.c_str(), space.c_str());
  std::printf("\nlooks:\n");
  if (c.looks.empty()) std::printf("  (none)\n");
  for (const auto& l : c.looks)
    std::printf("  %s  (process space %s)\n", l.name.c_str(), l.process_space.c_str());
}

// The input's colour space: --from, else what an EXR declares (penumbra:colorspace or
// chromaticities a config space has), else the file rules. `source` says which.
std::string input_space_of(const std::string& config, const std::string& from,
                           const std::string& in_path, const color::ExrFileInfo* exr,
                           std::string& source) {
  source = "--from";
  if (!from.empty()) return from;
  if (exr)
    if (std::string space = color::color_space_of_exr(config, *exr, &source); !space.empty())
      return space;
  if (exr) {
    source = "scene_linear, the default for EXR";
    return {};
  }
  source = "the file rules";
  return color::color_space_for_file(config, in_path);
}

// The EXR output's header: the input's attributes and windows, what was done, the space now.
color::ExrMetadata exr_output_metadata(const color::OutputTransform& transform, bool inverse,
                                       const std::string& in_path, const std::string& in_ext,
                                       const color::ExrFileInfo& exr_info) {
  color::ExrMetadata meta;
  meta.strings = exr_info.strings;
  meta.strings["software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
  meta.strings["penumbra:transform"] = transform.description();
  // Chromaticities only where they are true: a linear output space the config can measure.
  meta.rec709_chromaticities = false;
  const std::string target = inverse ? transform.input_space() : transform.output_space();
  if (!target.empty()) {
    meta.strings["penumbra:colorspace"] = target;
    meta.chromaticities = color::color_space_chromaticities(transform.config_path(), target);
  } else {
    meta.strings.erase("penumbra:colorspace");
  }
  // The input's windows stay: where its pixels sit and the frame they belong to.
  if (in_ext == "exr") {
    meta.data_x = exr_info.data_window.x0, meta.data_y = exr_info.data_window.y0;
    meta.display_window = exr_info.display_window;
    if (exr_info.parts > 1) meta.other_parts_from = in_path;  // kept as they are
  }
  return meta;
}

}  // namespace

namespace {

// What the command line asks for.
struct ColorOptions {
  std::string in_path, out_path, config, from, to, display, view;
  std::vector<std::string> looks;
  double exposure = 0;
  bool list = false, half = false, full_float = false, inverse = false, quiet = false;
  std::string alpha = "flatten", dither = "on";
  int bit_depth = 8;
};

void describe_color_options(po::options_description_easy_init& add, ColorOptions& o) {
  add("help,h", "show this help");
  add("config", po::value(&o.config), "OCIO config (default: $OCIO, else the bundled config)");
  add("from", po::value(&o.from),
      "input colour space (default: scene_linear for EXR; the file rules' choice, else the "
      "config's sRGB texture space, for PNG)");
  add("to", po::value(&o.to), "output colour space (instead of a display and view)");
  add("display", po::value(&o.display), "output display (default: the config's)");
  add("view", po::value(&o.view), "output view (default: the display's)");
  add("look", po::value(&o.looks)->composing(), "look to apply (repeatable, in order)");
  add("exposure", po::value(&o.exposure),
      "exposure in stops, in scene-linear before the view or --to space (default 0)");
  add("inverse", po::bool_switch(&o.inverse), "apply the inverse: from the target to --from");
  add("half", po::bool_switch(&o.half), "EXR output as half floats (default: as the input)");
  add("alpha", po::value(&o.alpha),
      "a PNG's alpha: flatten (default, as render --png: opaque, the background as rendered) or "
      "keep (the image's A channel: the background transparent)");
  add("float", po::bool_switch(&o.full_float), "EXR output as 32-bit floats");
  add("bit-depth", po::value(&o.bit_depth),
      "bits a channel of a PNG or TIFF output: 8 (default) or 16; a JPEG holds 8");
  add("dither", po::value(&o.dither),
      "8-bit outputs: on (default: a fine deterministic noise of a step, so gradients show no "
      "contours) or off");
  add("list", po::bool_switch(&o.list),
      "list the config's displays, views, colour spaces, roles and looks");
  add("quiet,q", po::bool_switch(&o.quiet), "no summary line");
}

// Every value checked before any file is read; the exit code when one is wrong.
std::optional<int> check_color_options(const ColorOptions& o, const po::variables_map& vm) {
  auto usage = [](const std::string& what) { return usage_error("color", what); };
  if (o.in_path.empty() || o.out_path.empty()) return usage("need an input and an output image");
  const std::string in_ext = file_extension(o.in_path), out_ext = file_extension(o.out_path);
  if (in_ext != "exr" && in_ext != "png")
    return usage(o.in_path + ": the input must be .exr or .png");
  const std::optional<color::DisplayFormat> out_format = color::display_format_of(o.out_path);
  if (out_ext != "exr" && !out_format)
    return usage(o.out_path + ": the output must be .exr or " + color::display_format_list());
  if (o.dither != "on" && o.dither != "off")
    return usage("--dither must be on or off, not '" + o.dither + "'");
  if (vm.count("bit-depth") && !out_format)
    return usage("--bit-depth is for PNG and TIFF outputs (an EXR has --half and --float)");
  if (vm.count("bit-depth") && !color::holds_bit_depth(*out_format, o.bit_depth))
    return usage("--bit-depth " + std::to_string(o.bit_depth) + ": a " +
                 color::display_format_name(*out_format) + " output holds " +
                 color::bit_depths_text(*out_format));
  if (!o.to.empty() && (!o.display.empty() || !o.view.empty()))
    return usage("--to and --display/--view are alternatives: give one");
  if (o.half && o.full_float) return usage("--half and --float are alternatives");
  if (o.alpha != "flatten" && o.alpha != "keep")
    return usage("--alpha must be flatten or keep, not '" + o.alpha + "'");
  if (!color::is_valid_exposure(o.exposure))
    return usage("--exposure must be a finite number of stops within +-64");
  return std::nullopt;
}

// The transformed image as the output's bytes: an EXR (half as asked, or as the input was) or
// a display image of the pixels as they are (already encoded for the target).
std::string encode_output(const ColorOptions& o, Image& image,
                          const color::OutputTransform& transform,
                          const color::ExrFileInfo& exr_info) {
  const std::string in_ext = file_extension(o.in_path);
  if (file_extension(o.out_path) == "exr") {
    const color::ExrMetadata meta =
        exr_output_metadata(transform, o.inverse, o.in_path, in_ext, exr_info);
    const bool as_half = o.half || (!o.full_float && in_ext == "exr" &&
                                    exr_info.pixel_type == color::ExrPixelType::half);
    if (as_half)
      if (const size_t clamped = color::clamp_for_half(image); clamped && !o.quiet)
        std::fprintf(stderr,
                     "penumbra color: warning: %zu values beyond half's range clamped to "
                     "+-65504 (--float keeps them)\n",
                     clamped);
    return color::encode_exr(
        image, as_half ? color::ExrPixelType::half : color::ExrPixelType::float32, meta);
  }
  color::DisplayImageOptions options;
  options.text["Software"] = std::string("penumbra ") + PENUMBRA_VERSION_STRING;
  options.text["penumbra:transform"] = transform.description();
  options.srgb = transform.output_space().empty() && transform.display() == "sRGB" && !o.inverse;
  options.bit_depth = o.bit_depth;
  options.dither = o.dither == "on";
  // The input's alpha with --alpha keep (an RGB input stays RGB), else opaque.
  const color::DisplayPixels pixels = color::display_pixels_of(image, o.alpha == "keep");
  return color::encode_display_image(*color::display_format_of(o.out_path), pixels, options);
}

}  // namespace

int color_command(const std::vector<std::string>& args) {
  ColorOptions o;
  po::options_description opts(
      "usage: penumbra color IN OUT [--from CS] (--to CS | --display D --view V) [--look L]...\n"
      "       penumbra color --list [--config C]\n\n"
      "Applies an OpenColorIO transform to an OpenEXR (half or float) or PNG image; OUT is an\n"
      "EXR, or a display image by its extension: " +
      color::display_format_names() + "\n(" + color::display_format_list() +
      ").\n"
      "An EXR output keeps every channel other than R, G, B unchanged; the others hold R, G, B\n"
      "(and A) as transformed.\n"
      "The config is --config, else $OCIO, else Penumbra's bundled config.\n\noptions");
  auto add = opts.add_options();
  describe_color_options(add, o);
  po::variables_map vm;
  if (auto exit =
          parse_command_line("color", args, opts, {{"in", &o.in_path}, {"out", &o.out_path}}, vm))
    return *exit;
  try {
    if (o.list) {
      print_config(color::describe_config(o.config));
      return kOk;
    }
    if (auto exit = check_color_options(o, vm)) return *exit;
    const std::string in_ext = file_extension(o.in_path);
    OutputSet outputs;  // checked first; the output may not replace the input or the config
    outputs.add_input(o.in_path);
    outputs.add(o.out_path);
    // The processor next: a bad name fails before any pixel is read.
    color::ExrFileInfo exr_info;
    if (in_ext == "exr") exr_info = color::read_exr_info(o.in_path);
    std::string space_source;
    color::OutputTransformParams params;
    params.config = o.config;
    params.input_space = input_space_of(o.config, o.from, o.in_path,
                                        in_ext == "exr" ? &exr_info : nullptr, space_source);
    params.output_space = o.to;
    params.display = o.display;
    params.view = o.view;
    params.looks = o.looks;
    params.inverse = o.inverse;
    params.exposure = o.exposure;
    const color::OutputTransform transform(params);
    for (const std::string& file : transform.files()) outputs.add_input(file);  // config, LUTs

    Image image =
        in_ext == "exr" ? color::read_exr(o.in_path, &exr_info) : color::read_png(o.in_path);
    for (const char* c : {"R", "G", "B"})
      if (!image.find(c))
        throw InputError(o.in_path, "", std::string("has no ") + c + " channel to transform");
    transform.apply(image);
    outputs.write(o.out_path, encode_output(o, image, transform, exr_info));
    outputs.commit();
    if (!o.quiet) {
      std::fprintf(stderr, "%s: %dx%d, %s -> %s (input space from %s)\n", o.out_path.c_str(),
                   image.width, image.height, o.in_path.c_str(), transform.description().c_str(),
                   space_source.c_str());
      if (exr_info.parts > 1)
        std::fprintf(stderr, "penumbra color: %s has %d parts: the first transformed, %s\n",
                     o.in_path.c_str(), exr_info.parts,
                     file_extension(o.out_path) == "exr" ? "the others copied unchanged"
                                                         : "the others not in the output");
    }
    return kOk;
  } catch (const std::exception& e) {
    return command_failed("color", e);
  }
}

}  // namespace penumbra::app
