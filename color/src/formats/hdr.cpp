// Radiance HDR (RGBE): the light as rendered, R, G, B without alpha, through OpenImageIO.

#include <cmath>

#include "../display_writer.h"
#include "../oiio_module.h"

namespace penumbra::color {
namespace {

std::string encode(const DisplayPixels& p, const DisplayImageOptions& o) {
  const size_t k = p.alpha ? 4 : 3;
  std::vector<float> rgb(size_t(p.width) * size_t(p.height) * 3);
  for (size_t i = 0; i < rgb.size() / 3; ++i)
    for (size_t c = 0; c < 3; ++c) {
      const float v = p.values[i * k + c];
      rgb[3 * i + c] = std::isfinite(v) && v > 0 ? v : 0.0f;  // RGBE holds no negatives
    }
  return encode_with_oiio("Radiance HDR", "hdr", p.width, p.height, 3, kOiioFloat, rgb.data(),
                          oiio_attributes(o, false));
}

}  // namespace

const DisplayImageWriter& hdr_writer() {
  static const DisplayImageWriter writer{"Radiance HDR", {"hdr"}, {}, true, &encode};
  return writer;
}

}  // namespace penumbra::color
