// JPEG at 8 bits and the options' quality, through OpenImageIO.

#include "../display_writer.h"
#include "../oiio_module.h"

namespace penumbra::color {
namespace {

std::string encode(const DisplayPixels& p, const DisplayImageOptions& o) {
  auto attributes = oiio_attributes(o, o.srgb);
  attributes.push_back({"Compression", "jpeg:" + std::to_string(o.jpeg_quality)});
  const std::vector<uint8_t> eight = quantised_8bit(p, o.dither);
  return encode_with_oiio("JPEG", "jpg", p.width, p.height, p.alpha ? 4 : 3, kOiioUint8,
                          eight.data(), attributes);
}

}  // namespace

const DisplayImageWriter& jpeg_writer() {
  static const DisplayImageWriter writer{"JPEG", {"jpg", "jpeg"}, {8}, false, &encode};
  return writer;
}

}  // namespace penumbra::color
