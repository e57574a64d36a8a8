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

#include "penumbra/image.h"

namespace penumbra::color {

/// What to transform from and to. Empty strings take the config's defaults.
struct OutputTransformParams {
  std::string config;              ///< path of a config.ocio; empty: $OCIO, else the bundled config
  std::string input_space;         ///< empty: the config's scene_linear role
  std::string display;             ///< empty: the config's default display
  std::string view;                ///< empty: the display's default view
  std::vector<std::string> looks;  ///< applied in order, in their process spaces
};

/// The config path OutputTransform would use for `explicit_config` (see above).
std::string resolve_config_path(const std::string& explicit_config);

/// The bundled config: $PENUMBRA_DATA_DIR/ocio/config.ocio, else the installed or source copy.
std::string bundled_config_path();

class OutputTransform {
 public:
  /// Throws InputError naming the config, and for an unknown display, view, colour space or
  /// look, the choices that exist.
  explicit OutputTransform(const OutputTransformParams& params);
  ~OutputTransform();
  OutputTransform(OutputTransform&&) noexcept;
  OutputTransform& operator=(OutputTransform&&) noexcept;

  const std::string& config_path() const;
  const std::string& input_space() const;
  const std::string& display() const;
  const std::string& view() const;

  /// Transforms `pixels` interleaved RGB triples in place.
  void apply_rgb(float* rgb, size_t pixels) const;
  /// The image's R, G, B through the transform, quantised to 8-bit RGBA. Alpha is the image's A
  /// channel when `keep_alpha` (and it has one), else opaque.
  std::vector<uint8_t> to_8bit(const Image& image, bool keep_alpha = false) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra::color
