#pragma once
// A light as the adaptive integrator sees it: a function over its parameter domain, [0,1]^2 for
// a rect (corner + s*edge_u + t*edge_v), [0,1] for a line (a + s*(b-a)), whose patches have
// closed-form unoccluded factors, and which can be split so a point sees the halves evenly.
// No rays here: the integrator decides visibility.

#include "penumbra/irradiance.h"
#include "penumbra/light.h"

namespace penumbra::lights {

/// A rectangle of the parameter domain (lines ignore t).
struct ParamRect {
  double s0 = 0, s1 = 1, t0 = 0, t1 = 1;
};

class PatchedLight {
 public:
  explicit PatchedLight(const Light& light);

  bool is_rect() const { return rect_ != nullptr; }
  /// The emitting side's unit normal (rects).
  Vec3 normal() const { return normal_; }
  /// The point of the light at parameters (s, t).
  Vec3 point(double s, double t) const;
  /// The unoccluded factor of a patch at (x, n): form factor for rects, the line integral G
  /// for lines. Irradiance = factor * irradiance_scale().
  double factor(Vec3 x, Vec3 n, const ParamRect& p) const;
  /// Converts a factor to RGB irradiance: pi * radiance (rects) or intensity (lines).
  Vec3 irradiance_scale() const { return scale_; }
  /// How big the whole light looks from (x, n), dimensionless: the form factor for rects, the
  /// subtended angle over pi for lines. Drives the illumination threshold.
  double apparent_size(Vec3 x, Vec3 n) const;
  /// World lengths of the parameter directions (for splitting along the longer side).
  double length_s() const { return length_s_; }
  double length_t() const { return length_t_; }
  /// Where to split [lo, hi] of `patch` along s (axis 0) or t (axis 1) so that (x, n) sees the
  /// halves evenly: equal angle for lines, equal form factor for rects. Falls back to the
  /// midpoint where x sees none of the patch.
  double even_split(Vec3 x, Vec3 n, const ParamRect& patch, int axis) const;

 private:
  const RectLight* rect_ = nullptr;
  const LinearLight* line_ = nullptr;
  Vec3 scale_, normal_;
  double length_s_ = 0, length_t_ = 0;
};

}  // namespace penumbra::lights
