// The shaft's test of many triangles at once (shaft_kernel.h). Highway compiles this file once
// per instruction set (foreach_target.h includes it again for each) and dispatches at run time.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "integrator/shaft_kernel.cpp"
#include <hwy/foreach_target.h>  // before highway.h
#include <hwy/highway.h>

#include <algorithm>

#include "integrator/shaft_kernel.h"

HWY_BEFORE_NAMESPACE();
namespace penumbra::integrator {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// One vector of triangles: every test of Shaft::may_block, as masks of the lanes it culls.
void WhichMayBlock(const ShaftTestData& s, const backend::TriangleSpan& span, uint8_t* may) {
  const hn::ScalableTag<float> d;
  const hn::RebindToUnsigned<decltype(d)> du;
  using V = hn::Vec<decltype(d)>;
  const size_t N = hn::Lanes(d);
  auto dot = [](V x, V y, V z, V nx, V ny, V nz) {
    return hn::Add(hn::Add(hn::Mul(x, nx), hn::Mul(y, ny)), hn::Mul(z, nz));
  };
  HWY_ALIGN uint32_t flags[hn::MaxLanes(du)];
  for (size_t i = 0; i < span.count; i += N) {
    V c[9];
    for (size_t k = 0; k < 9; ++k) c[k] = hn::LoadU(d, span.coord[k] + i);
    const V &ax = c[0], &ay = c[1], &az = c[2], &bx = c[3], &by = c[4], &bz = c[5], &cx = c[6],
            &cy = c[7], &cz = c[8];
    // Outside the box on one axis.
    auto cull = hn::Lt(hn::Max(hn::Max(ax, bx), cx), hn::Set(d, s.lo[0]));
    cull = hn::Or(cull, hn::Gt(hn::Min(hn::Min(ax, bx), cx), hn::Set(d, s.hi[0])));
    cull = hn::Or(cull, hn::Lt(hn::Max(hn::Max(ay, by), cy), hn::Set(d, s.lo[1])));
    cull = hn::Or(cull, hn::Gt(hn::Min(hn::Min(ay, by), cy), hn::Set(d, s.hi[1])));
    cull = hn::Or(cull, hn::Lt(hn::Max(hn::Max(az, bz), cz), hn::Set(d, s.lo[2])));
    cull = hn::Or(cull, hn::Gt(hn::Min(hn::Min(az, bz), cz), hn::Set(d, s.hi[2])));
    // All three corners outside one of the shaft's planes.
    for (size_t p = 0; p < s.plane_count; ++p) {
      const float* q = s.planes + 4 * p;
      const V nx = hn::Set(d, q[0]), ny = hn::Set(d, q[1]), nz = hn::Set(d, q[2]),
              at = hn::Set(d, q[3]);
      auto out = hn::Gt(dot(ax, ay, az, nx, ny, nz), at);
      out = hn::And(out, hn::Gt(dot(bx, by, bz, nx, ny, nz), at));
      out = hn::And(out, hn::Gt(dot(cx, cy, cz, nx, ny, nz), at));
      cull = hn::Or(cull, out);
    }
    // All three corners below every receiver's plane.
    if (s.receiver_count > 0) {
      auto below = hn::Eq(hn::Zero(d), hn::Zero(d));  // all lanes
      for (size_t r = 0; r < s.receiver_count; ++r) {
        const float* q = s.receivers + 4 * r;
        const V nx = hn::Set(d, q[0]), ny = hn::Set(d, q[1]), nz = hn::Set(d, q[2]),
                at = hn::Set(d, q[3]);
        below = hn::And(below, hn::Lt(dot(ax, ay, az, nx, ny, nz), at));
        below = hn::And(below, hn::Lt(dot(bx, by, bz, nx, ny, nz), at));
        below = hn::And(below, hn::Lt(dot(cx, cy, cz, nx, ny, nz), at));
      }
      cull = hn::Or(cull, below);
    }
    // The whole shaft on one side of the triangle's own plane (a non-degenerate triangle's).
    const V ux = hn::Sub(bx, ax), uy = hn::Sub(by, ay), uz = hn::Sub(bz, az);
    const V vx = hn::Sub(cx, ax), vy = hn::Sub(cy, ay), vz = hn::Sub(cz, az);
    const V nx = hn::Sub(hn::Mul(uy, vz), hn::Mul(uz, vy));
    const V ny = hn::Sub(hn::Mul(uz, vx), hn::Mul(ux, vz));
    const V nz = hn::Sub(hn::Mul(ux, vy), hn::Mul(uy, vx));
    const V scale = hn::Sqrt(dot(nx, ny, nz, nx, ny, nz));
    const V at = dot(nx, ny, nz, ax, ay, az), margin = hn::Mul(hn::Set(d, s.pad), scale);
    const V neg_margin = hn::Neg(margin);
    auto above = hn::Gt(scale, hn::Zero(d));
    auto under = above;
    for (size_t h = 0; h < s.hull_count; ++h) {
      const float* x = s.hull + 3 * h;
      const V side =
          hn::Sub(dot(hn::Set(d, x[0]), hn::Set(d, x[1]), hn::Set(d, x[2]), nx, ny, nz), at);
      above = hn::And(above, hn::Gt(side, margin));
      under = hn::And(under, hn::Lt(side, neg_margin));
    }
    cull = hn::Or(cull, hn::Or(above, under));
    // One receiver: the planes through its ray origin and each edge of the triangle.
    if (s.apex_light_count > 0) {
      const V ox = hn::Set(d, s.hull[0]), oy = hn::Set(d, s.hull[1]), oz = hn::Set(d, s.hull[2]);
      const V px[3] = {hn::Sub(ax, ox), hn::Sub(bx, ox), hn::Sub(cx, ox)};
      const V py[3] = {hn::Sub(ay, oy), hn::Sub(by, oy), hn::Sub(cy, oy)};
      const V pz[3] = {hn::Sub(az, oz), hn::Sub(bz, oz), hn::Sub(cz, oz)};
      for (int e = 0; e < 3; ++e) {
        const int f = (e + 1) % 3, g = (e + 2) % 3;
        const V mx = hn::Sub(hn::Mul(py[e], pz[f]), hn::Mul(pz[e], py[f]));
        const V my = hn::Sub(hn::Mul(pz[e], px[f]), hn::Mul(px[e], pz[f]));
        const V mz = hn::Sub(hn::Mul(px[e], py[f]), hn::Mul(py[e], px[f]));
        const V side = dot(mx, my, mz, px[g], py[g], pz[g]);
        const V edge_margin = hn::Mul(hn::Set(d, s.pad), hn::Sqrt(dot(mx, my, mz, mx, my, mz)));
        V lo = hn::Set(d, INFINITY), hi = hn::Set(d, -INFINITY);
        for (size_t h = 0; h < s.apex_light_count; ++h) {
          const float* x = s.apex_light + 3 * h;
          const V side_h = dot(mx, my, mz, hn::Set(d, x[0]), hn::Set(d, x[1]), hn::Set(d, x[2]));
          lo = hn::Min(lo, side_h), hi = hn::Max(hi, side_h);
        }
        const auto beyond = hn::And(hn::Ge(side, hn::Zero(d)), hn::Lt(hi, hn::Neg(edge_margin)));
        const auto before = hn::And(hn::Le(side, hn::Zero(d)), hn::Gt(lo, edge_margin));
        cull = hn::Or(cull, hn::Or(beyond, before));
      }
    }
    hn::Store(hn::BitCast(du, hn::VecFromMask(d, cull)), du, flags);
    const size_t lanes = std::min(N, span.count - i);
    for (size_t l = 0; l < lanes; ++l) may[i + l] = flags[l] == 0;
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace penumbra::integrator
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace penumbra::integrator {

HWY_EXPORT(WhichMayBlock);

void shaft_which_may_block(const ShaftTestData& shaft, const backend::TriangleSpan& span,
                           uint8_t* may) {
  HWY_DYNAMIC_DISPATCH(WhichMayBlock)(shaft, span, may);
}

}  // namespace penumbra::integrator
#endif
