// Shafts from receivers to a light (shaft.h).

#include "shaft.h"

#include <algorithm>
#include <cmath>

#include "shaft_kernel.h"

namespace penumbra::integrator {
namespace {

// Boxes grow by this share of the scene's extent (and an absolute floor), so that rounding in the
// planes never pulls the shaft inside a ray.
constexpr float kPad = 1e-5f;

}  // namespace

Shaft::Shaft(const std::vector<const ShadingPoint*>& points, const std::vector<Vec3>& light_hull) {
  reset(points, light_hull);
}

void Shaft::reset(const std::vector<const ShadingPoint*>& points,
                  const std::vector<Vec3>& light_hull) {
  planes_.clear(), receivers_.clear(), hull_.clear(), apex_light_.clear();
  Bounds3 receivers, light;
  for (const ShadingPoint* p : points)
    receivers.extend(p->position), receivers.extend(p->shadow_origin);
  for (Vec3 v : light_hull) light.extend(v);
  Bounds3 all = receivers;
  all.extend(light.lo), all.extend(light.hi);
  const float pad = kPad * std::max({max_abs_component(all.lo), max_abs_component(all.hi), 1.0f});
  pad_ = pad;
  const Vec3 grow{pad, pad, pad};
  receivers.lo = receivers.lo - grow, receivers.hi = receivers.hi + grow;
  light.lo = light.lo - grow, light.hi = light.hi + grow;
  box_ = receivers;
  box_.extend(light.lo), box_.extend(light.hi);

  // The planes of the convex hull of the receivers and the light: every face of that hull
  // passes through an edge of one and a vertex of the other, or three of the light's vertices
  // (the box's own faces are the bounding box's business). A candidate is kept when every point
  // lies on one side of it, and its offset is the farthest point's: any normal so offset bounds
  // the hull, so rounding can only loosen the shaft, never cut a ray. Tighter than Haines and
  // Wallace's planes, which join only the two boxes' edges. One receiver is its shadow-ray
  // origin, and its shaft is the pyramid of its rays; more are their box.
  static constexpr int kBoxEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                           {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const bool one = points.size() == 1;
  if (one)
    hull_.push_back(points[0]->shadow_origin);
  else
    for (int i = 0; i < 8; ++i)
      hull_.push_back({i & 1 ? receivers.hi.x : receivers.lo.x,
                       i & 2 ? receivers.hi.y : receivers.lo.y,
                       i & 4 ? receivers.hi.z : receivers.lo.z});
  const size_t corners = hull_.size();
  hull_.insert(hull_.end(), light_hull.begin(), light_hull.end());
  if (one)  // once here, not for every triangle tested
    for (size_t h = 1; h < hull_.size(); ++h) apex_light_.push_back(hull_[h] - hull_[0]);
  auto candidate = [&](Vec3 p, Vec3 q, Vec3 r) {
    const Vec3 u = q - p, v = r - p;
    Vec3 n = cross(u, v);
    const float len = length(n), scale = length(u) * length(v);
    if (!(len > 1e-6f * scale)) return;  // the three points (nearly) on one line
    n = n / len;
    const float at = dot(n, p), tolerance = 1e-5f * std::sqrt(scale);
    float lo = 0, hi = 0;
    for (Vec3 x : hull_) {
      const float h = dot(n, x) - at;
      lo = std::min(lo, h), hi = std::max(hi, h);
      if (lo < -tolerance && hi > tolerance) return;  // points on both sides: no face
    }
    if (hi > tolerance) n = -n, hi = -lo;
    for (const Plane& known : planes_)
      if (dot(known.n, n) > 1 - 1e-6f) return;
    planes_.push_back({n, dot(n, p) + hi + pad});
  };
  const size_t k = light_hull.size();
  if (!(one && pyramid(hull_[0], light_hull, pad))) {
    if (!one)
      for (const auto& e : kBoxEdges)
        for (size_t v = corners; v < corners + k; ++v)
          candidate(hull_[e[0]], hull_[e[1]], hull_[v]);
    for (size_t a = corners; a < corners + k; ++a)
      for (size_t b = a + 1; b < corners + k; ++b) {
        for (size_t c = 0; c < corners; ++c) candidate(hull_[a], hull_[b], hull_[c]);
        for (size_t c = b + 1; c < corners + k; ++c) candidate(hull_[a], hull_[b], hull_[c]);
      }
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
    if (same != receivers_.end()) {
      same->below = std::min(same->below, below);
    } else if (receivers_.size() == kMaxReceiverPlanes) {
      receivers_.clear();
      break;
    } else {
      receivers_.push_back({g, below});
    }
  }
}

// The pyramid from apex o over a light whose hull is a convex polygon in order (or a segment):
// one face through o and each edge, and the light's own plane. False, and nothing added, when o
// is (nearly) in the light's plane, for the general construction to handle.
bool Shaft::pyramid(Vec3 o, const std::vector<Vec3>& light, float pad) {
  const size_t k = light.size();
  if (k < 2) return false;
  auto add = [&](Vec3 n, std::initializer_list<Vec3> on) {
    float d = -INFINITY;
    for (Vec3 x : on) d = std::max(d, dot(n, x));
    planes_.push_back({n, d + pad});
  };
  if (k == 2) {  // a segment: the flat triangle (o, a, b), both sides
    const Vec3 n = cross(light[0] - o, light[1] - o);
    const float len = length(n);
    if (!(len > 1e-6f * length(light[0] - o) * length(light[1] - o))) return false;
    add(n / len, {o, light[0], light[1]});
    add(-n / len, {o, light[0], light[1]});
    return true;
  }
  Vec3 plane = cross(light[1] - light[0], light[2] - light[0]);
  const float plane_len = length(plane);
  if (!(plane_len > 0)) return false;
  plane = plane / plane_len;
  float height = dot(plane, o - light[0]);
  if (!(std::fabs(height) > 1e-4f * length(light[0] - o))) return false;
  if (height > 0) plane = -plane, height = -height;  // outwards: away from the apex
  for (size_t i = 0; i < k; ++i) {
    const Vec3 a = light[i], b = light[(i + 1) % k], c = light[(i + 2) % k];
    Vec3 n = cross(a - o, b - o);
    const float len = length(n);
    if (!(len > 0)) {
      planes_.clear();
      return false;
    }
    n = n / len;
    if (dot(n, c - o) > 0) n = -n;  // the rest of the light inside
    add(n, {o, a, b});
  }
  float far = -INFINITY;
  for (Vec3 v : light) far = std::max(far, dot(plane, v));
  planes_.push_back({plane, far + pad});
  return true;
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
  // Below every receiver's plane: the box's highest corner above each, from its centre.
  if (receivers_.empty()) return true;
  for (const Receiver& r : receivers_) {
    const float highest = dot(r.n, centre) + std::fabs(r.n.x) * half.x + std::fabs(r.n.y) * half.y +
                          std::fabs(r.n.z) * half.z;
    if (!(highest < r.below)) return true;
  }
  return false;
}

bool Shaft::may_block(Vec3 a, Vec3 b, Vec3 c) const {
  for (int k = 0; k < 3; ++k) {
    if (std::max({a[k], b[k], c[k]}) < box_.lo[k]) return false;
    if (std::min({a[k], b[k], c[k]}) > box_.hi[k]) return false;
  }
  for (const Plane& p : planes_)
    if (dot(p.n, a) > p.d && dot(p.n, b) > p.d && dot(p.n, c) > p.d) return false;
  const Vec3 v[3] = {a, b, c};
  if (below_receivers(v, 3)) return false;
  // The triangle's own plane: the shaft wholly on one side of it (its neighbours on a surface,
  // which the shaft's planes cannot tell from an occluder near the receivers).
  const Vec3 n = cross(b - a, c - a);
  const float scale = length(n);
  if (!(scale > 0)) return true;
  const float at = dot(n, a), margin = pad_ * scale;
  bool above = true, below = true;
  for (Vec3 x : hull_) {
    const float h = dot(n, x) - at;
    above = above && h > margin, below = below && h < -margin;
  }
  if (above || below) return false;
  // One receiver: a plane through its ray origin and an edge of the triangle, the light wholly
  // beyond it and the triangle's third corner not (every ray leaves the plane at its origin).
  if (apex_light_.empty()) return true;
  const Vec3 o = hull_[0];
  for (int e = 0; e < 3; ++e) {
    const Vec3 m = cross(v[e] - o, v[(e + 1) % 3] - o);
    const float side = dot(m, v[(e + 2) % 3] - o), edge_margin = pad_ * length(m);
    float lo = INFINITY, hi = -INFINITY;
    for (Vec3 x : apex_light_) {
      const float s = dot(m, x);
      lo = std::min(lo, s), hi = std::max(hi, s);
    }
    if ((side >= 0 && hi < -edge_margin) || (side <= 0 && lo > edge_margin)) return false;
  }
  return true;
}

void Shaft::which_may_block(const backend::TriangleSpan& span, uint8_t* may) const {
  static_assert(sizeof(Plane) == 4 * sizeof(float) && sizeof(Receiver) == 4 * sizeof(float) &&
                sizeof(Vec3) == 3 * sizeof(float));
  ShaftTestData data;
  for (int k = 0; k < 3; ++k) data.lo[k] = box_.lo[k], data.hi[k] = box_.hi[k];
  data.planes = reinterpret_cast<const float*>(planes_.data());
  data.plane_count = planes_.size();
  data.receivers = reinterpret_cast<const float*>(receivers_.data());
  data.receiver_count = receivers_.size();
  data.hull = reinterpret_cast<const float*>(hull_.data());
  data.hull_count = hull_.size();
  data.pad = pad_;
  data.apex_light = reinterpret_cast<const float*>(apex_light_.data());
  data.apex_light_count = apex_light_.size();
  shaft_which_may_block(data, span, may);
}

bool collect_shaft_triangles(const backend::OccluderTree& tree,
                             const std::vector<const ShadingPoint*>& points,
                             const std::vector<Vec3>& light_hull, size_t cap, uint64_t max_nodes,
                             backend::TriangleList& out, uint64_t* visited) {
  thread_local Shaft shaft;
  shaft.reset(points, light_hull);
  return tree.collect(shaft, cap, max_nodes, out, visited);
}

}  // namespace penumbra::integrator
