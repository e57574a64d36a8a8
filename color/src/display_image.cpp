// Display images through OpenImageIO (all but the 8-bit PNG, which libpng writes): encoded
// into memory by an IOVecOutput proxy, so no temporary file is made.

#include "penumbra/color/display_image.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/text.h"

namespace penumbra::color {
namespace {

// A 64-bit mix (splitmix64's finaliser): the dither's noise from a pixel and channel.
uint64_t mix(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

const char* extension_of(DisplayFormat format) {
  switch (format) {
    case DisplayFormat::png:
      return "png";
    case DisplayFormat::tiff:
      return "tif";
    case DisplayFormat::jpeg:
      return "jpg";
    default:
      return "hdr";
  }
}

// The pixels quantised to `bits` (8 or 16), the dither at 8.
template <class T>
std::vector<T> quantised(const DisplayPixels& p, bool dither) {
  const size_t channels = p.alpha ? 4 : 3, n = size_t(p.width) * size_t(p.height);
  std::vector<T> out(n * channels);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const auto& r) {
    for (size_t i = r.begin(); i < r.end(); ++i)
      for (size_t c = 0; c < channels; ++c) {
        const float v = p.values[i * channels + c];
        if constexpr (sizeof(T) == 1)
          out[i * channels + c] = quantise_8bit(v, i, int(c), dither && c < 3);
        else
          out[i * channels + c] = quantise_16bit(v);
      }
  });
  return out;
}

std::string encode_with_oiio(DisplayFormat format, const DisplayPixels& p,
                             const DisplayImageOptions& o) {
  const std::string name = std::string("image.") + extension_of(format);
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(name);
  if (!out)
    throw Error(std::string("OpenImageIO has no ") + display_format_name(format) + " writer");
  const int channels = p.alpha ? 4 : 3;
  const bool hdr = format == DisplayFormat::hdr;
  const OIIO::TypeDesc type = hdr                 ? OIIO::TypeDesc::FLOAT
                              : o.bit_depth == 16 ? OIIO::TypeDesc::UINT16
                                                  : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(p.width, p.height, hdr ? 3 : channels, type);
  if (p.alpha && !hdr) spec.alpha_channel = 3;
  for (const auto& [key, value] : o.text) spec.attribute(key, value);
  // Not on a TIFF: OpenImageIO writes its colour space as an Exif directory, which through a
  // memory proxy came out broken (readers found no ImageLength).
  if (!hdr && o.srgb && format != DisplayFormat::tiff) spec.attribute("oiio:ColorSpace", "sRGB");
  if (format == DisplayFormat::jpeg)
    spec.attribute("Compression", "jpeg:" + std::to_string(o.jpeg_quality));
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  OIIO::Filesystem::IOProxy* proxy_pointer = &proxy;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_pointer);
  bool ok = out->open(name, spec);
  if (ok && hdr) {
    std::vector<float> rgb(size_t(p.width) * size_t(p.height) * 3);
    for (size_t i = 0; i < rgb.size() / 3; ++i)
      for (size_t c = 0; c < 3; ++c) {
        const float v = p.values[i * size_t(channels) + c];
        rgb[3 * i + c] = std::isfinite(v) && v > 0 ? v : 0.0f;  // RGBE holds no negatives
      }
    ok = out->write_image(OIIO::TypeDesc::FLOAT, rgb.data());
  } else if (ok && o.bit_depth == 16) {
    const std::vector<uint16_t> q = quantised<uint16_t>(p, false);
    ok = out->write_image(OIIO::TypeDesc::UINT16, q.data());
  } else if (ok) {
    const std::vector<uint8_t> q = quantised<uint8_t>(p, o.dither);
    ok = out->write_image(OIIO::TypeDesc::UINT8, q.data());
  }
  ok = out->close() && ok;
  if (!ok || bytes.empty())
    throw Error(std::string("cannot encode the ") + display_format_name(format) +
                " image: " + out->geterror());
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

std::optional<DisplayFormat> display_format_of(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::nullopt;
  const std::string ext = to_lower(path.substr(dot + 1));
  if (ext == "png") return DisplayFormat::png;
  if (ext == "tif" || ext == "tiff") return DisplayFormat::tiff;
  if (ext == "jpg" || ext == "jpeg") return DisplayFormat::jpeg;
  if (ext == "hdr") return DisplayFormat::hdr;
  return std::nullopt;
}

const char* display_format_list() {
  return ".png, .tif, .jpg or .hdr";
}

const char* display_format_name(DisplayFormat format) {
  switch (format) {
    case DisplayFormat::png:
      return "PNG";
    case DisplayFormat::tiff:
      return "TIFF";
    case DisplayFormat::jpeg:
      return "JPEG";
    default:
      return "Radiance HDR";
  }
}

bool is_scene_linear(DisplayFormat format) {
  return format == DisplayFormat::hdr;
}

std::vector<int> bit_depths_of(DisplayFormat format) {
  switch (format) {
    case DisplayFormat::png:
    case DisplayFormat::tiff:
      return {8, 16};
    case DisplayFormat::jpeg:
      return {8};
    default:
      return {};
  }
}

uint8_t quantise_8bit(float value, uint64_t pixel, int channel, bool dither) {
  if (!(value > 0)) return 0;  // also NaN
  if (value >= 1) return 255;
  float step = value * 255.0f + 0.5f;
  if (dither) {
    // Triangular noise in (-1, 1) steps: the sum of two uniforms, less one.
    const uint64_t h = mix(pixel * 4 + uint64_t(channel) + 0x9e3779b97f4a7c15ull);
    const float u = float(h >> 40) * (1.0f / 16777216.0f),
                v = float(h & 0xffffff) * (1.0f / 16777216.0f);
    step += u + v - 1.0f;
  }
  return uint8_t(std::clamp(step, 0.0f, 255.0f));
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
  const std::vector<int> depths = bit_depths_of(format);
  if (!depths.empty() && std::find(depths.begin(), depths.end(), options.bit_depth) == depths.end())
    throw Error(std::string("a ") + display_format_name(format) + " holds " +
                (depths.size() == 1 ? "8 bits" : "8 or 16 bits") + ", not " +
                std::to_string(options.bit_depth));
  if (format == DisplayFormat::png && options.bit_depth == 8) {
    PngMetadata meta;
    meta.text = options.text;
    meta.srgb = options.srgb;
    meta.alpha = pixels.alpha;
    const size_t n = size_t(pixels.width) * size_t(pixels.height), channels = pixels.alpha ? 4 : 3;
    std::vector<uint8_t> rgba(4 * n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const auto& r) {
      for (size_t i = r.begin(); i < r.end(); ++i) {
        for (size_t c = 0; c < 3; ++c)
          rgba[4 * i + c] =
              quantise_8bit(pixels.values[i * channels + c], i, int(c), options.dither);
        rgba[4 * i + 3] =
            pixels.alpha ? quantise_8bit(pixels.values[i * channels + 3], i, 3, false) : 255;
      }
    });
    return encode_png(pixels.width, pixels.height, rgba, meta);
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
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path, "", "cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3 || spec.nchannels > 4 || spec.width <= 0 || spec.height <= 0)
    throw InputError(path, "", "not an RGB or RGBA image");
  DisplayPixels p;
  p.width = spec.width, p.height = spec.height, p.alpha = spec.nchannels == 4;
  p.values.resize(size_t(p.width) * size_t(p.height) * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, p.values.data()))
    throw InputError(path, "", "cannot read the image: " + in->geterror());
  return p;
}

}  // namespace penumbra::color
