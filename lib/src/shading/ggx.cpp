// The GGX lobe (ggx.h).

#include "ggx.h"

#include <algorithm>
#include <cmath>

namespace penumbra::shading {
ViewFrame::ViewFrame(D3 n, D3 wo) : normal(n) {
  D3 t = lights::sub(wo, lights::scale(n, lights::ddot(n, wo)));
  if (lights::dlen(t) < 1e-9) t = std::abs(n.x) < 0.9 ? D3{1, 0, 0} : D3{0, 1, 0};
  tangent = lights::dunit(lights::sub(t, lights::scale(n, lights::ddot(n, t))));
  bitangent = lights::dcross(n, tangent);
}

double Ggx::distribution(D3 h) const {
  if (h.z <= 0) return 0;
  const double c2 = h.z * h.z;
  const double d = c2 * (alpha2_ - 1) + 1;
  return alpha2_ / (kPi * d * d);
}

double Ggx::lambda(D3 w) const {
  const double c2 = w.z * w.z;
  if (c2 <= 0) return 1e30;
  const double tan2 = std::max(0.0, 1 - c2) / c2;
  return 0.5 * (std::sqrt(1 + alpha2_ * tan2) - 1);
}

double Ggx::eval_cos(D3 wo, D3 wi) const {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const D3 h = lights::dunit(lights::add(wo, wi));
  const double g2 = 1 / (1 + lambda(wo) + lambda(wi));
  return distribution(h) * g2 / (4 * wo.z);
}

D3 Ggx::sample(D3 wo, double u1, double u2) const {
  // The view direction in the hemisphere configuration where the lobe is a unit one.
  const D3 vh = lights::dunit({alpha_ * wo.x, alpha_ * wo.y, wo.z});
  const double lensq = vh.x * vh.x + vh.y * vh.y;
  const D3 t1 = lensq > 0 ? lights::scale(D3{-vh.y, vh.x, 0}, 1 / std::sqrt(lensq)) : D3{1, 0, 0};
  const D3 t2 = lights::dcross(vh, t1);
  // A point on the projected disk, its lower half squeezed by how much of it wo sees.
  const double r = std::sqrt(u1), phi = 2 * kPi * u2;
  const double p1 = r * std::cos(phi);
  const double s = 0.5 * (1 + vh.z);
  const double p2 = (1 - s) * std::sqrt(std::max(0.0, 1 - p1 * p1)) + s * r * std::sin(phi);
  const double p3 = std::sqrt(std::max(0.0, 1 - p1 * p1 - p2 * p2));
  const D3 nh =
      lights::add(lights::add(lights::scale(t1, p1), lights::scale(t2, p2)), lights::scale(vh, p3));
  const D3 m = lights::dunit({alpha_ * nh.x, alpha_ * nh.y, std::max(0.0, nh.z)});
  return lights::sub(lights::scale(m, 2 * lights::ddot(wo, m)), wo);
}

double Ggx::pdf(D3 wo, D3 wi) const {
  if (wo.z <= 0) return 0;
  const D3 h = lights::dunit(lights::add(wo, wi));
  if (lights::ddot(wo, h) <= 0) return 0;
  // D_wo(h) / (4 wo.h) with D_wo(h) = G1(wo) (wo.h) D(h) / wo.z.
  return distribution(h) / ((1 + lambda(wo)) * 4 * wo.z);
}

}  // namespace penumbra::shading
