#pragma once
// A shading point's specular lobe, as the integrators use it: GGX (ggx.h) with Schlick's Fresnel
// and an energy compensation, evaluated exactly for sampled directions (brute force) and as a
// linearly transformed cosine (ltc.h) for closed forms over lights and patches (adaptive, ratio).
//
// Energy compensation: single-scattering GGX loses the light that bounces between microfacets,
// up to 60% at roughness 1. The lobe is scaled by 1 + F0 (1 / E - 1), E its directional albedo
// with F = 1 (Turquin 2019, "Practical multiple scattering compensation for microfacet
// models"), which restores a white furnace for a white metal.

#include "ggx.h"
#include "ltc.h"
#include "penumbra/math.h"

namespace penumbra::shading {

class GlossyLobe {
 public:
  /// n: the unit shading normal; to_viewer: the unit direction to the eye (or to what reflects
  /// it); roughness: glTF's perceptual roughness, clamped to [kLtcMinRoughness, 1]; f0: the
  /// Fresnel reflectance at normal incidence, per channel.
  GlossyLobe(Vec3 n, Vec3 to_viewer, float roughness, Vec3 f0);

  /// The BRDF (no cosine), Fresnel and compensation included, toward the unit direction wi.
  Vec3 brdf(Vec3 wi) const;
  /// A direction drawn from the lobe's visible normals (u1, u2 in [0, 1)), and the density per
  /// solid angle of drawing `wi` so: brute force's BSDF samples and their MIS weights. The
  /// direction may point below the surface (brdf() is then 0).
  Vec3 sample(double u1, double u2) const;
  double pdf(Vec3 wi) const;
  /// The LTC's share of the lobe over a polygon of directions (vertices relative to the point).
  double share(const D3* rel, int count) const { return ltc_.polygon(rel, count); }
  /// The LTC's density at the unit direction w (for lines' quadrature).
  double density(D3 w) const { return ltc_.density(w); }
  const LtcLobe& ltc() const { return ltc_; }
  /// What multiplies emission * share: the lobe's directional albedo with Schlick's Fresnel,
  /// compensated (RGB).
  Vec3 weight() const { return weight_; }

 private:
  ViewFrame frame_;
  D3 wo_;  // the view in the frame
  Ggx ggx_;
  Vec3 f0_, compensation_, weight_;
  LtcLobe ltc_;
};

}  // namespace penumbra::shading
