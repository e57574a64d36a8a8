#pragma once
// Image files: linear OpenEXR (any channels, half or float) and 8-bit PNG. Writers are atomic:
// the file appears complete or not at all, and a failed write leaves an existing file alone.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/image.h"

namespace penumbra::color {

/// How an EXR stores its channels.
enum class ExrPixelType { half, float32 };

/// A pixel rectangle, inclusive corners, as EXR's box2i.
struct ExrWindow {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
};

/// How an EXR's pixels are compressed: none; zip (lossless, 16 lines a block, the default);
/// piz (lossless wavelet, good on noisy renders); dwaa (lossy, for previews: small files).
enum class ExrCompression { none, zip, piz, dwaa };

/// "none", "zip", "piz", "dwaa" to an ExrCompression; nullopt for another name.
std::optional<ExrCompression> exr_compression_named(const std::string& name);

/// Header attributes written with an EXR.
struct ExrMetadata {
  std::map<std::string, std::string> strings;  ///< string attributes, e.g. "software"
  bool rec709_chromaticities = true;           ///< write the chromaticities of linear Rec.709
  /// When 8 values (red, green, blue, white xy): these chromaticities instead of Rec.709's.
  std::vector<float> chromaticities;
  int data_x = 0, data_y = 0;               ///< where the pixels start (the data window's origin)
  std::optional<ExrWindow> display_window;  ///< default: the data window
  /// An EXR whose parts after the first are copied unchanged after the image (a multi-part
  /// file transformed part by part keeps the parts it does not transform).
  std::string other_parts_from;
  ExrCompression compression = ExrCompression::zip;
};

/// What read_exr found besides the pixels.
struct ExrFileInfo {
  ExrPixelType pixel_type = ExrPixelType::float32;  ///< half when every channel is half
  std::map<std::string, std::string> strings;       ///< the header's string attributes
  std::vector<float> chromaticities;                ///< 8 values, or empty when absent
  ExrWindow data_window, display_window;
  int parts = 1;  ///< parts of a multi-part file; read_exr reads the first
};

/// Writes every channel of `image` (ZIP compressed), atomically. Throws Error.
void write_exr(const std::string& path, const Image& image,
               ExrPixelType type = ExrPixelType::float32, const ExrMetadata& metadata = {});

/// The EXR write_exr writes, as bytes (for an OutputSet). Throws Error, CancelledError.
std::string encode_exr(const Image& image, ExrPixelType type = ExrPixelType::float32,
                       const ExrMetadata& metadata = {});

/// Makes `image` fit half floats: finite values beyond +-65504 (half's largest) become +-65504
/// instead of infinities. Returns how many values were clamped (for a warning).
size_t clamp_for_half(Image& image);

/// Reads every channel of an EXR as float (of a multi-part file, the first part). Throws
/// InputError naming the file.
Image read_exr(const std::string& path, ExrFileInfo* info = nullptr);

/// Registers the readers scenes use for images they refer to (sky maps, textures), for
/// penumbra::read_scene_image: OpenEXR's (linear as stored), and PNG's, decoded from the colour
/// space the OCIO config's file rules give the file ($OCIO, else the bundled config; a PNG
/// without a rule is sRGB) to scene-linear. Call it once before loading such scenes; idempotent.
void register_image_readers();

/// Reads an EXR's header only (the checks read_exr makes, no pixels). Throws InputError.
ExrFileInfo read_exr_info(const std::string& path);

/// PNG text chunks and colour tags.
struct PngMetadata {
  std::map<std::string, std::string> text;  ///< tEXt chunks, e.g. "penumbra:view"
  bool srgb = true;                         ///< write an sRGB chunk (display-encoded sRGB pixels)
  bool alpha = true;  ///< false: an RGB PNG (the buffer's A bytes are left out)
};

/// A value in [0, 1] to 8 bits, rounded: values clamp to [0, 1], NaN becomes 0.
inline uint8_t quantise_to_8bit(float v) {
  if (!(v > 0)) return 0;  // also NaN
  if (v >= 1) return 255;
  return uint8_t(v * 255.0f + 0.5f);
}

/// Writes 8-bit RGBA pixels (width*height*4 bytes) as an RGBA PNG, or an RGB one without
/// metadata.alpha. Throws Error.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba,
               const PngMetadata& metadata = {});

/// The PNG write_png writes, as bytes (for an OutputSet). Throws Error.
std::string encode_png(int width, int height, const std::vector<uint8_t>& rgba,
                       const PngMetadata& metadata = {});

/// Reads a PNG (any bit depth or colour type) as channels R, G, B, A in [0, 1], still
/// display-encoded. Throws InputError naming the file.
Image read_png(const std::string& path, PngMetadata* metadata = nullptr);

}  // namespace penumbra::color
