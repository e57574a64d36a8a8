#pragma once
// Closed forms of the unoccluded illumination of a point x with unit normal n (docs/DESIGN.md
// §2.1). The adaptive integrator only estimates visibility; everything else comes from these.
//
// Polygon lights: the polygon is clipped to the hemisphere above x, then Lambert's contour
// formula gives the point-to-polygon form factor F (dimensionless); irradiance = pi * Le * F.
//
// Linear lights use the isotropic line-emitter model: a segment of point emitters of intensity I
// per unit length, E = I * integral of cos(theta_x) / r^2 along the segment (clipped to the
// hemisphere). The Monte Carlo estimators of the integrators integrate exactly this model.

#include <vector>

#include "penumbra/light.h"
#include "penumbra/math.h"

namespace penumbra {

/// Form factor from the point (x, n) to the planar polygon `vertices` (at most 63; any winding:
/// the polygon is two-sided here, callers cull the back face). Horizon-clipped. In [0, 1].
double polygon_form_factor(Vec3 x, Vec3 n, const std::vector<Vec3>& vertices);

/// Form factor of the front side of a rect light seen from (x, n); 0 when x is behind it.
double rect_form_factor(const RectLight& light, Vec3 x, Vec3 n);

/// Form factor of the parallelogram patch corner + [s0,s1]*edge_u + [t0,t1]*edge_v of `light`.
double rect_patch_form_factor(const RectLight& light, Vec3 x, Vec3 n, double s0, double s1,
                              double t0, double t1);

/// Unoccluded irradiance (RGB) of a rect light at (x, n): pi * radiance * form factor.
Vec3 rect_irradiance(const RectLight& light, Vec3 x, Vec3 n);

/// Form factor of the front side of a polygon light seen from (x, n); 0 when x is behind it.
double polygon_light_form_factor(const PolygonLight& light, Vec3 x, Vec3 n);

/// Unoccluded irradiance (RGB) of a polygon light at (x, n).
Vec3 polygon_irradiance(const PolygonLight& light, Vec3 x, Vec3 n);

/// Geometric factor G of the sub-segment [u0,u1] (parameter along a->b) of a linear light:
/// irradiance = intensity * G, G = integral of cos(theta_x)/r^2 dl, horizon-clipped.
double linear_light_factor(const LinearLight& light, Vec3 x, Vec3 n, double u0 = 0.0,
                           double u1 = 1.0);

/// Unoccluded irradiance (RGB) of a linear light at (x, n).
Vec3 linear_irradiance(const LinearLight& light, Vec3 x, Vec3 n);

/// Unoccluded irradiance of any light.
Vec3 unoccluded_irradiance(const Light& light, Vec3 x, Vec3 n);

}  // namespace penumbra
