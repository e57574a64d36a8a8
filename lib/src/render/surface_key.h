#pragma once
// What a camera sample sees, reduced to what anti-aliasing needs to know: the surface it hits
// and, on a mirror, the surface the reflection hits. Two samples with the same key see the same
// smooth piece of surface, so one shading serves both; samples with different keys straddle an
// edge (a silhouette, a crease, a depth step, or an edge seen in a mirror).

#include <cstdint>

#include "penumbra/math.h"

namespace penumbra::renderer {

struct SurfaceKey {
  struct Hit {
    bool valid = false;  ///< false: the ray left the scene (the background)
    uint32_t mesh = 0;
    Vec3 position;
    Vec3 normal;  ///< the geometric normal, facing the ray
  };
  /// The camera ray's hit, and the first mirror reflection's (invalid when there is none).
  Hit primary, reflected;
};

/// Whether two hits lie on one smooth surface: both missed, or the same mesh with normals
/// within 25 degrees and each point near the other's tangent plane (the chord between them
/// leaves the plane by less than 20 degrees; a larger step is an occlusion edge, even on one
/// mesh: the bunny's ear in front of its back).
inline bool same_surface(const SurfaceKey::Hit& a, const SurfaceKey::Hit& b) {
  if (a.valid != b.valid) return false;
  if (!a.valid) return true;
  if (a.mesh != b.mesh || dot(a.normal, b.normal) < 0.906f) return false;  // cos 25 degrees
  const Vec3 chord = b.position - a.position;
  const float limit = 0.342f * length(chord);  // sin 20 degrees
  return std::abs(dot(a.normal, chord)) <= limit && std::abs(dot(b.normal, chord)) <= limit;
}

inline bool same_surface(const SurfaceKey& a, const SurfaceKey& b) {
  return same_surface(a.primary, b.primary) && same_surface(a.reflected, b.reflected);
}

/// How far apart two hits are, for the rare sample that matches none of a pixel's shaded
/// surfaces: it takes the nearest one's colour.
inline float surface_distance(const SurfaceKey& a, const SurfaceKey& b) {
  if (a.primary.valid != b.primary.valid) return INFINITY;
  if (!a.primary.valid) return 0;
  return length(a.primary.position - b.primary.position) +
         (a.primary.mesh != b.primary.mesh ? 1e20f : 0.0f);  // another mesh only as a last resort
}

}  // namespace penumbra::renderer
