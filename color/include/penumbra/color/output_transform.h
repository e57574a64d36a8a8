#pragma once
// The output transform: scene-linear pixels to a display through an OpenColorIO config, the way
// every OCIO application does it. The config is `config` if given, else $OCIO, else Penumbra's
// bundled config (data/ocio/config.ocio). The processor is built once, in the constructor;
// apply() is thread-safe and runs in parallel.
//
//   penumbra::color::OutputTransform display({});          // bundled config, sRGB / Standard
//   std::vector<uint8_t> rgba8 = display.to_8bit(render_result.image);

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "penumbra/color/display_image.h"
#include "penumbra/color/image_io.h"
#include "penumbra/image.h"

namespace penumbra::color {

/// What to transform from and to. Empty strings take the config's defaults. The target is a
/// display and view, or, when `output_space` is set, a colour space.
struct OutputTransformParams {
  std::string config;              ///< path of a config.ocio; empty: $OCIO, else the bundled config
  std::string input_space;         ///< empty: the config's scene_linear role
  std::string display;             ///< empty: the config's default display
  std::string view;                ///< empty: the display's default view
  std::vector<std::string> looks;  ///< applied in order, in their process spaces
  std::string output_space;        ///< non-empty: to this colour space instead of a display
  bool inverse = false;            ///< the inverse: from the target back to input_space
  /// Exposure in stops, applied in scene-linear (the config's scene_linear role) before the
  /// view or the target space: +1 doubles the light. 0 adds nothing to the transform.
  double exposure = 0;
};

/// Whether OutputTransform takes `stops` as an exposure: finite, within +-64.
bool is_valid_exposure(double stops);

/// The config path OutputTransform would use for `explicit_config` (see above).
std::string resolve_config_path(const std::string& explicit_config);

/// The files a run with this config reads: the config itself (unless built in, ocio://) and
/// every file its transforms name (LUTs on its search path), resolved. They are inputs: no
/// output may replace them. Throws InputError naming the config, or a file that is not a
/// regular file (a FIFO would block OCIO).
std::vector<std::string> config_files(const std::string& config);

/// A config's contents, for listings (`penumbra color --list`).
struct ConfigSummary {
  struct Display {
    std::string name;
    std::vector<std::string> views;
    std::string default_view;
  };
  struct ColorSpace {
    std::string name;
    std::string family;
    std::string encoding;
    bool is_data = false;
  };
  struct Look {
    std::string name;
    std::string process_space;
  };
  std::string path;
  std::string default_display;
  std::vector<Display> displays;
  std::vector<ColorSpace> color_spaces;
  std::vector<std::pair<std::string, std::string>> roles;  ///< role, colour space
  std::vector<Look> looks;
};

/// Reads the config resolve_config_path(config) names. Throws InputError naming it.
ConfigSummary describe_config(const std::string& config);

/// The colour space an image file is in, by the config's file rules; where the config has no
/// rule but the default one, its sRGB texture space for 8-bit formats (PNG), else scene_linear.
std::string color_space_for_file(const std::string& config, const std::string& image_path);

/// The CIE xy chromaticities of a linear colour space's primaries and white (red x, y, green x,
/// y, blue x, y, white x, y), measured through the config's cie_xyz_d65_interchange role, or for
/// the ACES spaces (AP0, AP1 primaries) through its aces_interchange role so that their white is
/// ACES's own (0.32168, 0.33767); empty when the config has no such role or the space is not
/// linear (nothing honest to write).
std::vector<float> color_space_chromaticities(const std::string& config, const std::string& space);

/// The colour space an EXR declares, as a name of the config: its penumbra:colorspace attribute
/// when the config has that space, else the linear space whose chromaticities match the file's;
/// empty when it declares none the config knows (the caller then takes scene_linear). `why`
/// (optional) receives which of the two said so.
std::string color_space_of_exr(const std::string& config, const ExrFileInfo& info,
                               std::string* why = nullptr);

/// The bundled config: $PENUMBRA_DATA_DIR/ocio/config.ocio, else the installed or source copy.
std::string bundled_config_path();

/// One OCIO processor, built once: scene-linear (or any colour space) to a display and view, or
/// to a colour space, optionally with looks, or the inverse.
class OutputTransform {
 public:
  /// Throws InputError naming the config, and for an unknown display, view, colour space or
  /// look, the choices that exist.
  explicit OutputTransform(const OutputTransformParams& params);
  ~OutputTransform();
  OutputTransform(OutputTransform&&) noexcept;
  OutputTransform& operator=(OutputTransform&&) noexcept;

  const std::string& config_path() const;
  /// The files the transform's config reads (config_files()).
  const std::vector<std::string>& files() const;
  const std::string& input_space() const;
  const std::string& display() const;
  const std::string& view() const;
  /// The target colour space when transforming to one, else empty.
  const std::string& output_space() const;
  /// What the transform does, e.g. "scene_linear -> sRGB / Standard (looks: X)".
  std::string description() const;

  /// Transforms `pixels` interleaved RGB triples in place.
  void apply_rgb(float* rgb, size_t pixels) const;
  /// Transforms the image's R, G, B channels in place; other channels are left alone. Throws
  /// Error when one of R, G, B is missing.
  void apply(Image& image) const;
  /// The image's R, G, B through the transform, quantised to 8-bit RGBA. Alpha is the image's A
  /// channel when `keep_alpha` (and it has one), else opaque.
  std::vector<uint8_t> to_8bit(const Image& image, bool keep_alpha = false) const;
  /// The image's R, G, B through the transform as floats, with its A when `keep_alpha` (and it
  /// has one), for encode_display_image (display_image.h).
  DisplayPixels to_display(const Image& image, bool keep_alpha = false) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra::color
