#include "patched_light.h"

#include <algorithm>
#include <cmath>

namespace penumbra::lights {

PatchedLight::PatchedLight(const Light& light) {
  if ((rect_ = std::get_if<RectLight>(&light))) {
    scale_ = rect_->radiance * float(kPi);
    length_s_ = length(rect_->edge_u);
    length_t_ = length(rect_->edge_v);
    normal_ = rect_->normal();
    area_ = rect_->area();
  } else if ((polygon_ = std::get_if<PolygonLight>(&light))) {
    scale_ = polygon_->radiance * float(kPi);
    normal_ = polygon_->normal();
    centre_ = polygon_->centroid();
    area_ = polygon_->area();
    const std::vector<Vec3>& v = polygon_->vertices;
    const size_t n = v.size();
    edge_t_.assign(n + 1, 0.0);
    double radius = 0, perimeter = 0;
    for (size_t i = 0; i < n; ++i) {
      const Vec3 a = v[i], b = v[(i + 1) % n];
      const double wedge = 0.5 * double(dot(cross(a - centre_, b - centre_), normal_));
      edge_t_[i + 1] = edge_t_[i] + std::max(0.0, wedge);
      radius += double(length(a - centre_)) / double(n);
      perimeter += double(length(b - a));
    }
    for (double& t : edge_t_) t /= edge_t_[n] > 0 ? edge_t_[n] : 1.0;
    edge_t_[n] = 1.0;
    length_s_ = radius;
    length_t_ = perimeter;
  } else {
    line_ = &std::get<LinearLight>(light);
    scale_ = line_->intensity;
    length_s_ = line_->length();
  }
}

Vec3 PatchedLight::boundary(double t) const {
  const std::vector<Vec3>& v = polygon_->vertices;
  const size_t n = v.size();
  // The edge holding t: edge_t_ is sorted, n <= 16.
  size_t i = size_t(std::upper_bound(edge_t_.begin(), edge_t_.end(), t) - edge_t_.begin());
  i = std::clamp<size_t>(i, 1, n) - 1;
  const double span = edge_t_[i + 1] - edge_t_[i];
  const double w = span > 0 ? (t - edge_t_[i]) / span : 0.0;
  return v[i] + (v[(i + 1) % n] - v[i]) * float(w);
}

Vec3 PatchedLight::point(double s, double t) const {
  if (rect_) return rect_->corner + rect_->edge_u * float(s) + rect_->edge_v * float(t);
  if (polygon_) return centre_ + (boundary(t) - centre_) * float(s);
  return line_->a + (line_->b - line_->a) * float(s);
}

std::array<double, 2> PatchedLight::canonical(double s, double t) const {
  if (polygon_) {
    if (s == 0) return {0, 0};
    if (t == 1) return {s, 0};
  }
  return {s, t};
}

void PatchedLight::outline(const ParamRect& p, std::vector<Vec3>& out) const {
  out.clear();
  if (rect_) {
    out = {point(p.s0, p.t0), point(p.s1, p.t0), point(p.s1, p.t1), point(p.s0, p.t1)};
    return;
  }
  // Outer boundary from t0 to t1 through the vertices between, then the inner one back (a
  // single point, the centre, when s0 = 0). Counter-clockwise like the polygon.
  std::vector<double> ts{p.t0};
  for (double t : edge_t_)
    if (t > p.t0 && t < p.t1) ts.push_back(t);
  ts.push_back(p.t1);
  for (double t : ts) out.push_back(point(p.s1, t));
  if (p.s0 <= 0) {
    out.push_back(centre_);
  } else {
    for (auto it = ts.rbegin(); it != ts.rend(); ++it) out.push_back(point(p.s0, *it));
  }
}

double PatchedLight::factor(Vec3 x, Vec3 n, const ParamRect& p) const {
  if (rect_) return rect_patch_form_factor(*rect_, x, n, p.s0, p.s1, p.t0, p.t1);
  if (polygon_) {
    if (dot(x - centre_, normal_) <= 0) return 0;  // behind the emitting side
    thread_local std::vector<Vec3> poly;
    outline(p, poly);
    return polygon_form_factor(x, n, poly);
  }
  return linear_light_factor(*line_, x, n, p.s0, p.s1);
}

double PatchedLight::apparent_size(Vec3 x, Vec3 n) const {
  if (rect_) return rect_form_factor(*rect_, x, n);
  if (polygon_) return polygon_light_form_factor(*polygon_, x, n);
  Vec3 a = normalize(line_->a - x), b = normalize(line_->b - x);
  if (dot(a, n) <= 0 && dot(b, n) <= 0) return 0;
  return std::atan2(double(length(cross(a, b))), double(dot(a, b))) / kPi;
}

double PatchedLight::extent(const ParamRect& p, int axis) const {
  if (axis == 0) return (p.s1 - p.s0) * length_s_;
  // Around a polygon, the patch is as long as the boundary it spans, scaled to its radius.
  const double radial = polygon_ ? 0.5 * (p.s0 + p.s1) : 1.0;
  return (p.t1 - p.t0) * length_t_ * radial;
}

double PatchedLight::patch_area(const ParamRect& p) const {
  if (polygon_) return area_ * (p.s1 * p.s1 - p.s0 * p.s0) * (p.t1 - p.t0);
  return area_ * (p.s1 - p.s0) * (p.t1 - p.t0);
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
