// Display images through OpenImageIO (all but the 8-bit PNG, which libpng writes), in the
// penumbra_oiio module loaded on first use (oiio_module.h says why): encoded into memory, so no
// temporary file is made.

#include "penumbra/color/display_image.h"

#include <dlfcn.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "oiio_module.h"
#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/math.h"
#include "penumbra/text.h"

namespace penumbra::color {
namespace {

// The formats: extensions (the first is what OpenImageIO is given), names, bit depths.
struct FormatInfo {
  DisplayFormat format;
  std::vector<std::string> extensions;
  const char* name;
  std::vector<int> bit_depths;
};

const std::vector<FormatInfo>& formats() {
  static const std::vector<FormatInfo> all = {
      {DisplayFormat::png, {"png"}, "PNG", {8, 16}},
      {DisplayFormat::tiff, {"tif", "tiff"}, "TIFF", {8, 16}},
      {DisplayFormat::jpeg, {"jpg", "jpeg"}, "JPEG", {8}},
      {DisplayFormat::hdr, {"hdr"}, "Radiance HDR", {}}};
  return all;
}

const FormatInfo& info(DisplayFormat format) {
  for (const FormatInfo& f : formats())
    if (f.format == format) return f;
  return formats().front();
}

// The pixels quantised to T's 8 or 16 bits, the dither at 8 (not on alpha); with `rgba`, four
// channels whatever the pixels have (an opaque alpha where they have none: encode_png's input).
template <class T>
std::vector<T> quantised(const DisplayPixels& p, bool dither, bool rgba = false) {
  const size_t in = p.alpha ? 4 : 3, out_channels = rgba ? 4 : in;
  const size_t n = size_t(p.width) * size_t(p.height);
  std::vector<T> out(n * out_channels, std::numeric_limits<T>::max());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const auto& r) {
    for (size_t i = r.begin(); i < r.end(); ++i)
      for (size_t c = 0; c < in; ++c) {
        const float v = p.values[i * in + c];
        if constexpr (sizeof(T) == 1)
          out[i * out_channels + c] = quantise_8bit(v, i, int(c), dither && c < 3);
        else
          out[i * out_channels + c] = quantise_16bit(v);
      }
  });
  return out;
}

// The module's functions, loaded once: from the installed library folder, else the build's.
struct OiioModule {
  decltype(&penumbra_oiio_encode) encode = nullptr;
  decltype(&penumbra_oiio_read) read = nullptr;
  decltype(&penumbra_oiio_free) free = nullptr;
  std::string error;
};

const OiioModule& oiio_module() {
  static const OiioModule module = [] {
    OiioModule m;
    std::string tried;
    // $PENUMBRA_MODULE_DIR (the Python package of a moved prefix sets it), then the install
    // prefix's library folder as seen from this code's file (bin/ or lib/), then the prefix
    // configured, then the build tree.
    std::vector<std::string> dirs;
    if (const char* env = std::getenv("PENUMBRA_MODULE_DIR"); env && *env) dirs.push_back(env);
    Dl_info info{};
    if (::dladdr(reinterpret_cast<void*>(&oiio_module), &info) && info.dli_fname) {
      const std::filesystem::path here = std::filesystem::path(info.dli_fname).parent_path();
      dirs.push_back((here / "penumbra").string());
      dirs.push_back((here / "../" PENUMBRA_INSTALL_LIBDIR "/penumbra").string());
    }
    dirs.push_back(PENUMBRA_INSTALL_MODULE_DIR);
    dirs.push_back(PENUMBRA_BUILD_MODULE_DIR);
    for (const std::string& dir : dirs) {
      const std::string path = dir + "/libpenumbra_oiio.so";
      if (!std::filesystem::exists(path)) {
        tried += (tried.empty() ? "" : ", ") + path;
        continue;
      }
      void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        m.error = path + ": " + ::dlerror();
        return m;
      }
      m.encode = reinterpret_cast<decltype(m.encode)>(::dlsym(handle, "penumbra_oiio_encode"));
      m.read = reinterpret_cast<decltype(m.read)>(::dlsym(handle, "penumbra_oiio_read"));
      m.free = reinterpret_cast<decltype(m.free)>(::dlsym(handle, "penumbra_oiio_free"));
      if (!m.encode || !m.read || !m.free) m.error = path + ": not Penumbra's OpenImageIO module";
      return m;
    }
    m.error = "Penumbra's OpenImageIO module is not installed (looked for " + tried + ")";
    return m;
  }();
  if (!module.error.empty()) throw Error(module.error);
  return module;
}

