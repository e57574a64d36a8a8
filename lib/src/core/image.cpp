#include "penumbra/image.h"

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

}  // namespace penumbra
