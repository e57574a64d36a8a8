#pragma once
// A light as the adaptive integrator sees it: a function over its parameter domain whose
// patches have closed-form unoccluded factors, and which can be split so a point sees the
// halves evenly. No rays here: the integrator decides visibility.
//
// Parameter domains:
//  - rect: [0,1]^2, corner + s*edge_u + t*edge_v; a patch is a parallelogram.
//  - polygon (and triangle): [0,1]^2, radial s from the centroid c to the boundary and t around
//    the boundary, point = c + s * (q(t) - c). t is spread over the edges by the areas of their
//    fan triangles, so the area density is uniform in t (and 2 * area * s in s). A patch is
//    exactly a polygon: two radial edges and two scaled copies of the boundary between them.
//  - line: [0,1], a + s*(b-a) (t is ignored).

#include <array>
#include <vector>

#include "penumbra/irradiance.h"
#include "penumbra/light.h"

namespace penumbra::lights {

/// A rectangle of the parameter domain (lines ignore t).
struct ParamRect {
  double s0 = 0, s1 = 1, t0 = 0, t1 = 1;
};

class PatchedLight {
 public:
  /// Refers to `light`, which must outlive it.
  explicit PatchedLight(const Light& light);

  /// Rects and polygons: two parameters; lines: one.
  bool is_area() const { return rect_ != nullptr || polygon_ != nullptr; }
  /// The point of the light at parameters (s, t).
  Vec3 point(double s, double t) const;
  /// The same light point always has the same parameters: a polygon's centre (s = 0) and its
  /// seam (t = 1, which is t = 0) would otherwise be sampled twice.
  std::array<double, 2> canonical(double s, double t) const;
  /// The unoccluded factor of a patch at (x, n): form factor for areas, the line integral G
  /// for lines. Irradiance = factor * irradiance_scale().
  double factor(Vec3 x, Vec3 n, const ParamRect& p) const;
  /// Converts a factor to RGB irradiance: pi * radiance (areas) or intensity (lines).
  Vec3 irradiance_scale() const { return scale_; }
  /// How big the whole light looks from (x, n), dimensionless: the form factor for areas, the
  /// subtended angle over pi for lines. Drives the illumination threshold.
  double apparent_size(Vec3 x, Vec3 n) const;
  /// World length of a patch along parameter axis 0 (s) or 1 (t), for splitting the longer way.
  double extent(const ParamRect& p, int axis) const;
  /// Area of a patch (areas), and the light's normal: for the small-patch approximation.
  double patch_area(const ParamRect& p) const;
  Vec3 normal() const { return normal_; }
  /// Where to split [lo, hi] of `patch` along s (axis 0) or t (axis 1) so that (x, n) sees the
  /// halves evenly: equal angle for lines, equal form factor for areas. Falls back to the
  /// midpoint where x sees none of the patch.
  double even_split(Vec3 x, Vec3 n, const ParamRect& patch, int axis) const;

 private:
  // The patch's outline (areas).
  void outline(const ParamRect& p, std::vector<Vec3>& out) const;
  Vec3 boundary(double t) const;  // polygons: q(t)

  const RectLight* rect_ = nullptr;
  const LinearLight* line_ = nullptr;
  const PolygonLight* polygon_ = nullptr;
  Vec3 scale_, normal_;
  double length_s_ = 0, length_t_ = 0;  // rect: edge lengths; polygon: mean radius, perimeter
  double area_ = 0;
  Vec3 centre_;
  std::vector<double> edge_t_;  // polygons: t at each vertex, 0 .. 1
};

}  // namespace penumbra::lights
