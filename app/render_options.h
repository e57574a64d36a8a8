#pragma once
// penumbra render's command line: what it asks for (RenderOptions), parsed and checked, and the
// small parsers and checks the command uses again once the scene is loaded.

#include <boost/program_options.hpp>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "penumbra/color/display_image.h"
#include "penumbra/penumbra.h"

namespace penumbra::app {

namespace po = boost::program_options;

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
  std::vector<std::string> looks;
  double exposure = 0;
  double target_error = 0, budget = 0;
  bool strict = false;
  std::string seed;
  bool half = false, quiet = false, flat = false;
  std::string alpha = "flatten";  // the PNG's alpha: flatten or keep
  double smooth_angle = -1;       // given: in [0, 180]
  // A bare mesh's specular lobe (given: each in [0, 1]).
  double roughness = 0.5, metallic = 0, specular = 0;
  // Integrator parameters by key: the flag that sets one, and its text when given.
  struct ParameterOption {
    std::string flag, text;
  };
  std::map<std::string, ParameterOption> parameters;
  /// The render settings (penumbra/render_settings.h) by key, likewise.
  std::map<std::string, ParameterOption> settings;
};

/// The render settings given on the command line, set in `params` (checked already).
void apply_render_settings(const RenderOptions& o, const po::variables_map& vm,
                           RenderParams& params);

/// Parses and checks the command line; returns the exit code when the command should stop now
/// (--help, or a usage error already said).
std::optional<int> parse_render_options(const std::vector<std::string>& args, RenderOptions& o,
                                        po::variables_map& vm);

/// The format of the display image (--png, or -o OUT.png): by its extension, checked when the
/// options were read; a PNG on standard output.
color::DisplayFormat display_image_format(const RenderOptions& o);

/// Options given that do nothing for this input and these outputs, one sentence each.
std::vector<std::string> options_without_effect(const RenderOptions& o, const po::variables_map& vm,
                                                const Scene& scene);

/// "A:B" or "A:B:STEP": the frames A, A + STEP, ... up to B (at most a million).
std::optional<std::vector<int>> parse_frames(const std::string& text);
/// "AZIMUTH,ELEVATION" in degrees, each in range.
std::optional<std::pair<float, float>> parse_orbit(const std::string& text);
/// "L" or "R,G,B": finite, non-negative.
std::optional<Vec3> parse_sky(const std::string& text);
/// A number as --help and messages show it.
std::string text_number(double v);

}  // namespace penumbra::app
