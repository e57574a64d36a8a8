#pragma once
// The sky as the integrators and the renderer see it: a radiance for every direction, uniform
// or a latitude-longitude map times a scale. Lights never trace rays: this only says what
// arrives from a direction if nothing is in the way.
//
// The map's convention: the top row looks up (+y), the bottom down; the centre column looks
// along -z (where a default camera looks) and the columns increase towards +x. A direction
// (theta from +y, phi from -z towards +x) is d = (sin theta sin phi, cos theta, -sin theta cos
// phi).
//
// Averages over a cone of directions come from a pyramid of the map halved by 2x2 boxes, the
// level whose texels are about the cone's size (what an estimator uses for a patch of the
// hemisphere). The irradiance the sky gives an open surface is exact for a uniform sky (pi times
// the radiance) and, for a map, its projection on the first nine spherical harmonics
// (Ramamoorthi & Hanrahan 2001, "An efficient representation for irradiance environment maps":
// within a few percent, the cosine lobe being smooth).

#include <vector>

#include "penumbra/image.h"
#include "penumbra/math.h"

namespace penumbra::lights {

class Environment {
 public:
  /// A uniform sky of `radiance`, or `map` (R, G, B channels) times it when the map is not empty.
  /// Throws InputError for a map without R, G and B or with a value that is negative or not
  /// finite.
  Environment(Vec3 radiance, const Image& map);

  bool uniform() const { return levels_.empty(); }
  /// What arrives along unit direction `d` (the finest texels, bilinear).
  Vec3 radiance(Vec3 d) const;
  /// The mean radiance over a cone of half-angle `radius` radians around `d`.
  Vec3 average(Vec3 d, float radius) const;
  /// The irradiance on an open surface of unit normal `n`.
  Vec3 irradiance(Vec3 n) const;

 private:
  struct Level {
    int width = 0, height = 0;
    std::vector<Vec3> texels;
  };
  Vec3 lookup(const Level& level, Vec3 d) const;

  Vec3 scale_;
  std::vector<Level> levels_;  // finest first; empty for a uniform sky
  Vec3 sh_[9];                 // radiance projected on the real spherical harmonics, l <= 2
};

}  // namespace penumbra::lights
