#pragma once
// Image files: linear OpenEXR (any channels, half or float) and 8-bit PNG. Writers are atomic:
// the file appears complete or not at all, and a failed write leaves an existing file alone.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "penumbra/image.h"

namespace penumbra::color {

/// How an EXR stores its channels.
enum class ExrPixelType { half, float32 };

/// Header attributes written with an EXR.
struct ExrMetadata {
  std::map<std::string, std::string> strings;  ///< string attributes, e.g. "software"
  bool rec709_chromaticities = true;           ///< write the chromaticities of linear Rec.709
  /// When 8 values (red, green, blue, white xy): these chromaticities instead of Rec.709's.
  std::vector<float> chromaticities;
};

/// What read_exr found besides the pixels.
struct ExrFileInfo {
  ExrPixelType pixel_type = ExrPixelType::float32;  ///< half when every channel is half
  std::map<std::string, std::string> strings;       ///< the header's string attributes
  std::vector<float> chromaticities;                ///< 8 values, or empty when absent
};

/// Writes every channel of `image` (ZIP compressed). Throws Error.
void write_exr(const std::string& path, const Image& image,
               ExrPixelType type = ExrPixelType::float32, const ExrMetadata& metadata = {});

/// Reads every channel of an EXR as float. Throws InputError naming the file.
Image read_exr(const std::string& path, ExrFileInfo* info = nullptr);

/// PNG text chunks and colour tags.
struct PngMetadata {
  std::map<std::string, std::string> text;  ///< tEXt chunks, e.g. "penumbra:view"
  bool srgb = true;                         ///< write an sRGB chunk (display-encoded sRGB pixels)
};

/// The image's R, G, B (and A when `keep_alpha` and it has one, else opaque) quantised as they
/// are to 8-bit RGBA: values clamp to [0, 1], NaN becomes 0.
std::vector<uint8_t> to_rgba8(const Image& image, bool keep_alpha);

/// Writes 8-bit RGBA pixels (width*height*4 bytes) as RGBA PNG. Throws Error.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba,
               const PngMetadata& metadata = {});

/// Reads a PNG (any bit depth or colour type) as channels R, G, B, A in [0, 1], still
/// display-encoded. Throws InputError naming the file.
Image read_png(const std::string& path, PngMetadata* metadata = nullptr);

}  // namespace penumbra::color
