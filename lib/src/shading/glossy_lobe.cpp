// A shading point's specular lobe (glossy_lobe.h).

#include "glossy_lobe.h"

#include <algorithm>
#include <cmath>

namespace penumbra::shading {

GlossyLobe::GlossyLobe(Vec3 n, Vec3 to_viewer, float roughness, Vec3 f0)
    : ggx_(std::pow(std::clamp(double(roughness), kLtcMinRoughness, 1.0), 2)),
      f0_(f0),
      ltc_(lights::to_d(n), lights::to_d(to_viewer), roughness) {
  n_ = lights::to_d(n);
  const D3 v = lights::to_d(to_viewer);
  D3 t = lights::sub(v, lights::scale(n_, lights::ddot(n_, v)));
  if (lights::dlen(t) < 1e-9) t = std::abs(n_.x) < 0.9 ? D3{1, 0, 0} : D3{0, 1, 0};
  t = lights::sub(t, lights::scale(n_, lights::ddot(n_, t)));
  t_ = lights::scale(t, 1 / lights::dlen(t));
  b_ = lights::dcross(n_, t_);
  const double cos_view = std::max(1e-4, lights::ddot(n_, v));
  wo_ = {std::sqrt(1 - cos_view * cos_view), 0, cos_view};
  const double e = std::max(1e-3, ltc_.magnitude());
  for (int c = 0; c < 3; ++c) {
    compensation_[c] = float(1 + f0[c] * (1 / e - 1));
    weight_[c] = float(ltc_.albedo(f0[c])) * compensation_[c];
  }
}

Vec3 GlossyLobe::brdf(Vec3 direction) const {
  const D3 w = lights::to_d(direction);
  const D3 wi{lights::ddot(w, t_), lights::ddot(w, b_), lights::ddot(w, n_)};
  if (wi.z <= 0) return {};
  const double f = ggx_.eval_cos(wo_, wi) / wi.z;
  const D3 h = lights::add(wo_, wi);
  const double weight = schlick_weight(std::max(0.0, lights::ddot(wo_, h) / lights::dlen(h)));
  Vec3 out;
  for (int c = 0; c < 3; ++c)
    out[c] = float(f * (f0_[c] + (1 - f0_[c]) * weight)) * compensation_[c];
  return out;
}

}  // namespace penumbra::shading

namespace penumbra::shading {

Vec3 GlossyLobe::sample(double u1, double u2) const {
  const D3 l = ggx_.sample(wo_, u1, u2);
  const D3 w = lights::add(lights::add(lights::scale(t_, l.x), lights::scale(b_, l.y)),
                           lights::scale(n_, l.z));
  return {float(w.x), float(w.y), float(w.z)};
}

double GlossyLobe::pdf(Vec3 direction) const {
  const D3 w = lights::to_d(direction);
  return ggx_.pdf(wo_, {lights::ddot(w, t_), lights::ddot(w, b_), lights::ddot(w, n_)});
}

}  // namespace penumbra::shading