std::string encode_with_oiio(DisplayFormat format, const DisplayPixels& p,
                             const DisplayImageOptions& o) {
  const bool hdr = format == DisplayFormat::hdr;
  const int channels = hdr ? 3 : p.alpha ? 4 : 3;
  std::vector<std::string> keys, values;
  for (const auto& [key, value] : o.text) keys.push_back(key), values.push_back(value);
  // Not on a TIFF: OpenImageIO writes its colour space as an Exif directory, which through a
  // memory proxy came out broken (readers found no ImageLength).
  if (!hdr && o.srgb && format != DisplayFormat::tiff)
    keys.push_back("oiio:ColorSpace"), values.push_back("sRGB");
  if (format == DisplayFormat::jpeg)
    keys.push_back("Compression"), values.push_back("jpeg:" + std::to_string(o.jpeg_quality));
  std::vector<const char*> key_pointers, value_pointers;
  for (size_t k = 0; k < keys.size(); ++k)
    key_pointers.push_back(keys[k].c_str()), value_pointers.push_back(values[k].c_str());
  std::vector<float> rgb;
  std::vector<uint16_t> sixteen;
  std::vector<uint8_t> eight;
  const void* data = nullptr;
  int type = kOiioUint8;
  if (hdr) {
    const size_t k = p.alpha ? 4 : 3;
    rgb.resize(size_t(p.width) * size_t(p.height) * 3);
    for (size_t i = 0; i < rgb.size() / 3; ++i)
      for (size_t c = 0; c < 3; ++c) {
        const float v = p.values[i * k + c];
        rgb[3 * i + c] = std::isfinite(v) && v > 0 ? v : 0.0f;  // RGBE holds no negatives
      }
    data = rgb.data(), type = kOiioFloat;
  } else if (o.bit_depth == 16) {
    sixteen = quantised<uint16_t>(p, false);
    data = sixteen.data(), type = kOiioUint16;
  } else {
    eight = quantised<uint8_t>(p, o.dither);
    data = eight.data();
  }
  const OiioModule& module = oiio_module();
  char* bytes = nullptr;
  size_t size = 0;
  char error[512] = {0};
  if (module.encode(info(format).extensions.front().c_str(), p.width, p.height, channels, type,
                    data, key_pointers.data(), value_pointers.data(), int(keys.size()), &bytes,
                    &size, error, sizeof error) != 0)
    throw Error(std::string("cannot encode the ") + display_format_name(format) +
                " image: " + error);
  std::string out(bytes, size);
  module.free(bytes);
  return out;
}

}  // namespace

std::optional<DisplayFormat> display_format_of(const std::string& path) {
  const std::string ext = file_extension(path);
  for (const FormatInfo& f : formats())
    if (std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end())
      return f.format;
  return std::nullopt;
}

const char* display_format_list() {
  return ".png, .tif, .jpg or .hdr";
}

const char* display_format_name(DisplayFormat format) {
  return info(format).name;
}

bool is_scene_linear(DisplayFormat format) {
  return format == DisplayFormat::hdr;
}

const std::vector<int>& bit_depths_of(DisplayFormat format) {
  return info(format).bit_depths;
}

bool holds_bit_depth(DisplayFormat format, int bits) {
  const std::vector<int>& depths = bit_depths_of(format);
  return std::find(depths.begin(), depths.end(), bits) != depths.end();
}

const char* bit_depths_text(DisplayFormat format) {
  const std::vector<int>& depths = bit_depths_of(format);
  return depths.empty() ? "floats (RGBE)" : depths.size() == 1 ? "8 bits" : "8 or 16 bits";
}

uint8_t quantise_8bit(float value, uint64_t pixel, int channel, bool dither) {
  if (!dither || !(value > 0) || value >= 1) return quantise_to_8bit(value);
  // Triangular noise in (-1, 1) steps: the sum of two uniforms, less one.
  const uint64_t h = mix64(pixel * 4 + uint64_t(channel) + 0x9e3779b97f4a7c15ull);
  const float u = float(h >> 40) * (1.0f / 16777216.0f),
              v = float(h & 0xffffff) * (1.0f / 16777216.0f);
  const float step = value * 255.0f + 0.5f;
  return uint8_t(std::clamp(step + (u + v - 1.0f), 0.0f, 255.0f));
}

uint16_t quantise_16bit(float value) {
  if (!(value > 0)) return 0;
  if (value >= 1) return 65535;
  return uint16_t(value * 65535.0f + 0.5f);
}

std::string encode_display_image(DisplayFormat format, const DisplayPixels& pixels,
                                 const DisplayImageOptions& options) {
  if (pixels.values.size() != size_t(pixels.width) * size_t(pixels.height) * (pixels.alpha ? 4 : 3))
    throw Error("display image: the pixel buffer does not match its size");
  if (!bit_depths_of(format).empty() && !holds_bit_depth(format, options.bit_depth))
    throw Error(std::string("a ") + display_format_name(format) + " holds " +
                bit_depths_text(format) + ", not " + std::to_string(options.bit_depth));
  if (format == DisplayFormat::png && options.bit_depth == 8) {
    PngMetadata meta;
    meta.text = options.text;
    meta.srgb = options.srgb;
    meta.alpha = pixels.alpha;
    return encode_png(pixels.width, pixels.height, quantised<uint8_t>(pixels, options.dither, true),
                      meta);
  }
  return encode_with_oiio(format, pixels, options);
}

DisplayPixels display_pixels_of(const Image& image, bool keep_alpha) {
  const ImageChannel* channels[4] = {image.find("R"), image.find("G"), image.find("B"),
                                     keep_alpha ? image.find("A") : nullptr};
  for (int c = 0; c < 3; ++c)
    if (!channels[c]) throw Error(std::string("image has no ") + "RGB"[c] + " channel");
  DisplayPixels p;
  p.width = image.width, p.height = image.height, p.alpha = channels[3] != nullptr;
  const size_t n = image.pixel_count(), k = p.alpha ? 4 : 3;
  p.values.resize(k * n);
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < k; ++c) p.values[k * i + c] = channels[c]->values[i];
  return p;
}

DisplayPixels read_display_image(const std::string& path) {
  const OiioModule& module = oiio_module();
  int width = 0, height = 0, channels = 0;
  float* values = nullptr;
  char error[512] = {0};
  if (module.read(path.c_str(), &width, &height, &channels, &values, error, sizeof error) != 0)
    throw InputError(path, "", std::string("cannot read the image: ") + error);
  DisplayPixels p;
  p.width = width, p.height = height, p.alpha = channels == 4;
  if (channels == 3 || channels == 4)
    p.values.assign(values, values + size_t(width) * size_t(height) * size_t(channels));
  module.free(values);
  if (p.values.empty()) throw InputError(path, "", "not an RGB or RGBA image");
  return p;
}

}  // namespace penumbra::color
