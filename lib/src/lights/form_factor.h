#pragma once
// Lambert's contour integral, shared by every polygonal light (rect.cpp, polygon.cpp). Double
// precision throughout: form factors are evaluated per patch and their differences matter where
// patches are small.

#include "penumbra/math.h"

namespace penumbra::lights {

/// A double-precision vector: the closed forms' working type.
struct D3 {
  double x, y, z;
};
inline D3 to_d(Vec3 v) {
  return {v.x, v.y, v.z};
}
inline D3 sub(D3 a, D3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline D3 add(D3 a, D3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline D3 scale(D3 a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}
inline double ddot(D3 a, D3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline D3 dcross(D3 a, D3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double dlen(D3 a) {
  return std::sqrt(ddot(a, a));
}
/// a scaled to unit length (a zero vector stays zero).
inline D3 dunit(D3 a) {
  const double l = dlen(a);
  return l > 0 ? scale(a, 1 / l) : a;
}

/// The most vertices a polygon given to the form factor may have.
constexpr int kMaxFormFactorVertices = 63;

/// Form factor of the polygon `rel` (vertices relative to the point, which is at the origin;
/// either winding) seen from a point with unit normal n, clipped to its upper hemisphere.
double form_factor_relative(const D3* rel, int count, D3 n);

/// Sutherland-Hodgman clip of the polygon `in` (relative to the point) to the half-space
/// dot(p, n) >= 0; writes at most count + 1 vertices to out and returns how many.
int clip_to_hemisphere(const D3* in, int count, D3 n, D3* out);

/// Lambert's contour sum, signed, of a polygon wholly on the upper side of n (no clip), each
/// vertex's direction normalised once: polygons of one light's plane, wound alike, add up, and
/// |sum| / (2 pi) is their form factor (exact_visibility.h's pieces).
double contour_sum_above(const D3* rel, int count, D3 n);

}  // namespace penumbra::lights
