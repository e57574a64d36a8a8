#pragma once
// A float image with named channels: the renderer's framebuffer and what the image readers and
// writers exchange. Channel names follow OpenEXR ("R", "G", "B", "A", "layer.name" for AOVs).

#include <cstddef>
#include <deque>
#include <string>
#include <vector>

namespace penumbra {

/// One named plane of floats, width*height values in scanline order (top row first).
struct ImageChannel {
  std::string name;
  std::vector<float> values;
};

/// A width x height image of any number of float channels.
struct Image {
  int width = 0;
  int height = 0;
  /// A deque, so references returned by add_channel stay valid as channels are added.
  std::deque<ImageChannel> channels;

  Image() = default;
  Image(int w, int h) : width(w), height(h) {}

  size_t pixel_count() const { return size_t(width) * size_t(height); }
  /// Adds a channel filled with `fill` and returns it (replacing a channel of the same name).
  /// The reference stays valid until the channel is removed.
  ImageChannel& add_channel(const std::string& name, float fill = 0.0f);
  /// The channel named `name`, or nullptr.
  const ImageChannel* find(const std::string& name) const;
  ImageChannel* find(const std::string& name);
  /// The channel named `name`; throws penumbra::Error when it is missing.
  const ImageChannel& at(const std::string& name) const;
};

/// Throws InputError naming `source` when a value of `image` is NaN or infinite: radiances,
/// each accepted alone, that overflowed together. Every render checks its image so (no image
/// with NaN or Inf is returned, or written, silently).
void require_finite_image(const Image& image, const std::string& source);

}  // namespace penumbra
