// Linearly transformed cosines (ltc.h): the table's lookup and the lobe's closed forms.

#include "ltc.h"

#include <algorithm>
#include <cmath>

namespace penumbra::shading {
namespace {

const LtcEntry kTable[kLtcSize * kLtcSize] = {
#include "ltc_table.inc"
};

}  // namespace

double ltc_view_cosine(int j) {
  const double x = double(j) / (kLtcSize - 1);
  return std::max(1 - x * x, std::cos(1.57));
}

double ltc_roughness(int i) {
  return kLtcMinRoughness + (1 - kLtcMinRoughness) * double(i) / (kLtcSize - 1);
}

const LtcEntry& ltc_entry(int roughness_index, int view_index) {
  return kTable[roughness_index * kLtcSize + view_index];
}

LtcLobe::LtcLobe(D3 n, D3 wo, double roughness) {
  const ViewFrame frame(n, wo);
  const D3 t = frame.tangent, b = frame.bitangent;
  const double cos_view = std::clamp(lights::ddot(n, wo), 0.0, 1.0);
  // Bilinear in the table's coordinates.
  const double r = std::clamp(roughness, kLtcMinRoughness, 1.0);
  const double fi = (r - kLtcMinRoughness) / (1 - kLtcMinRoughness) * (kLtcSize - 1);
  const double fj = std::sqrt(1 - cos_view) * (kLtcSize - 1);
  const int i0 = std::min(int(fi), kLtcSize - 2), j0 = std::min(int(fj), kLtcSize - 2);
  const double wi = fi - i0, wj = fj - j0;
  double e[6] = {};
  for (int di = 0; di < 2; ++di)
    for (int dj = 0; dj < 2; ++dj) {
      const LtcEntry& x = ltc_entry(i0 + di, j0 + dj);
      const double w = (di ? wi : 1 - wi) * (dj ? wj : 1 - wj);
      const float v[6] = {x.a, x.b, x.c, x.d, x.magnitude, x.fresnel};
      for (int k = 0; k < 6; ++k) e[k] += w * v[k];
    }
  const double inv[3][3] = {{e[0], 0, e[1]}, {0, 1, 0}, {e[2], 0, e[3]}};
  const D3 rows[3] = {t, b, n};
  for (int i = 0; i < 3; ++i) {
    const D3 m{inv[i][0] * rows[0].x + inv[i][1] * rows[1].x + inv[i][2] * rows[2].x,
               inv[i][0] * rows[0].y + inv[i][1] * rows[1].y + inv[i][2] * rows[2].y,
               inv[i][0] * rows[0].z + inv[i][1] * rows[1].z + inv[i][2] * rows[2].z};
    m_[i][0] = m.x, m_[i][1] = m.y, m_[i][2] = m.z;
  }
  // The frame is orthonormal: the determinant is the inverse matrix's.
  det_ = std::abs(e[0] * e[3] - e[1] * e[2]);
  normal_ = n;
  magnitude_ = e[4];
  fresnel_ = e[5];
  // The fitted cosine puts a little of itself below the surface, where the lobe is zero and
  // polygon() cuts: shares are taken of its part above, so that a light filling the sky gives
  // the lobe's magnitude. The surface's plane becomes the plane of normal m^-T n = (-c, 0, a) /
  // det in the cosine's space, and the clamped cosine's mass on the upper side of a plane
  // through its centre tilted by phi from its axis is (1 + cos phi) / 2.
  const double det = e[0] * e[3] - e[1] * e[2];
  const double cos_tilt = (det > 0 ? 1 : -1) * e[0] / std::max(1e-12, std::hypot(e[0], e[2]));
  upper_ = std::max(1e-6, 0.5 * (1 + cos_tilt));
}

double LtcLobe::polygon(const D3* rel, int count) const {
  // The lobe is zero below the surface; the fitted cosine is not quite: the part of the light
  // below the horizon is cut first.
  D3 above[lights::kMaxFormFactorVertices], q[lights::kMaxFormFactorVertices];
  count = lights::clip_to_hemisphere(rel, std::min(count, lights::kMaxFormFactorVertices - 2),
                                     normal_, above);
  for (int k = 0; k < count; ++k) {
    const D3 v = above[k];
    q[k] = {m_[0][0] * v.x + m_[0][1] * v.y + m_[0][2] * v.z,
            m_[1][0] * v.x + m_[1][1] * v.y + m_[1][2] * v.z,
            m_[2][0] * v.x + m_[2][1] * v.y + m_[2][2] * v.z};
  }
  // In the cosine's space the lobe is the clamped cosine about z: its integral is the form
  // factor.
  return lights::form_factor_relative(q, count, D3{0, 0, 1}) / upper_;
}

double LtcLobe::density(D3 w) const {
  if (lights::ddot(w, normal_) <= 0) return 0;  // below the surface, as polygon() cuts
  const D3 q{m_[0][0] * w.x + m_[0][1] * w.y + m_[0][2] * w.z,
             m_[1][0] * w.x + m_[1][1] * w.y + m_[1][2] * w.z,
             m_[2][0] * w.x + m_[2][1] * w.y + m_[2][2] * w.z};
  const double l = lights::dlen(q);
  if (!(l > 0) || q.z <= 0) return 0;
  // D_o(q / |q|) times the Jacobian |det| / |q|^3.
  return (q.z / l) / kPi * det_ / (l * l * l) / upper_;
}

}  // namespace penumbra::shading
