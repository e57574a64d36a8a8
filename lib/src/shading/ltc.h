#pragma once
// Linearly transformed cosines (Heitz, Dupuy, Hill and Neubelt, "Real-Time Polygonal-Light
// Shading with Linearly Transformed Cosines", SIGGRAPH 2016): the GGX lobe of ggx.h, for one
// roughness and one view angle, is approximated by a clamped cosine seen through a 3x3 matrix.
// Integrating that over a polygon is Lambert's contour integral of the polygon transformed by the
// inverse matrix: the specular light of a polygonal light, or of one patch of it, is a closed
// form like its diffuse light (form_factor.h).
//
// The matrices come from Penumbra's own fit (fit_ltc_main.cpp, `penumbra-fit-ltc`), tabulated
// over roughness and view angle in ltc_table.inc with each entry's error; docs/ALGORITHM.md,
// "Glossy reflection", has how it was fitted and how well it holds.

#include "../lights/form_factor.h"
#include "ggx.h"
#include "penumbra/math.h"

namespace penumbra::shading {

using lights::D3;

/// One fitted lobe: the inverse matrix [[a, 0, b], [0, 1, 0], [c, 0, d]] (in the frame whose x
/// is the view direction's tangent and z the normal; scaled so its middle entry is 1, which the
/// cosine's integral does not see), the lobe's magnitude (its directional albedo with F = 1),
/// its Fresnel part (the albedo weighted by Schlick's (1 - wo.h)^5), and the fit's L1 error
/// (the integral of |lobe - fit| over the sphere, of the normalised lobe: it bounds the error of
/// any region's integral, as a share of the whole lobe's).
struct LtcEntry {
  float a, b, c, d;
  float magnitude, fresnel;
  float error;
};

/// The table's size a side, and its rows: roughness r_i = kLtcMinRoughness + (1 -
/// kLtcMinRoughness) * i / (kLtcSize - 1) (alpha = r^2); columns: x_j = sqrt(1 - cos(theta_view))
/// = j / (kLtcSize - 1).
constexpr int kLtcSize = 64;
constexpr double kLtcMinRoughness = 0.05;
/// The view angle of column j: no view is fitted at the exact horizon.
double ltc_view_cosine(int j);
double ltc_roughness(int i);
/// The committed table's entry (i, j).
const LtcEntry& ltc_entry(int roughness_index, int view_index);

/// The GGX lobe of one shading point as a linearly transformed cosine.
class LtcLobe {
 public:
  LtcLobe() = default;
  /// n: the unit normal; wo: the unit direction to the viewer (taken as just above the surface
  /// when it is not); roughness: clamped to [kLtcMinRoughness, 1].
  LtcLobe(D3 n, D3 wo, double roughness);

  /// The share of the normalised lobe the polygon's directions carry, in [0, 1]: vertices
  /// relative to the shading point, either winding, at most kMaxFormFactorVertices - 1.
  double polygon(const D3* rel, int count) const;
  /// The normalised lobe's density per solid angle at the unit direction w.
  double density(D3 w) const;
  /// The directional albedo for Schlick's F0: F0 * magnitude + (1 - F0) * fresnel.
  double albedo(double f0) const { return f0 * magnitude_ + (1 - f0) * fresnel_; }
  double magnitude() const { return magnitude_; }

 private:
  double m_[3][3] = {};  // world direction -> the cosine's space
  double det_ = 0;       // |det m_|
  D3 normal_{0, 0, 1};
  double upper_ = 1;  // the fitted cosine's share above the surface
  double magnitude_ = 0, fresnel_ = 0;
};

}  // namespace penumbra::shading
