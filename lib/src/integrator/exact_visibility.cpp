// Exact visibility of one light from one point (exact_visibility.h).

#include "exact_visibility.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "../lights/form_factor.h"

namespace penumbra::integrator {
namespace {

using lights::D3;

// Where shadow rays end and start, as ray parameters from the origin to the light
// (ray_batch.h stops them 1e-4 short of the light; they start at the origin itself).
constexpr double kRayEnd = 1 - 1e-4;
constexpr double kRayStart = 1e-9;

// ---- polygonal lights: convex pieces of the light's plane ----

struct P2 {
  double u, v;
};
using Polygon2 = std::vector<P2>;

double side(P2 a, P2 b, P2 q) {
  return (b.u - a.u) * (q.v - a.v) - (b.v - a.v) * (q.u - a.u);
}

double signed_area(const Polygon2& p) {
  double s = 0;
  for (size_t i = 0, n = p.size(); i < n; ++i)
    s += p[i].u * p[(i + 1) % n].v - p[(i + 1) % n].u * p[i].v;
  return 0.5 * s;
}

// Sutherland-Hodgman: the part of `in` where dot(n, q) >= d.
void clip_to_plane(const std::vector<D3>& in, D3 n, double d, std::vector<D3>& out) {
  out.clear();
  for (size_t i = 0, count = in.size(); i < count; ++i) {
    const D3 p = in[i], q = in[(i + 1) % count];
    const double dp = lights::ddot(n, p) - d, dq = lights::ddot(n, q) - d;
    if (dp >= 0) out.push_back(p);
    if ((dp >= 0) != (dq >= 0))
      out.push_back(lights::add(p, lights::scale(lights::sub(q, p), dp / (dp - dq))));
  }
}

struct Box2 {
  double u0 = INFINITY, v0 = INFINITY, u1 = -INFINITY, v1 = -INFINITY;
  explicit Box2(const Polygon2& p) {
    for (const P2& q : p)
      u0 = std::min(u0, q.u), v0 = std::min(v0, q.v), u1 = std::max(u1, q.u),
      v1 = std::max(v1, q.v);
  }
  bool overlaps(const Box2& b) const { return u0 < b.u1 && b.u0 < u1 && v0 < b.v1 && b.v0 < v1; }
};

// Polygons whose storage is kept from one use to the next (a render solves millions of lights:
// allocating each piece took a fifth of the time).
class PieceList {
 public:
  size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  void clear() { count_ = 0; }
  void resize_down(size_t n) { count_ = n; }
  const Polygon2& operator[](size_t i) const { return items_[i]; }
  void add(const Polygon2& p) {
    if (count_ == items_.size()) items_.emplace_back();
    items_[count_++] = p;  // assignment keeps the slot's capacity
  }
  void swap(PieceList& other) {
    items_.swap(other.items_);
    std::swap(count_, other.count_);
  }

