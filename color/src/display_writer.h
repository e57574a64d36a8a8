#pragma once
// The display image formats as a registry of writers: a format is one file of formats/ that
// defines its writer (name, extensions, bit depths, whether it holds scene-linear light, and
// how it encodes pixels), and one line in display_writers.cpp. Everything that names formats
// (display_format_of, --png, -o OUT.ext, color's outputs, the help texts, Python's write_image)
// asks the registry (docs/DESIGN.md §6.5).

#include <cstdint>
#include <string>
#include <vector>

#include "penumbra/color/display_image.h"

namespace penumbra::color {

struct DisplayImageWriter {
  const char* name;                     ///< "PNG"
  std::vector<std::string> extensions;  ///< lower case; the first is the one OpenImageIO is told
  std::vector<int> bit_depths;          ///< 8, 16 or both; empty: floats (RGBE)
  bool scene_linear = false;            ///< holds the light as rendered, not display-encoded
  /// The pixels as a file's bytes (the bit depth was checked against bit_depths). Throws Error.
  std::string (*encode)(const DisplayPixels& pixels, const DisplayImageOptions& options);
};

/// Every writer, in the order display_format_list names them; a DisplayFormat is an index here.
const std::vector<const DisplayImageWriter*>& display_image_writers();

/// The pixels quantised to 8 bits (dithered unless `dither` is false; never the alpha) or 16,
/// interleaved; with `rgba`, four channels whatever the pixels have (opaque where they have no
/// alpha).
std::vector<uint8_t> quantised_8bit(const DisplayPixels& pixels, bool dither, bool rgba = false);
std::vector<uint16_t> quantised_16bit(const DisplayPixels& pixels);

/// Encodes through the OpenImageIO module (oiio_module.h): `extension` names the format, the
/// pixels are 8-bit, 16-bit or float (kOiio* types) and `attributes` its string attributes.
std::string encode_with_oiio(const char* format_name, const std::string& extension, int width,
                             int height, int channels, int type, const void* data,
                             const std::vector<std::pair<std::string, std::string>>& attributes);

/// OpenImageIO's attributes for the options' text, plus the sRGB colour space tag when `srgb`.
std::vector<std::pair<std::string, std::string>> oiio_attributes(const DisplayImageOptions& options,
                                                                 bool srgb);

}  // namespace penumbra::color
