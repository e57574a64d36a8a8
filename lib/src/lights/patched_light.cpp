#include "patched_light.h"

#include <cmath>

namespace penumbra::lights {

PatchedLight::PatchedLight(const Light& light) {
  if ((rect_ = std::get_if<RectLight>(&light))) {
    scale_ = rect_->radiance * float(kPi);
    length_s_ = length(rect_->edge_u);
    length_t_ = length(rect_->edge_v);
    normal_ = rect_->normal();
  } else {
    line_ = &std::get<LinearLight>(light);
    scale_ = line_->intensity;
    length_s_ = line_->length();
  }
}

Vec3 PatchedLight::point(double s, double t) const {
  if (rect_) return rect_->corner + rect_->edge_u * float(s) + rect_->edge_v * float(t);
  return line_->a + (line_->b - line_->a) * float(s);
}

double PatchedLight::factor(Vec3 x, Vec3 n, const ParamRect& p) const {
  if (rect_) return rect_patch_form_factor(*rect_, x, n, p.s0, p.s1, p.t0, p.t1);
  return linear_light_factor(*line_, x, n, p.s0, p.s1);
}

double PatchedLight::apparent_size(Vec3 x, Vec3 n) const {
  if (rect_) return rect_form_factor(*rect_, x, n);
  Vec3 a = normalize(line_->a - x), b = normalize(line_->b - x);
  if (dot(a, n) <= 0 && dot(b, n) <= 0) return 0;
  return std::atan2(double(length(cross(a, b))), double(dot(a, b))) / kPi;
}

double PatchedLight::even_split(Vec3 x, Vec3 n, const ParamRect& patch, int axis) const {
  const double lo = axis == 0 ? patch.s0 : patch.t0, hi = axis == 0 ? patch.s1 : patch.t1;
  const double mid = 0.5 * (lo + hi);
  if (line_) {
    // Equal angle: the split direction bisects the angle the segment subtends at x.
    Vec3 a = normalize(point(lo, 0) - x), b = normalize(point(hi, 0) - x);
    Vec3 bisector = a + b;
    Vec3 ab = point(hi, 0) - point(lo, 0);
    // Intersect the ray x + u*bisector with the segment's line: solve in the plane of x, a, b.
    Vec3 pa = point(lo, 0) - x;
    Vec3 plane = cross(bisector, ab);
    double denom = dot(plane, plane);
    if (!(denom > 1e-30)) return mid;
    // Parameter along the segment where it meets the bisector.
    double w = -double(dot(cross(bisector, pa), plane)) / denom;
    double s = lo + w * (hi - lo);
    return (s > lo && s < hi) ? s : mid;
  }
  // Equal form factor: bisection on the split parameter (the factor is monotone in it).
  const double whole = factor(x, n, patch);
  if (!(whole > 0)) return mid;
  double a = lo, b = hi;
  for (int i = 0; i < 12; ++i) {
    const double m = 0.5 * (a + b);
    ParamRect left = patch;
    (axis == 0 ? left.s1 : left.t1) = m;
    if (factor(x, n, left) < 0.5 * whole)
      a = m;
    else
      b = m;
  }
  return 0.5 * (a + b);
}

}  // namespace penumbra::lights
