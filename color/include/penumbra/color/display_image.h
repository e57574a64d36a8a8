#pragma once
// Display images in the formats viewers and tools take: PNG at 8 or 16 bits, TIFF at 8 or 16,
// JPEG at 8, all display-encoded through the OCIO view; and Radiance HDR (RGBE), scene-linear
// as rendered (the EXR's R, G, B without its AOVs). Encoded in memory, for an OutputSet: an
// 8-bit PNG by libpng (encode_png, image_io.h: it writes the text chunks and the sRGB tag, and
// is 2-3x faster than OpenImageIO's; docs/BENCHMARKS_HISTORY.md), the others by OpenImageIO.
//
// Quantising to 8 bits is dithered by default: a deterministic triangular noise of +-1 step per
// pixel and channel (a hash of the pixel's index), so that gradients (a sky, a penumbra) show
// fine grain instead of contour steps, and the same image gives the same bytes.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/image.h"

namespace penumbra::color {

/// A display image format: one of the registered writers (PNG, TIFF, JPEG and Radiance HDR are
/// built in; docs/DESIGN.md §6.5 adds one). Found by display_format_of or display_format_named.
struct DisplayFormat {
  int id = 0;  ///< the writer's place in the registry
  bool operator==(const DisplayFormat& other) const { return id == other.id; }
  bool operator!=(const DisplayFormat& other) const { return id != other.id; }
};

/// The format a path's extension names (any case): png, tif or tiff, jpg or jpeg, hdr, ...
std::optional<DisplayFormat> display_format_of(const std::string& path);
/// The format an extension names (any case, without the dot: "png", "tiff").
std::optional<DisplayFormat> display_format_named(const std::string& extension);
/// For messages: ".png, .tif, .jpg or .hdr"; with `scene_linear`, only the formats that do (or
/// do not) hold the light as rendered.
std::string display_format_list(std::optional<bool> scene_linear = std::nullopt);
/// For help texts: "PNG, TIFF, JPEG or Radiance HDR".
std::string display_format_names();
/// "PNG", "TIFF", "JPEG", "Radiance HDR".
const char* display_format_name(DisplayFormat format);
/// Whether the format stores scene-linear light (HDR) rather than display-encoded pixels.
bool is_scene_linear(DisplayFormat format);
/// The bit depths the format takes (8 and 16, or 8 alone; HDR's RGBE is neither: empty).
const std::vector<int>& bit_depths_of(DisplayFormat format);
/// Whether `bits` is one of them (never, for HDR: encode_display_image ignores its bit depth,
/// but a command asked for one says so).
bool holds_bit_depth(DisplayFormat format, int bits);
/// For messages: "8 bits", "8 or 16 bits", "floats (RGBE)".
const char* bit_depths_text(DisplayFormat format);

/// Pixels to encode: interleaved R, G, B (and A) floats, display-encoded in [0, 1] (values
/// beyond are clamped, NaN is 0) or, for HDR, scene-linear.
struct DisplayPixels {
  int width = 0, height = 0;
  bool alpha = false;  ///< four channels, else three
  std::vector<float> values;
};

struct DisplayImageOptions {
  int bit_depth = 8;   ///< 8 or 16 where the format takes it
  bool dither = true;  ///< at 8 bits
  bool srgb = true;    ///< the pixels are sRGB-encoded: tag them so (PNG's sRGB chunk)
  std::map<std::string, std::string> text;  ///< text attributes (PNG tEXt, TIFF and JPEG tags)
  int jpeg_quality = 95;
};

/// Encodes `pixels` as a file of `format`. Throws Error (a bit depth the format does not take,
/// an encoder failure).
std::string encode_display_image(DisplayFormat format, const DisplayPixels& pixels,
                                 const DisplayImageOptions& options = {});

/// The image's R, G, B (and A when `keep_alpha` and it has one) as they are: pixels already
/// transformed (color's), or a render's scene-linear light for an HDR. Throws Error when one of
/// R, G, B is missing.
DisplayPixels display_pixels_of(const Image& image, bool keep_alpha);

/// A display-encoded value to 8 bits: `dither` adds the triangular noise of pixel `pixel`,
/// channel `channel` (values 0 and 1 and beyond stay exact: black stays black).
uint8_t quantise_8bit(float value, uint64_t pixel, int channel, bool dither);
/// A display-encoded value to 16 bits, rounded (clamped to [0, 1]; NaN is 0).
uint16_t quantise_16bit(float value);

/// Reads a display image of any of these formats (OpenImageIO) as floats: what it stores,
/// display-encoded or linear, in [0, 1] for the integer formats. Throws InputError naming the
/// file.
DisplayPixels read_display_image(const std::string& path);

}  // namespace penumbra::color
