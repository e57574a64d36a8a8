// A shading point's specular lobe (glossy_lobe.h).

#include "glossy_lobe.h"

#include <algorithm>
#include <cmath>

namespace penumbra::shading {

GlossyLobe::GlossyLobe(Vec3 n, Vec3 to_viewer, float roughness, Vec3 f0)
    : frame_(lights::to_d(n), lights::to_d(to_viewer)),
      ggx_(std::pow(std::clamp(double(roughness), kLtcMinRoughness, 1.0), 2)),
      f0_(f0),
      ltc_(lights::to_d(n), lights::to_d(to_viewer), roughness) {
  const double cos_view = std::max(1e-4, lights::ddot(frame_.normal, lights::to_d(to_viewer)));
  wo_ = {std::sqrt(1 - cos_view * cos_view), 0, cos_view};
  const double e = std::max(1e-3, ltc_.magnitude());
  for (int c = 0; c < 3; ++c) {
    compensation_[c] = float(1 + f0[c] * (1 / e - 1));
    weight_[c] = float(ltc_.albedo(f0[c])) * compensation_[c];
  }
}

Vec3 GlossyLobe::brdf(Vec3 direction) const {
  const D3 wi = frame_.local(lights::to_d(direction));
  if (wi.z <= 0) return {};
  const double f = ggx_.eval_cos(wo_, wi) / wi.z;
  const D3 h = lights::add(wo_, wi);
  const double weight = schlick_weight(std::max(0.0, lights::ddot(wo_, h) / lights::dlen(h)));
  Vec3 out;
  for (int c = 0; c < 3; ++c)
    out[c] = float(f * (f0_[c] + (1 - f0_[c]) * weight)) * compensation_[c];
  return out;
}

Vec3 GlossyLobe::sample(double u1, double u2) const {
  const D3 w = frame_.world(ggx_.sample(wo_, u1, u2));
  return {float(w.x), float(w.y), float(w.z)};
}

double GlossyLobe::pdf(Vec3 direction) const {
  return ggx_.pdf(wo_, frame_.local(lights::to_d(direction)));
}

}  // namespace penumbra::shading
