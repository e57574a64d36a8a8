#include "array_views.h"

#include <unordered_map>

namespace penumbra::python {
namespace {

struct Buffer {
  size_t views = 0;
  std::shared_ptr<void> retired;  // the storage, once its vector gave it up
};
// Guarded by the GIL: views are made and freed only with it held.
std::unordered_map<const void*, Buffer>& buffers() {
  static auto* map = new std::unordered_map<const void*, Buffer>;  // outlives module teardown
  return *map;
}

}  // namespace

py::tuple array_of_image(const Image& image) {
  const size_t channels = image.channels.size(), pixels = image.pixel_count();
  py::array_t<float> out(
      {py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(channels)});
  float* dst = out.mutable_data();
  py::list names;
  for (const ImageChannel& c : image.channels) names.append(c.name);
  {
    py::gil_scoped_release unlocked;
    for (size_t c = 0; c < channels; ++c) {
      const float* src = image.channels[c].values.data();
      for (size_t i = 0; i < pixels; ++i) dst[i * channels + c] = src[i];
    }
  }
  return py::make_tuple(out, names);
}

void hold_view(const void* data) {
  ++buffers()[data].views;
}

void release_view(const void* data) {
  auto it = buffers().find(data);
  if (it != buffers().end() && --it->second.views == 0) buffers().erase(it);  // frees `retired`
}

bool has_views(const void* data) {
  auto it = buffers().find(data);
  return it != buffers().end() && it->second.views > 0;
}

void keep_until_views_go(const void* data, std::shared_ptr<void> storage) {
  buffers()[data].retired = std::move(storage);
}

}  // namespace penumbra::python
