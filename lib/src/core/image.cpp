#include "penumbra/image.h"

#include <algorithm>
#include <cmath>

#include "penumbra/error.h"

namespace penumbra {

ImageChannel& Image::add_channel(const std::string& name, float fill) {
  if (ImageChannel* existing = find(name)) {
    existing->values.assign(pixel_count(), fill);
    return *existing;
  }
  channels.push_back({name, std::vector<float>(pixel_count(), fill)});
  return channels.back();
}

const ImageChannel* Image::find(const std::string& name) const {
  for (const ImageChannel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

ImageChannel* Image::find(const std::string& name) {
  for (ImageChannel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

const ImageChannel& Image::at(const std::string& name) const {
  if (const ImageChannel* c = find(name)) return *c;
  throw Error("image has no channel '" + name + "'");
}

void require_finite_image(const Image& image, const std::string& source) {
  for (const ImageChannel& c : image.channels) {
    size_t bad = 0, first = 0;
    for (size_t i = 0; i < c.values.size(); ++i)
      if (!std::isfinite(c.values[i]) && bad++ == 0) first = i;
    if (!bad) continue;
    const size_t w = size_t(std::max(1, image.width));
    throw InputError(source, "",
                     "the render overflowed: " + std::to_string(bad) + " values of channel " +
                         c.name + " are not finite (the first at pixel " +
                         std::to_string(first % w) + ", " + std::to_string(first / w) +
                         "); the lights' or the sky's radiance is too large for float together");
  }
}

}  // namespace penumbra
