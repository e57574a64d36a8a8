// Shafts from receivers to a light (shaft.h).

#include "shaft.h"

#include <algorithm>
#include <cmath>

namespace penumbra::integrator {
namespace {

// Boxes grow by this share of the scene's extent (and an absolute floor), so that rounding in the
// planes never pulls the shaft inside a ray.
constexpr float kPad = 1e-5f;

}  // namespace

Shaft::Shaft(const std::vector<const ShadingPoint*>& points, const std::vector<Vec3>& light_hull) {
  Bounds3 receivers, light;
  for (const ShadingPoint* p : points)
    receivers.extend(p->position), receivers.extend(p->shadow_origin);
  for (Vec3 v : light_hull) light.extend(v);
  Bounds3 all = receivers;
  all.extend(light.lo), all.extend(light.hi);
  const float pad = kPad * std::max({max_abs_component(all.lo), max_abs_component(all.hi), 1.0f});
  const Vec3 grow{pad, pad, pad};
  receivers.lo = receivers.lo - grow, receivers.hi = receivers.hi + grow;
  light.lo = light.lo - grow, light.hi = light.hi + grow;
  box_ = receivers;
  box_.extend(light.lo), box_.extend(light.hi);

  // For each pair of axes and each corner of the pair's rectangle: where one box sticks out
  // along the first axis and the other along the second, the plane through both boxes' corner
  // edges (running along the third axis) cuts the box's corner away.
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      for (int sa = 0; sa < 2; ++sa)
        for (int sb = 0; sb < 2; ++sb) {
          auto corner = [&](const Bounds3& box) {
            return std::pair{(sa ? box.hi : box.lo)[a], (sb ? box.hi : box.lo)[b]};
          };
          const auto [la, lb] = corner(light);
          const auto [ra, rb] = corner(receivers);
          const float out_a = sa ? 1.0f : -1.0f, out_b = sb ? 1.0f : -1.0f;
          const bool light_a = (la - ra) * out_a > 0, light_b = (lb - rb) * out_b > 0;
          const bool receivers_a = (ra - la) * out_a > 0, receivers_b = (rb - lb) * out_b > 0;
          if (!((light_a && receivers_b) || (receivers_a && light_b))) continue;
          // The normal is perpendicular to the edge from one corner to the other, outwards.
          float na = rb - lb, nb = la - ra;
          if (na * out_a + nb * out_b < 0) na = -na, nb = -nb;
          const float len = std::hypot(na, nb);
          if (!(len > 0)) continue;
          Vec3 n{0, 0, 0};
          n[a] = na / len, n[b] = nb / len;
          planes_.push_back({n, n[a] * la + n[b] * lb + pad});
        }

  // Receiver culling, only where every receiver sees the whole light above its tangent plane.
  for (const ShadingPoint* p : points) {
    const Vec3 g = p->geometric_normal;
    float lowest = INFINITY;  // the light's lowest height above the plane
    for (Vec3 v : light_hull) lowest = std::min(lowest, dot(g, v - p->position));
    const float offset = dot(g, p->shadow_origin - p->position);
    if (!(lowest > 0) || !(offset > 0)) {
      receivers_.clear();
      break;
    }
    // The ray from the shadow origin to the light stays above half the smaller of the two.
    const float below = dot(g, p->position) + 0.5f * std::min(lowest, offset);
    auto same = std::find_if(receivers_.begin(), receivers_.end(),
                             [&](const Receiver& r) { return r.n == g; });
    if (same == receivers_.end())
      receivers_.push_back({g, below});
    else
      same->below = std::min(same->below, below);
  }
}

bool Shaft::below_receivers(const Vec3* corners, int count) const {
  if (receivers_.empty()) return false;
  for (const Receiver& r : receivers_)
    for (int i = 0; i < count; ++i)
      if (!(dot(r.n, corners[i]) < r.below)) return false;
  return true;
}

bool Shaft::may_overlap(const Bounds3& box) const {
  for (int k = 0; k < 3; ++k)
    if (box.hi[k] < box_.lo[k] || box.lo[k] > box_.hi[k]) return false;
  const Vec3 centre = (box.lo + box.hi) * 0.5f, half = (box.hi - box.lo) * 0.5f;
  for (const Plane& p : planes_) {
    const float nearest =
        dot(p.n, centre) -
        (std::fabs(p.n.x) * half.x + std::fabs(p.n.y) * half.y + std::fabs(p.n.z) * half.z);
    if (nearest > p.d) return false;
  }
  if (!receivers_.empty()) {
    Vec3 corners[8];
    for (int i = 0; i < 8; ++i)
      corners[i] = {i & 1 ? box.hi.x : box.lo.x, i & 2 ? box.hi.y : box.lo.y,
                    i & 4 ? box.hi.z : box.lo.z};
    if (below_receivers(corners, 8)) return false;
  }
  return true;
}

bool Shaft::may_block(Vec3 a, Vec3 b, Vec3 c) const {
  for (int k = 0; k < 3; ++k) {
    if (std::max({a[k], b[k], c[k]}) < box_.lo[k]) return false;
    if (std::min({a[k], b[k], c[k]}) > box_.hi[k]) return false;
  }
  for (const Plane& p : planes_)
    if (dot(p.n, a) > p.d && dot(p.n, b) > p.d && dot(p.n, c) > p.d) return false;
  const Vec3 v[3] = {a, b, c};
  return !below_receivers(v, 3);
}

}  // namespace penumbra::integrator
