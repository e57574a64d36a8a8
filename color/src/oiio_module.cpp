// penumbra_oiio: OpenImageIO behind a C interface (oiio_module.h), loaded on first use.

#include "oiio_module.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

void say(char* error, size_t size, const std::string& what) {
  if (size == 0) return;
  std::strncpy(error, what.c_str(), size - 1);
  error[size - 1] = 0;
}

}  // namespace

extern "C" {

int penumbra_oiio_encode(const char* extension, int width, int height, int channels, int type,
                         const void* pixels, const char* const* keys, const char* const* values,
                         int attributes, char** bytes, size_t* size, char* error,
                         size_t error_size) {
  try {
    const std::string name = std::string("image.") + extension;
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(name);
    if (!out) {
      say(error, error_size, "OpenImageIO has no writer for ." + std::string(extension));
      return 1;
    }
    const OIIO::TypeDesc format = type == kOiioUint8    ? OIIO::TypeDesc::UINT8
                                  : type == kOiioUint16 ? OIIO::TypeDesc::UINT16
                                                        : OIIO::TypeDesc::FLOAT;
    OIIO::ImageSpec spec(width, height, channels, format);
    if (channels == 4) spec.alpha_channel = 3;
    for (int a = 0; a < attributes; ++a) spec.attribute(keys[a], values[a]);
    std::vector<unsigned char> encoded;
    OIIO::Filesystem::IOVecOutput proxy(encoded);
    OIIO::Filesystem::IOProxy* proxy_pointer = &proxy;
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_pointer);
    bool ok = out->open(name, spec) && out->write_image(format, pixels);
    ok = out->close() && ok;
    if (!ok || encoded.empty()) {
      say(error, error_size, out->geterror());
      return 1;
    }
    *bytes = static_cast<char*>(std::malloc(encoded.size()));
    if (!*bytes) {
      say(error, error_size, "out of memory");
      return 1;
    }
    std::memcpy(*bytes, encoded.data(), encoded.size());
    *size = encoded.size();
    return 0;
  } catch (const std::exception& e) {
    say(error, error_size, e.what());
    return 1;
  }
}

int penumbra_oiio_read(const char* path, int* width, int* height, int* channels, float** pixels,
                       char* error, size_t error_size) {
  try {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
    if (!in) {
      say(error, error_size, OIIO::geterror());
      return 1;
    }
    const OIIO::ImageSpec& spec = in->spec();
    const size_t n = size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels);
    *pixels = static_cast<float*>(std::malloc(n * sizeof(float)));
    if (!*pixels || !in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, *pixels)) {
      say(error, error_size, *pixels ? in->geterror() : std::string("out of memory"));
      std::free(*pixels);
      return 1;
    }
    *width = spec.width, *height = spec.height, *channels = spec.nchannels;
    return 0;
  } catch (const std::exception& e) {
    say(error, error_size, e.what());
    return 1;
  }
}

void penumbra_oiio_free(void* memory) {
  std::free(memory);
}
}
