// Display images: the formats of the writers' registry (display_writer.h), the quantising they
// share, and OpenImageIO (for all but the 8-bit PNG, which libpng writes) in the penumbra_oiio
// module loaded on first use (oiio_module.h says why): encoded into memory, so no temporary file
// is made.

#include "penumbra/color/display_image.h"

#include <dlfcn.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "display_writer.h"
#include "oiio_module.h"
#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/math.h"
#include "penumbra/text.h"

namespace penumbra::color {
namespace {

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

}  // namespace

std::vector<uint8_t> quantised_8bit(const DisplayPixels& pixels, bool dither, bool rgba) {
  return quantised<uint8_t>(pixels, dither, rgba);
}

std::vector<uint16_t> quantised_16bit(const DisplayPixels& pixels) {
  return quantised<uint16_t>(pixels, false);
}

std::vector<std::pair<std::string, std::string>> oiio_attributes(const DisplayImageOptions& options,
                                                                 bool srgb) {
  std::vector<std::pair<std::string, std::string>> attributes(options.text.begin(),
                                                              options.text.end());
  if (srgb) attributes.push_back({"oiio:ColorSpace", "sRGB"});
  return attributes;
}

std::string encode_with_oiio(const char* format_name, const std::string& extension, int width,
                             int height, int channels, int type, const void* data,
                             const std::vector<std::pair<std::string, std::string>>& attributes) {
  std::vector<const char*> keys, values;
  for (const auto& [key, value] : attributes)
    keys.push_back(key.c_str()), values.push_back(value.c_str());
  const OiioModule& module = oiio_module();
  char* bytes = nullptr;
  size_t size = 0;
  char error[512] = {0};
  if (module.encode(extension.c_str(), width, height, channels, type, data, keys.data(),
                    values.data(), int(keys.size()), &bytes, &size, error, sizeof error) != 0)
    throw Error(std::string("cannot encode the ") + format_name + " image: " + error);
  std::string out(bytes, size);
  module.free(bytes);
  return out;
}

namespace {

const DisplayImageWriter& writer(DisplayFormat format) {
  const auto& all = display_image_writers();
  if (format.id < 0 || size_t(format.id) >= all.size()) throw Error("no such display format");
  return *all[size_t(format.id)];
}

}  // namespace

std::optional<DisplayFormat> display_format_of(const std::string& path) {
  return display_format_named(file_extension(path));
}

std::optional<DisplayFormat> display_format_named(const std::string& extension) {
  const std::string ext = to_lower(extension);
  const auto& all = display_image_writers();
  for (size_t i = 0; i < all.size(); ++i)
    if (std::find(all[i]->extensions.begin(), all[i]->extensions.end(), ext) !=
        all[i]->extensions.end())
      return DisplayFormat{int(i)};
  return std::nullopt;
}

namespace {

// "a, b or c".
std::string listed(const std::vector<std::string>& items) {
  std::string list;
  for (size_t i = 0; i < items.size(); ++i)
    list += (i == 0 ? "" : i + 1 == items.size() ? " or " : ", ") + items[i];
  return list;
}

}  // namespace

std::string display_format_list(std::optional<bool> scene_linear) {
  std::vector<std::string> first;
  for (const DisplayImageWriter* w : display_image_writers())
    if (!scene_linear || w->scene_linear == *scene_linear)
      first.push_back("." + w->extensions.front());
  return listed(first);
}

std::string display_format_names() {
  std::vector<std::string> names;
  for (const DisplayImageWriter* w : display_image_writers()) names.push_back(w->name);
  return listed(names);
}

const char* display_format_name(DisplayFormat format) {
  return writer(format).name;
}

bool is_scene_linear(DisplayFormat format) {
  return writer(format).scene_linear;
}

const std::vector<int>& bit_depths_of(DisplayFormat format) {
  return writer(format).bit_depths;
}

bool holds_bit_depth(DisplayFormat format, int bits) {
  const std::vector<int>& depths = bit_depths_of(format);
  return std::find(depths.begin(), depths.end(), bits) != depths.end();
}

const char* bit_depths_text(DisplayFormat format) {
  const std::vector<int>& depths = bit_depths_of(format);
  if (depths.empty()) return "floats (RGBE)";
  if (depths.size() == 1) return depths[0] == 8 ? "8 bits" : "16 bits";
  return "8 or 16 bits";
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
  return writer(format).encode(pixels, options);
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
