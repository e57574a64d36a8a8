#pragma once
// Points on a light for Monte Carlo estimators. A light sample is a point on the emitter and the
// geometric factor g such that emission * g is an unbiased estimate of the light's unoccluded
// irradiance at (x, n) when the point is visible (uniform sampling by area or length). Lights
// do not trace rays: the integrator decides visibility.

#include <cmath>

#include "patched_light.h"
#include "penumbra/light.h"

namespace penumbra::lights {

struct LightSample {
  Vec3 point;
  float geometry = 0;  ///< 0 when the point is behind x's horizon or x is behind the light
};

/// Rect light at parameters (s, t) in [0,1)^2: g = area * cos_x * cos_light / r^2.
inline LightSample sample_rect(const RectLight& light, Vec3 x, Vec3 n, float s, float t) {
  LightSample ls;
  ls.point = light.corner + light.edge_u * s + light.edge_v * t;
  Vec3 d = ls.point - x;
  float r2 = dot(d, d);
  Vec3 area_normal = cross(light.edge_u, light.edge_v);  // length = area
  float cos_x = dot(n, d);                               // * r
  float cos_l_area = -dot(area_normal, d);               // * r * area
  if (cos_x > 0 && cos_l_area > 0 && r2 > 0) ls.geometry = cos_x * cos_l_area / (r2 * r2);
  return ls;
}

/// Linear light at parameter u in [0,1): g = length * cos_x / r^2.
inline LightSample sample_linear(const LinearLight& light, Vec3 x, Vec3 n, float u) {
  LightSample ls;
  Vec3 ab = light.b - light.a;
  ls.point = light.a + ab * u;
  Vec3 d = ls.point - x;
  float r2 = dot(d, d);
  float cos_x = dot(n, d);  // * r
  if (cos_x > 0 && r2 > 0) ls.geometry = length(ab) * cos_x / (r2 * std::sqrt(r2));
  return ls;
}

/// Polygon light at (u, v) in [0,1)^2, uniform by area through the patched parameterisation
/// (t = u around the boundary, s = sqrt(v) out from the centroid): g = area * cos_x * cos_light
/// / r^2.
inline LightSample sample_polygon(const PatchedLight& light, float area, Vec3 x, Vec3 n, float u,
                                  float v) {
  LightSample ls;
  ls.point = light.point(std::sqrt(double(v)), double(u));
  Vec3 d = ls.point - x;
  float r2 = dot(d, d);
  float cos_x = dot(n, d);                // * r
  float cos_l = -dot(light.normal(), d);  // * r
  if (cos_x > 0 && cos_l > 0 && r2 > 0) ls.geometry = area * cos_x * cos_l / (r2 * r2);
  return ls;
}

/// The emission that multiplies LightSample::geometry.
inline Vec3 emission(const Light& light) {
  if (auto* r = std::get_if<RectLight>(&light)) return r->radiance;
  if (auto* p = std::get_if<PolygonLight>(&light)) return p->radiance;
  return std::get<LinearLight>(light).intensity;
}

/// Samples any light from a 2-D point in [0,1)^2 (lines use only u).
class LightSampler {
 public:
  explicit LightSampler(const Light& light)
      : light_(&light), patched_(light), emission_(lights::emission(light)) {
    if (auto* p = std::get_if<PolygonLight>(&light)) area_ = p->area();
  }
  bool two_dimensional() const { return !std::holds_alternative<LinearLight>(*light_); }
  Vec3 emission() const { return emission_; }
  LightSample sample(Vec3 x, Vec3 n, float u, float v) const {
    if (auto* r = std::get_if<RectLight>(light_)) return sample_rect(*r, x, n, u, v);
    if (auto* l = std::get_if<LinearLight>(light_)) return sample_linear(*l, x, n, u);
    return sample_polygon(patched_, area_, x, n, u, v);
  }

 private:
  const Light* light_;
  PatchedLight patched_;
  Vec3 emission_;
  float area_ = 0;
};

}  // namespace penumbra::lights
