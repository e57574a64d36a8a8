#include "environment.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "penumbra/error.h"
#include "penumbra/text.h"

namespace penumbra::lights {
namespace {

// The nine real spherical harmonics of l <= 2 at unit direction d.
void harmonics(Vec3 d, float y[9]) {
  y[0] = 0.282095f;
  y[1] = 0.488603f * d.y, y[2] = 0.488603f * d.z, y[3] = 0.488603f * d.x;
  y[4] = 1.092548f * d.x * d.y, y[5] = 1.092548f * d.y * d.z;
  y[6] = 0.315392f * (3 * d.z * d.z - 1);
  y[7] = 1.092548f * d.x * d.z, y[8] = 0.546274f * (d.x * d.x - d.y * d.y);
}

Vec3 texel_direction(int i, int j, int width, int height) {
  const double theta = kPi * (j + 0.5) / height, phi = 2 * kPi * ((i + 0.5) / width - 0.5);
  return {float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
          float(-std::sin(theta) * std::cos(phi))};
}

}  // namespace

Environment::Environment(Vec3 radiance, const Image& map) : scale_(radiance) {
  for (Vec3& c : sh_) c = Vec3{};
  if (map.width == 0 || map.height == 0) return;
  for (const char* c : {"R", "G", "B"})
    if (!map.find(c)) throw InputError("", "", std::string("the sky map has no ") + c + " channel");
  Level fine{map.width, map.height, std::vector<Vec3>(map.pixel_count())};
  const auto &R = map.at("R").values, &G = map.at("G").values, &B = map.at("B").values;
  float largest = 0;
  for (size_t i = 0; i < fine.texels.size(); ++i) {
    fine.texels[i] = {R[i], G[i], B[i]};
    if (!(std::isfinite(R[i]) && std::isfinite(G[i]) && std::isfinite(B[i])) || R[i] < 0 ||
        G[i] < 0 || B[i] < 0)
      throw InputError("", "",
                       "the sky map's pixel (" + std::to_string(i % size_t(map.width)) + ", " +
                           std::to_string(i / size_t(map.width)) + ") is negative or not finite");
    largest = std::max(largest, max_component(fine.texels[i]));
  }
  // The radiance is the scale times a texel: each accepted alone, the product may be too large
  // for float.
  const double brightest = double(max_component(scale_)) * double(largest);
  if (!(brightest <= double(kMaxRadiance)))
    throw InputError("the sky", "",
                     "its radiance " + shortest_text(max_component(scale_)) +
                         " times the sky map's largest texel " + shortest_text(largest) + " is " +
                         shortest_text(brightest) +
                         ", beyond 1e30, the largest radiance a light may have");
  // Projection on the harmonics: each texel weighs its solid angle, the rows' midpoint rule
  // scaled to sum to the sphere's 4 pi (so that a constant map is exactly the uniform sky).
  double rows = 0;
  for (int j = 0; j < fine.height; ++j) rows += std::sin(kPi * (j + 0.5) / fine.height);
  const double row_scale = 2.0 / (rows * (kPi / fine.height));
  for (int j = 0; j < fine.height; ++j) {
    const double theta = kPi * (j + 0.5) / fine.height;
    const float solid_angle =
        float((2 * kPi / fine.width) * (kPi / fine.height) * std::sin(theta) * row_scale);
    for (int i = 0; i < fine.width; ++i) {
      float y[9];
      harmonics(texel_direction(i, j, fine.width, fine.height), y);
      const Vec3 L = fine.texels[size_t(j) * size_t(fine.width) + size_t(i)] * solid_angle;
      for (int k = 0; k < 9; ++k) sh_[k] += L * y[k];
    }
  }
  levels_.push_back(std::move(fine));
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& from = levels_.back();
    Level to{std::max(1, from.width / 2), std::max(1, from.height / 2), {}};
    to.texels.assign(size_t(to.width) * size_t(to.height), Vec3{});
    for (int j = 0; j < from.height; ++j)
      for (int i = 0; i < from.width; ++i) {
        const int ti = std::min(to.width - 1, i * to.width / from.width);
        const int tj = std::min(to.height - 1, j * to.height / from.height);
        to.texels[size_t(tj) * size_t(to.width) + size_t(ti)] +=
            from.texels[size_t(j) * size_t(from.width) + size_t(i)] *
            (float(to.width * to.height) / float(from.width * from.height));
      }
    levels_.push_back(std::move(to));
  }
}

Vec3 Environment::lookup(const Level& level, Vec3 d) const {
  const double theta = std::acos(std::clamp(double(d.y), -1.0, 1.0));
  const double phi = std::atan2(double(d.x), double(-d.z));
  const double x = (phi / (2 * kPi) + 0.5) * level.width - 0.5;
  const double y = theta / kPi * level.height - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = float(x - x0), fy = float(y - y0);
  auto at = [&](int i, int j) {
    i = ((i % level.width) + level.width) % level.width;  // around: wraps
    j = std::clamp(j, 0, level.height - 1);               // over the poles: clamps
    return level.texels[size_t(j) * size_t(level.width) + size_t(i)];
  };
  return (at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) +
         (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy;
}

Vec3 Environment::radiance(Vec3 d) const {
  return uniform() ? scale_ : scale_ * lookup(levels_.front(), d);
}

Vec3 Environment::average(Vec3 d, float radius) const {
  if (uniform()) return scale_;
  // The level whose texels (pi / height radians tall) are at least the cone's diameter, so
  // that a lookup is a box over all of it.
  const double texels = double(levels_.front().height) * 2 * double(radius) / kPi;
  const int level =
      std::clamp(int(std::ceil(std::log2(std::max(1.0, texels)))), 0, int(levels_.size()) - 1);
  return scale_ * lookup(levels_[size_t(level)], d);
}

Vec3 Environment::irradiance(Vec3 n) const {
  if (uniform()) return scale_ * float(kPi);
  // Ramamoorthi & Hanrahan's equation 13, with their constants.
  constexpr float c1 = 0.429043f, c2 = 0.511664f, c3 = 0.743125f, c4 = 0.886227f, c5 = 0.247708f;
  const float x = n.x, y = n.y, z = n.z;
  const Vec3 e = sh_[8] * (c1 * (x * x - y * y)) + sh_[6] * (c3 * z * z) + sh_[0] * c4 -
                 sh_[6] * c5 + (sh_[4] * (x * y) + sh_[7] * (x * z) + sh_[5] * (y * z)) * (2 * c1) +
                 (sh_[3] * x + sh_[1] * y + sh_[2] * z) * (2 * c2);
  return scale_ * max(e, Vec3{0, 0, 0});
}

}  // namespace penumbra::lights