 private:
  std::vector<Polygon2> items_;
  size_t count_ = 0;
};

// Both parts of `in` at once: on the left of a -> b (`left`) and on its right (`right`); a
// point on the line goes to both. One side() a vertex instead of two clips' two.
void split_by_line(const Polygon2& in, P2 a, P2 b, Polygon2& left, Polygon2& right) {
  left.clear();
  right.clear();
  const size_t n = in.size();
  double dp = side(a, b, in[0]);
  for (size_t i = 0; i < n; ++i) {
    const P2 p = in[i], q = in[(i + 1) % n];
    const double dq = side(a, b, q);
    if (dp >= 0) left.push_back(p);
    if (dp <= 0) right.push_back(p);
    if ((dp > 0 && dq < 0) || (dp < 0 && dq > 0)) {
      const double t = dp / (dp - dq);
      const P2 x{p.u + (q.u - p.u) * t, p.v + (q.v - p.v) * t};
      left.push_back(x);
      right.push_back(x);
    }
    dp = dq;
  }
}

// Appends `piece` less the convex counter-clockwise `shadow` to `out`: one convex piece per edge
// of the shadow, the part outside that edge and inside the ones before it. Returns whether the
// shadow took anything from the piece.
bool subtract(const Polygon2& piece, const Polygon2& shadow, double tiny, PieceList& out) {
  thread_local Polygon2 inside, outside, rest;
  inside = piece;
  const size_t first = out.size();
  for (size_t i = 0, n = shadow.size(); i < n && inside.size() >= 3; ++i) {
    split_by_line(inside, shadow[i], shadow[(i + 1) % n], rest, outside);
    if (outside.size() >= 3 && std::fabs(signed_area(outside)) > tiny) out.add(outside);
    std::swap(inside, rest);
  }
  // What is left inside every edge lies in the shadow. Nothing left: the piece was outside.
  if (inside.size() < 3 || std::fabs(signed_area(inside)) <= tiny) {
    out.resize_down(first);
    out.add(piece);
    return false;
  }
  return true;
}

// The union of two convex counter-clockwise shadows that share an edge, when it is convex: the
// two triangles of a quad (mesh files keep a quad's triangles one after the other, and their
// shared corners project to the same points), so that a quad cuts the pieces once, not twice.
bool merge_convex(const Polygon2& a, const Polygon2& b, Polygon2& out) {
  const size_t na = a.size(), nb = b.size();
  auto same = [](P2 p, P2 q) { return p.u == q.u && p.v == q.v; };
  for (size_t i = 0; i < na; ++i)
    for (size_t j = 0; j < nb; ++j) {
      // Edge a[i] -> a[i + 1] is b's edge b[j + 1] -> b[j]: the two go round it in turn.
      if (!same(a[i], b[(j + 1) % nb]) || !same(a[(i + 1) % na], b[j])) continue;
      out.clear();
      for (size_t k = 0; k < na; ++k) out.push_back(a[(i + 1 + k) % na]);  // a[i + 1] .. a[i]
      for (size_t k = 2; k < nb; ++k) out.push_back(b[(j + k) % nb]);      // b[j + 2] .. b[j - 1]
      const size_t n = out.size();
      const double scale = std::fabs(signed_area(out));
      for (size_t k = 0; k < n; ++k)
        if (side(out[k], out[(k + 1) % n], out[(k + 2) % n]) < -1e-12 * scale) return false;
      return true;
    }
  return false;
}

// The form factor of the pieces (in the light's plane: corner c, axes e1 and e2) from x with
// normal n; false where a piece has more vertices than the contour integral takes.
bool pieces_factor(const PieceList& pieces, D3 c, D3 e1, D3 e2, D3 x, D3 n, double& factor,
                   const shading::GlossyLobe* lobe, double& lobe_share) {
  // All wound alike and above the point's plane: their contour sums add up.
  D3 rel[lights::kMaxFormFactorVertices];
  double sum = 0;
  lobe_share = lobe ? 0 : -1;
  for (size_t k = 0; k < pieces.size(); ++k) {
    const Polygon2& piece = pieces[k];
    if (piece.size() > size_t(lights::kMaxFormFactorVertices)) return false;
    for (size_t i = 0; i < piece.size(); ++i)
      rel[i] = lights::sub(
          lights::add(c, lights::add(lights::scale(e1, piece[i].u), lights::scale(e2, piece[i].v))),
          x);
    sum += lights::contour_sum_above(rel, int(piece.size()), n);
    if (lobe) lobe_share += lobe->share(rel, int(piece.size()));
  }
  factor = std::fabs(sum) / (2 * kPi);
  return true;
}

ExactVisibility polygon_visibility(const lights::LightModel& light, const std::vector<Vec3>& hull,
                                   const ShadingPoint& p, const backend::TriangleList& triangles,
                                   const shading::GlossyLobe* lobe) {
  ExactVisibility r;
  r.solved = true;
  const D3 nl = lights::dunit(lights::to_d(light.normal())), c = lights::to_d(hull[0]);
  const D3 o = lights::to_d(p.shadow_origin);
  const double d_o = lights::ddot(nl, lights::sub(o, c));
  if (!(d_o > 0)) return r;  // behind the emitting side
  // The light above the horizon plane, in a frame of its own plane.
  thread_local std::vector<D3> light3, cut_light, clipped;
  light3.clear();
  for (const Vec3& v : hull) light3.push_back(lights::to_d(v));
  // Cut by the horizon plane, and by the plane of the point's normal, below which the form
  // factor has no share: every piece then lies wholly above it (contour_sum_above).
  const D3 hn = lights::to_d(p.horizon_normal), n = lights::to_d(p.normal);
  const D3 x = lights::to_d(p.position);
  clip_to_plane(light3, hn, lights::ddot(hn, lights::to_d(p.horizon_point)), cut_light);
  clip_to_plane(cut_light, n, lights::ddot(n, x), clipped);
  if (clipped.size() < 3) return r;
  const D3 e1 = lights::dunit(lights::sub(lights::to_d(hull[1]), c)), e2 = lights::dcross(nl, e1);
  auto flat = [&](D3 q) {
    const D3 d = lights::sub(q, c);
    return P2{lights::ddot(d, e1), lights::ddot(d, e2)};
  };
  thread_local Polygon2 whole;
  whole.clear();
  for (const D3& q : clipped) whole.push_back(flat(q));
  if (signed_area(whole) < 0) std::reverse(whole.begin(), whole.end());
  const double tiny = 1e-14 * std::fabs(signed_area(whole));
  thread_local PieceList pieces, next;
  pieces.clear();
  pieces.add(whole);
  // Each triangle's shadow: clipped to the slab where shadow rays run, projected from o.
  const double lo = (1 - kRayEnd) * d_o, hi = (1 - kRayStart) * d_o;
  thread_local std::vector<D3> tri(3), slab, cut;
  // The shadow of triangle k on the light's plane, counter-clockwise; false when it casts none.
  auto shadow_of = [&](size_t k, Polygon2& shadow) {
    const backend::Triangle t = triangles[k];
    tri.assign({lights::to_d(t.a), lights::to_d(t.b), lights::to_d(t.c)});
    for (D3& v : tri) v = lights::sub(v, c);  // distances along nl from the light's plane
    clip_to_plane(tri, nl, lo, slab);
    clip_to_plane(slab, lights::scale(nl, -1), -hi, cut);
    if (cut.size() < 3) return false;
    shadow.clear();
    for (const D3& v : cut) {
      const D3 w = lights::add(v, c), from_o = lights::sub(w, o);
      const double dv = lights::ddot(nl, v);
      shadow.push_back(flat(lights::add(o, lights::scale(from_o, d_o / (d_o - dv)))));
    }
    const double area = signed_area(shadow);
    if (std::fabs(area) <= tiny) return false;
    if (area < 0) std::reverse(shadow.begin(), shadow.end());
    return true;
  };
  // Cuts every piece the shadow overlaps.
  auto cast = [&](const Polygon2& shadow) {
    const Box2 box(shadow);
    next.clear();
    bool cut_any = false;
    for (size_t i = 0; i < pieces.size(); ++i) {
      if (!Box2(pieces[i]).overlaps(box)) {
        next.add(pieces[i]);
        continue;
      }
      cut_any |= subtract(pieces[i], shadow, tiny, next);
    }
    pieces.swap(next);
    r.shadows += cut_any;
  };
  thread_local Polygon2 pending, current, merged;
  bool has_pending = false;
  for (size_t k = 0; k < triangles.size() && !pieces.empty(); ++k) {
    if (!shadow_of(k, current)) continue;
    if (has_pending && merge_convex(pending, current, merged)) {
      cast(merged);
      has_pending = false;
    } else {
      if (has_pending) cast(pending);
      std::swap(pending, current);
      has_pending = true;
    }
    if (pieces.size() > size_t(kMaxExactPieces)) return {0, false, int(pieces.size()), r.shadows};
  }
  if (has_pending && !pieces.empty()) cast(pending);
  if (pieces.size() > size_t(kMaxExactPieces)) return {0, false, int(pieces.size()), r.shadows};
  if (!pieces_factor(pieces, c, e1, e2, x, n, r.factor, lobe, r.lobe))
    return {0, false, int(pieces.size()), r.shadows};
  r.pieces = int(pieces.size());
  return r;
}

// ---- linear lights: intervals of the segment ----

using Interval = std::pair<double, double>;

// The interval of the segment a + s (b - a) that triangle t hides from o, if any: where the
// triangle crosses the plane of o and the segment, mapped to s along the rays.
bool hidden_interval(D3 o, D3 A, D3 B, D3 m, const backend::Triangle& t, Interval& out) {
  const D3 v[3] = {lights::to_d(t.a), lights::to_d(t.b), lights::to_d(t.c)};
  double e[3];
  for (int i = 0; i < 3; ++i) e[i] = lights::ddot(m, lights::sub(v[i], o));
  if ((e[0] > 0 && e[1] > 0 && e[2] > 0) || (e[0] < 0 && e[1] < 0 && e[2] < 0)) return false;
  // Where the triangle meets the plane, in (alpha, beta): w - o = alpha A + beta B, with
  // alpha the ray parameter and beta / alpha the point's s.
  const double aa = lights::ddot(A, A), ab = lights::ddot(A, B), bb = lights::ddot(B, B);
  const double det = aa * bb - ab * ab;
  if (!(det > 0)) return false;
  P2 ends[3];
  int count = 0;
  auto add = [&](D3 w) {
    const D3 d = lights::sub(w, o);
    const double pa = lights::ddot(A, d), pb = lights::ddot(B, d);
    if (count < 3) ends[count++] = {(bb * pa - ab * pb) / det, (aa * pb - ab * pa) / det};
  };
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (e[i] == 0) add(v[i]);
    if ((e[i] < 0 && e[j] > 0) || (e[i] > 0 && e[j] < 0))
      add(lights::add(v[i], lights::scale(lights::sub(v[j], v[i]), e[i] / (e[i] - e[j]))));
  }
  if (count < 2) return false;
  // The stretch between the extreme crossings, clipped to where the rays run.
  P2 p = ends[0], q = ends[1];
  if (count == 3) {
    // Three crossings lie on one line: keep the two farthest apart.
    auto far2 = [](P2 a, P2 b) { return std::hypot(a.u - b.u, a.v - b.v); };
    if (far2(ends[0], ends[2]) > far2(p, q)) q = ends[2];
    if (far2(ends[1], ends[2]) > far2(p, q)) p = ends[1], q = ends[2];
  }
  double l0 = 0, l1 = 1;
  for (const auto& [bound, above] : {std::pair{kRayStart, true}, std::pair{kRayEnd, false}}) {
    const double dp = above ? p.u - bound : bound - p.u, dq = above ? q.u - bound : bound - q.u;
    if (dp < 0 && dq < 0) return false;
    if (dp < 0) l0 = std::max(l0, dp / (dp - dq));
    if (dq < 0) l1 = std::min(l1, dp / (dp - dq));
  }
  if (l0 >= l1) return false;
  auto s_at = [&](double l) {
    const double alpha = p.u + (q.u - p.u) * l, beta = p.v + (q.v - p.v) * l;
    return beta / alpha;
  };
  const double s0 = s_at(l0), s1 = s_at(l1);
  out = {std::max(0.0, std::min(s0, s1)), std::min(1.0, std::max(s0, s1))};
  return out.first < out.second;
}

ExactVisibility linear_visibility(const lights::LightModel& light, const std::vector<Vec3>& ends,
                                  const ShadingPoint& p, const backend::TriangleList& triangles,
                                  const shading::GlossyLobe* lobe) {
  ExactVisibility r;
  r.solved = true;
  const D3 a = lights::to_d(ends[0]), b = lights::to_d(ends[1]);
  const D3 o = lights::to_d(p.shadow_origin);
  const D3 A = lights::sub(a, o), B = lights::sub(b, a);
  const D3 m = lights::dcross(A, lights::sub(b, o));
  std::vector<Interval> hidden;
  // Below the horizon plane: blocked without a ray.
  const D3 hn = lights::to_d(p.horizon_normal), hp = lights::to_d(p.horizon_point);
  const double f0 = lights::ddot(hn, lights::sub(a, hp)), f1 = lights::ddot(hn, lights::sub(b, hp));
  if (f0 < 0 && f1 < 0) return r;
  if (f0 < 0) hidden.push_back({0, f0 / (f0 - f1)});
  if (f1 < 0) hidden.push_back({f0 / (f0 - f1), 1});
  if (lights::dlen(m) > 0)
    for (size_t k = 0; k < triangles.size(); ++k) {
      Interval i;
      if (hidden_interval(o, A, B, m, triangles[k], i)) hidden.push_back(i), ++r.shadows;
    }
  std::sort(hidden.begin(), hidden.end());
  double s = 0;
  const Vec3 x = p.position, n = p.normal;
  if (lobe) r.lobe = 0;
  auto visible = [&](double s0, double s1) {
    if (s1 <= s0) return;
    r.factor += light.factor(x, n, {s0, s1, 0, 1});
    if (lobe) r.lobe += light.lobe_share(*lobe, x, {s0, s1, 0, 1});
    ++r.pieces;
  };
  for (const Interval& h : hidden) {
    visible(s, h.first);
    s = std::max(s, h.second);
  }
  visible(s, 1);
  return r;
}

}  // namespace

ExactVisibility exact_visibility(const lights::LightModel& light, const std::vector<Vec3>& hull,
                                 const ShadingPoint& p, const backend::TriangleList& triangles,
                                 const shading::GlossyLobe* lobe) {
  return light.domain().axes == 2 ? polygon_visibility(light, hull, p, triangles, lobe)
                                  : linear_visibility(light, hull, p, triangles, lobe);
}

}  // namespace penumbra::integrator
