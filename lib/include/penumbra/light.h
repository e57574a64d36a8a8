#pragma once
// Lights are plain descriptions: where they are and how much they emit. They never trace rays;
// the closed forms of their unoccluded illumination live in irradiance.h, their sampling in the
// integrator.

#include <variant>
#include <vector>

#include "penumbra/math.h"

namespace penumbra {

/// A parallelogram area light: corner + s*edge_u + t*edge_v for s,t in [0,1]. It emits uniform
/// radiance `radiance` (W/(m^2 sr), RGB) from one side only, toward cross(edge_u, edge_v).
struct RectLight {
  Vec3 corner;
  Vec3 edge_u;
  Vec3 edge_v;
  Vec3 radiance{1, 1, 1};

  Vec3 normal() const { return normalize(cross(edge_u, edge_v)); }
  float area() const { return length(cross(edge_u, edge_v)); }
  /// The four vertices in the order whose winding makes normal() the front side.
  std::vector<Vec3> vertices() const {
    return {corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v};
  }
};

/// A linear light: a segment a->b of isotropic point emitters with `intensity` per unit length
/// (W/(sr m), RGB). It has no thickness and is invisible to camera rays.
struct LinearLight {
  Vec3 a;
  Vec3 b;
  Vec3 intensity{1, 1, 1};

  float length() const { return penumbra::length(b - a); }
};

/// Any light Penumbra renders.
using Light = std::variant<RectLight, LinearLight>;

/// "rect" or "linear".
const char* light_type_name(const Light& light);

}  // namespace penumbra
