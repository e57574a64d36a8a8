#pragma once
// Lights are plain descriptions: where they are and how much they emit. They never trace rays;
// the closed forms of their unoccluded illumination are in irradiance.h. Each type's behaviour
// (checks, closed form, patches, sampling, scene-file spelling) is in one file of lib/src/lights/.

#include <string>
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
  /// Camera and mirror rays see its front, at its radiance (off: it only lights the scene).
  bool visible = false;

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

/// A planar convex polygon area light (a triangle when it has three vertices), 3 to
/// kMaxVertices vertices. It emits uniform radiance from one side only, the side its vertices
/// wind counter-clockwise around: toward cross(v1 - v0, v2 - v0).
struct PolygonLight {
  static constexpr size_t kMaxVertices = 16;
  std::vector<Vec3> vertices;
  Vec3 radiance{1, 1, 1};
  /// Camera and mirror rays see its front, at its radiance (off: it only lights the scene).
  bool visible = false;

  /// Unit normal of the emitting side (Newell's method, robust to near-collinear vertices).
  Vec3 normal() const;
  float area() const;
  /// The area centroid.
  Vec3 centroid() const;
};

/// Any light Penumbra renders. This list is the registration of light types: docs/DESIGN.md,
/// "How to add a light type".
using Light = std::variant<RectLight, LinearLight, PolygonLight>;

/// "rect", "linear", "triangle" (a three-vertex polygon) or "polygon".
const char* light_type_name(const Light& light);

/// Whether camera and mirror rays see the light (its `visible`; a line has no area to see).
bool light_is_visible(const Light& light);

/// What makes `light` unusable, or empty when nothing does: a zero-area or zero-length light,
/// non-finite coordinates or emission, negative emission, a polygon that is not planar, not
/// convex, or has too few or too many vertices.
std::string light_defect(const Light& light);

/// One defining or derived value of a light, for reports: a number ("area"), a point or colour
/// ("a", "radiance": one vector), or a list of points ("vertices").
struct LightProperty {
  std::string name;
  std::vector<Vec3> vectors;
  bool is_list = false;  ///< a list of points, however many
  double number = 0;     ///< the value when `vectors` is empty
};

/// The values that define `light` (as the scene format names them where it can) and its size.
std::vector<LightProperty> describe_light(const Light& light);

}  // namespace penumbra
