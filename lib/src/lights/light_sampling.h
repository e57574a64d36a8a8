#pragma once
// Points on a light for Monte Carlo estimators. A light sample is a point on the emitter and the
// geometric factor g such that emission * g is an unbiased estimate of the light's unoccluded
// irradiance at (x, n) when the point is visible (uniform sampling by area or length). Lights
// do not trace rays: the integrator decides visibility.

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

/// The emission that multiplies LightSample::geometry.
inline Vec3 emission(const Light& light) {
  if (auto* r = std::get_if<RectLight>(&light)) return r->radiance;
  return std::get<LinearLight>(light).intensity;
}

}  // namespace penumbra::lights
