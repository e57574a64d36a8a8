// Closed forms of unoccluded illumination (DESIGN.md §2.1). Double precision throughout: these
// are evaluated per patch and their differences matter where patches are small.

#include "penumbra/irradiance.h"

#include <cmath>

namespace penumbra {
namespace {

struct D3 {
  double x, y, z;
};
D3 to_d(Vec3 v) {
  return {v.x, v.y, v.z};
}
D3 sub(D3 a, D3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
D3 add(D3 a, D3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
D3 scale(D3 a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}
double ddot(D3 a, D3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
D3 dcross(D3 a, D3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double dlen(D3 a) {
  return std::sqrt(ddot(a, a));
}

// Lambert's contour integral over a polygon given relative to x (x at the origin), already
// clipped to the upper hemisphere of n. Returns the signed sum; |sum| / (2 pi) is the form factor.
double contour_sum(const D3* v, int count, D3 n) {
  double sum = 0;
  for (int i = 0; i < count; ++i) {
    D3 a = v[i], b = v[(i + 1) % count];
    double la = dlen(a), lb = dlen(b);
    if (la <= 0 || lb <= 0) continue;
    a = scale(a, 1 / la);
    b = scale(b, 1 / lb);
    D3 c = dcross(a, b);
    double s = dlen(c);
    if (s <= 0) continue;
    // atan2 keeps the angle accurate for tiny edges, where acos loses all digits.
    double theta = std::atan2(s, ddot(a, b));
    sum += theta * ddot(n, c) / s;
  }
  return sum;
}

// Sutherland-Hodgman clip of the polygon (relative to x) against the plane dot(p, n) >= 0.
// Writes at most count+1 vertices to out.
int clip_to_hemisphere(const D3* in, int count, D3 n, D3* out) {
  int m = 0;
  for (int i = 0; i < count; ++i) {
    D3 a = in[i], b = in[(i + 1) % count];
    double da = ddot(a, n), db = ddot(b, n);
    if (da >= 0) out[m++] = a;
    if ((da >= 0) != (db >= 0)) {
      double t = da / (da - db);
      out[m++] = add(a, scale(sub(b, a), t));
    }
  }
  return m;
}

constexpr int kMaxPolygon = 63;

double form_factor_relative(const D3* rel, int count, D3 n) {
  D3 clipped[kMaxPolygon + 1];
  int m = clip_to_hemisphere(rel, count, n, clipped);
  if (m < 3) return 0;
  return std::fabs(contour_sum(clipped, m, n)) / (2 * kPi);
}

// Whether x sees the emitting (front) side of a rect light.
bool sees_front(const RectLight& light, Vec3 x) {
  return dot(x - light.corner, cross(light.edge_u, light.edge_v)) > 0;
}

}  // namespace

double polygon_form_factor(Vec3 x, Vec3 n, const std::vector<Vec3>& vertices) {
  if (vertices.size() < 3 || vertices.size() > size_t(kMaxPolygon)) return 0;
  D3 rel[kMaxPolygon];
  D3 dx = to_d(x);
  for (size_t i = 0; i < vertices.size(); ++i) rel[i] = sub(to_d(vertices[i]), dx);
  return form_factor_relative(rel, int(vertices.size()), to_d(n));
}

double rect_patch_form_factor(const RectLight& light, Vec3 x, Vec3 n, double s0, double s1,
                              double t0, double t1) {
  if (!sees_front(light, x)) return 0;
  D3 c = sub(to_d(light.corner), to_d(x)), eu = to_d(light.edge_u), ev = to_d(light.edge_v);
  D3 rel[4] = {add(c, add(scale(eu, s0), scale(ev, t0))), add(c, add(scale(eu, s1), scale(ev, t0))),
               add(c, add(scale(eu, s1), scale(ev, t1))),
               add(c, add(scale(eu, s0), scale(ev, t1)))};
  return form_factor_relative(rel, 4, to_d(n));
}

double rect_form_factor(const RectLight& light, Vec3 x, Vec3 n) {
  return rect_patch_form_factor(light, x, n, 0, 1, 0, 1);
}

Vec3 rect_irradiance(const RectLight& light, Vec3 x, Vec3 n) {
  return light.radiance * float(kPi * rect_form_factor(light, x, n));
}

double polygon_light_form_factor(const PolygonLight& light, Vec3 x, Vec3 n) {
  if (light.vertices.size() < 3 || dot(x - light.vertices[0], light.normal()) <= 0) return 0;
  return polygon_form_factor(x, n, light.vertices);
}

Vec3 polygon_irradiance(const PolygonLight& light, Vec3 x, Vec3 n) {
  return light.radiance * float(kPi * polygon_light_form_factor(light, x, n));
}

double linear_light_factor(const LinearLight& light, Vec3 x, Vec3 n, double u0, double u1) {
  D3 a = to_d(light.a), ab = sub(to_d(light.b), a), dn = to_d(n);
  double len = dlen(ab);
  if (len <= 0 || u1 <= u0) return 0;
  D3 T = scale(ab, 1 / len);
  D3 xa = sub(to_d(x), a);
  double t_x = ddot(xa, T);               // x's coordinate along the axis, from a
  D3 foot_to_x = sub(xa, scale(T, t_x));  // x - P0
  double d2 = ddot(foot_to_x, foot_to_x);
  // A point on the line itself sees an infinite irradiance; clamp the distance so it stays
  // finite (such points are inside the emitter and never shaded in practice).
  double d2_min = 1e-12 * len * len;
  if (d2 < d2_min) d2 = d2_min;
  double A = -ddot(dn, foot_to_x);                  // n . (P0 - x)
  double B = ddot(dn, T);                           // n . T
  double lo = u0 * len - t_x, hi = u1 * len - t_x;  // t range relative to P0
  // Horizon: keep the part of the segment where A + B t >= 0.
  if (std::fabs(B) < 1e-300) {
    if (A <= 0) return 0;
  } else {
    double t_star = -A / B;
    if (B > 0)
      lo = std::max(lo, t_star);
    else
      hi = std::min(hi, t_star);
  }
  if (hi <= lo) return 0;
  auto primitive = [&](double t) {
    double r = std::sqrt(d2 + t * t);
    return A * t / (d2 * r) - B / r;
  };
  return std::max(0.0, primitive(hi) - primitive(lo));
}

Vec3 linear_irradiance(const LinearLight& light, Vec3 x, Vec3 n) {
  return light.intensity * float(linear_light_factor(light, x, n));
}

Vec3 unoccluded_irradiance(const Light& light, Vec3 x, Vec3 n) {
  if (auto* r = std::get_if<RectLight>(&light)) return rect_irradiance(*r, x, n);
  if (auto* p = std::get_if<PolygonLight>(&light)) return polygon_irradiance(*p, x, n);
  return linear_irradiance(std::get<LinearLight>(light), x, n);
}

}  // namespace penumbra
