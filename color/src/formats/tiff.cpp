// TIFF at 8 or 16 bits, through OpenImageIO.

#include "../display_writer.h"
#include "../oiio_module.h"

namespace penumbra::color {
namespace {

std::string encode(const DisplayPixels& p, const DisplayImageOptions& o) {
  // No colour space tag: OpenImageIO writes it as an Exif directory, which through a memory
  // proxy came out broken (readers found no ImageLength).
  const auto attributes = oiio_attributes(o, false);
  const int channels = p.alpha ? 4 : 3;
  if (o.bit_depth == 16) {
    const std::vector<uint16_t> sixteen = quantised_16bit(p);
    return encode_with_oiio("TIFF", "tif", p.width, p.height, channels, kOiioUint16, sixteen.data(),
                            attributes);
  }
  const std::vector<uint8_t> eight = quantised_8bit(p, o.dither);
  return encode_with_oiio("TIFF", "tif", p.width, p.height, channels, kOiioUint8, eight.data(),
                          attributes);
}

}  // namespace

const DisplayImageWriter& tiff_writer() {
  static const DisplayImageWriter writer{"TIFF", {"tif", "tiff"}, {8, 16}, false, &encode};
  return writer;
}

}  // namespace penumbra::color
