// PNG at 8 bits (libpng: encode_png writes the text chunks and the sRGB tag, and is 2-3x faster
// than OpenImageIO's; docs/BENCHMARKS_HISTORY.md) or 16 (OpenImageIO).

#include "../display_writer.h"
#include "../oiio_module.h"
#include "penumbra/color/image_io.h"

namespace penumbra::color {
namespace {

std::string encode(const DisplayPixels& p, const DisplayImageOptions& o) {
  if (o.bit_depth == 16) {
    const std::vector<uint16_t> sixteen = quantised_16bit(p);
    return encode_with_oiio("PNG", "png", p.width, p.height, p.alpha ? 4 : 3, kOiioUint16,
                            sixteen.data(), oiio_attributes(o, o.srgb));
  }
  PngMetadata meta;
  meta.text = o.text;
  meta.srgb = o.srgb;
  meta.alpha = p.alpha;
  return encode_png(p.width, p.height, quantised_8bit(p, o.dither, true), meta);
}

}  // namespace

const DisplayImageWriter& png_writer() {
  static const DisplayImageWriter writer{"PNG", {"png"}, {8, 16}, false, &encode};
  return writer;
}

}  // namespace penumbra::color
