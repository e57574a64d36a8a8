#pragma once
// The GGX (Trowbridge-Reitz) microfacet reflection lobe, isotropic, in a local frame whose z is
// the surface normal: the distribution of normals, Smith's height-correlated masking-shadowing,
// and sampling of the visible normals (Heitz 2018, "Sampling the GGX Distribution of Visible
// Normals"). Fresnel is left out (F = 1): it multiplies what these give (ltc.h says how).
//
// This is the reference the linearly transformed cosines (ltc.h) are fitted to and tested
// against, and what the brute-force integrator samples.

#include "../lights/form_factor.h"

namespace penumbra::shading {

using lights::D3;

class Ggx {
 public:
  /// alpha = roughness^2 (glTF's perceptual roughness squared), > 0.
  explicit Ggx(double alpha) : alpha_(alpha), alpha2_(alpha * alpha) {}
  double alpha() const { return alpha_; }

  /// The distribution of normals D(h), h a unit vector with h.z > 0.
  double distribution(D3 h) const;
  /// Smith's Lambda(w): G1(w) = 1 / (1 + Lambda(w)).
  double lambda(D3 w) const;
  /// The lobe times the cosine at the light: f(wo, wi) * wi.z with F = 1, 0 when either
  /// direction is below the horizon. f = D * G2 / (4 wo.z wi.z), G2 height-correlated.
  double eval_cos(D3 wo, D3 wi) const;
  /// A direction wi reflected about a normal drawn from the normals wo sees, (u1, u2) in
  /// [0, 1)^2; it may point below the horizon (its eval_cos is then 0).
  D3 sample(D3 wo, double u1, double u2) const;
  /// The density of sample() (per solid angle) at wi.
  double pdf(D3 wo, D3 wi) const;

 private:
  double alpha_, alpha2_;
};

/// The local frame of a view: z the unit normal n, x (`tangent`) the direction of the view wo
/// along the surface (any, when looking straight down), y = z x x. The lobe's tables and
/// samples are in this frame, the view in its xz-plane.
struct ViewFrame {
  D3 tangent, bitangent, normal;
  ViewFrame(D3 n, D3 wo);
  /// A world direction in the frame.
  D3 local(D3 w) const {
    return {lights::ddot(w, tangent), lights::ddot(w, bitangent), lights::ddot(w, normal)};
  }
  /// A direction in the frame, in the world.
  D3 world(D3 l) const {
    return lights::add(lights::add(lights::scale(tangent, l.x), lights::scale(bitangent, l.y)),
                       lights::scale(normal, l.z));
  }
};

/// Schlick's Fresnel weight (1 - cos)^5: F = F0 + (1 - F0) * weight.
inline double schlick_weight(double cos_theta) {
  const double m = 1 - cos_theta;
  return m * m * m * m * m;
}

}  // namespace penumbra::shading
