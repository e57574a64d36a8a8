#include "penumbra/texture.h"

#include <cmath>

#include "penumbra/error.h"

namespace penumbra {

Texture Texture::from_image(const Image& image, const std::string& file) {
  const ImageChannel *r = image.find("R"), *g = image.find("G"), *b = image.find("B");
  if (!r || !g || !b || image.pixel_count() == 0)
    throw InputError(file, "", "a texture needs R, G and B channels and at least one pixel");
  Texture t;
  t.file = file, t.width = image.width, t.height = image.height;
  t.texels.resize(image.pixel_count());
  const auto unit = [](float x) { return std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 0.0f; };
  for (size_t i = 0; i < t.texels.size(); ++i)
    t.texels[i] = {unit(r->values[i]), unit(g->values[i]), unit(b->values[i])};
  return t;
}

Vec3 Texture::lookup(TexCoord c) const {
  if (texels.empty() || !std::isfinite(c.u) || !std::isfinite(c.v)) return {1, 1, 1};
  // Texel centres at half-integers; v = 0 is the bottom row, the image's last.
  // Repeating: only the coordinates' fractions matter (and huge ones cannot overflow below).
  const double u = double(c.u) - std::floor(double(c.u)), v = double(c.v) - std::floor(double(c.v));
  const double x = u * width - 0.5, y = (1.0 - v) * height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float ax = float(x - fx), ay = float(y - fy);
  const auto wrap = [](double i, int n) {
    const long long m = (long long)i % n;
    return int(m < 0 ? m + n : m);
  };
  const int x0 = wrap(fx, width), x1 = wrap(fx + 1, width), y0 = wrap(fy, height),
            y1 = wrap(fy + 1, height);
  const auto at = [&](int px, int py) { return texels[size_t(py) * size_t(width) + size_t(px)]; };
  return (at(x0, y0) * (1 - ax) + at(x1, y0) * ax) * (1 - ay) +
         (at(x0, y1) * (1 - ax) + at(x1, y1) * ax) * ay;
}

}  // namespace penumbra
