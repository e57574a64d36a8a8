// Blocks: an N x N block's perimeter is solved first; a smooth block whose perimeter is lit (or
// umbra) for a light takes the closed form (or zero) inside; otherwise its interior takes what
// the whole perimeter saw (ring inference), and, asked for, 4x4 interiors their values from the
// boundary (boundary-value illumination).

#include "adaptive_estimator.h"

namespace penumbra::integrator::adaptive {

void AdaptiveEstimator::solve_block(Workspace& ws, int bx, int by, int w, int h) const {
  const size_t L = lights_.size();
  std::vector<bool> all_lights(L, true);
  if (params_.block_size == 0 || params_.block_size == 4 || w < 3 || h < 3) {
    // No classification: the block is solved as 4x4 packets.
    for (int y = by; y < by + h; y += 4)
      for (int x = bx; x < bx + w; x += 4)
        solve_4x4(ws, x, y, std::min(4, bx + w - x), std::min(4, by + h - y), all_lights);
    return;
  }
  // Perimeter first, in order around the block so that packets are contiguous runs.
  std::vector<int> perimeter;
  for (int x = bx; x < bx + w; ++x) perimeter.push_back(ws.index(x, by));
  for (int y = by + 1; y < by + h; ++y) perimeter.push_back(ws.index(bx + w - 1, y));
  for (int x = bx + w - 2; x >= bx; --x) perimeter.push_back(ws.index(x, by + h - 1));
  for (int y = by + h - 2; y > by; --y) perimeter.push_back(ws.index(bx, y));
  // Which lights the perimeter decides for the interior.
  const bool smooth = block_is_one_smooth_surface(ws, bx, by, w, h);
  const bool ring = smooth && params_.ring_inference;
  solve_ring(ws, perimeter, all_lights, ring ? &ws.ring : nullptr);

  std::vector<bool> interior_lights(L, true);
  std::vector<Status> decided(L, Status::none);
  bool any_to_solve = false;
  for (size_t l = ws.first; l < ws.end; ++l) {
    bool all_lit = true, all_dark = true, any_umbra = false;
    for (int p : perimeter) {
      if (!ws.point(p).valid) continue;
      Status s = ws.result(p, l).status;
      all_lit &= s == Status::lit || s == Status::none;
      all_dark &= s == Status::umbra || s == Status::none;
      any_umbra |= s == Status::umbra;
    }
    bool any_complex = false;
    for (int p : perimeter) any_complex |= ws.point(p).valid && ws.result(p, l).complex;
    if (any_complex) {
      // Corners missed what the perimeter's fallback saw: the interior needs it too, even
      // where its own corners happen to agree.
      thread_local std::vector<int> interior;
      interior.clear();
      for (int y = by + 1; y < by + h - 1; ++y)
        for (int x = bx + 1; x < bx + w - 1; ++x)
          if (ws.point(ws.index(x, y)).valid && !ws.result(ws.index(x, y), l).solved)
            interior.push_back(ws.index(x, y));
      solve_complex_points(ws, interior.data(), int(interior.size()), l, nullptr);
      interior_lights[l] = false;
      continue;
    }
    if (smooth && all_lit)
      decided[l] = Status::lit;
    else if (smooth && all_dark && any_umbra)
      decided[l] = Status::umbra;
    interior_lights[l] = decided[l] == Status::none;
    any_to_solve |= interior_lights[l];
  }
  // Interior points of decided lights: analytic or dark, no rays.
  for (int y = by + 1; y < by + h - 1; ++y)
    for (int x = bx + 1; x < bx + w - 1; ++x) {
      const int p = ws.index(x, y);
      if (!ws.point(p).valid) continue;
      bool all_decided = true;
      for (size_t l = ws.first; l < ws.end; ++l) {
        if (decided[l] == Status::none) {
          all_decided &= !interior_lights[l];
          continue;
        }
        LightResult& r = ws.result(p, l);
        if (r.solved) continue;  // not this point's light, or proven lit
        r.total = factor_total(l, ws.point(p));
        r.visible = decided[l] == Status::lit ? r.total : 0.0;
        r.status = r.total > 0 ? decided[l] : Status::none;
        r.solved = true;
      }
      ws.counters.named[kClassifiedPoints] += all_decided;
    }
  if (!any_to_solve) return;
  // The rest of the interior, as 4x4 packets.
  ws.ring_reading = ring ? &ws.ring : nullptr;
  for (int y = by; y < by + h; y += 4)
    for (int x = bx; x < bx + w; x += 4)
      solve_4x4(ws, x, y, std::min(4, bx + w - x), std::min(4, by + h - y), interior_lights);
  ws.ring_reading = nullptr;
}

// Solves a block's perimeter for `lights`, writing what its points saw into `record` when
// given (ring inference).
void AdaptiveEstimator::solve_ring(Workspace& ws, const std::vector<int>& points,
                                   const std::vector<bool>& lights,
                                   std::vector<RingSamples>* record) const {
  uint32_t valid = 0;
  for (int p : points) valid += ws.point(p).valid;
  if (record) {
    record->resize(ws.end - ws.first);
    for (RingSamples& ring : *record) ring.clear();
  }
  ws.ring_recording = record;
  solve_points(ws, points, lights);
  ws.ring_recording = nullptr;
  if (record)
    for (size_t l = ws.first; l < ws.end; ++l)
      // Every point of the ring must speak: one that was not traced for the light (below its
      // horizon, or the light a minor one of its selection) is a gap a shadow may pass.
      if ((*record)[l - ws.first].counted() != valid) (*record)[l - ws.first].spoil();
}

// A 4x4 (or smaller) packet: solved directly, or boundary first and the inner 2x2 by
// boundary-value interpolation where that is safe.
void AdaptiveEstimator::solve_4x4(Workspace& ws, int x0, int y0, int w, int h,
                                  const std::vector<bool>& lights) const {
  // Points a block's perimeter pass already solved for these lights are skipped.
  auto unsolved = [&](int p) {
    if (!ws.point(p).valid) return false;
    for (size_t l = ws.first; l < ws.end; ++l)
      if (lights[l] && !ws.result(p, l).solved) return true;
    return false;
  };
  const bool bvi = params_.boundary_value && w == 4 && h == 4;
  std::vector<int> first, inner;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) {
      const int p = ws.index(x, y);
      if (!unsolved(p)) continue;
      const bool is_inner = bvi && x > x0 && x < x0 + 3 && y > y0 && y < y0 + 3;
      (is_inner ? inner : first).push_back(p);
    }
  solve_points(ws, first, lights);
  if (inner.empty()) return;

  // Boundary-value illumination: the ring of 12 boundary points, in order.
  int ring[12], k = 0;
  for (int x = 0; x < 4; ++x) ring[k++] = ws.index(x0 + x, y0);
  for (int y = 1; y < 4; ++y) ring[k++] = ws.index(x0 + 3, y0 + y);
  for (int x = 2; x >= 0; --x) ring[k++] = ws.index(x0 + x, y0 + 3);
  for (int y = 2; y >= 1; --y) ring[k++] = ws.index(x0, y0 + y);
  bool ring_valid = block_is_one_smooth_surface(ws, x0, y0, 4, 4);
  std::vector<bool> fallback(lights.size(), false);
  bool any_fallback = false;
  for (size_t l = ws.first; l < ws.end; ++l) {
    if (!lights[l]) continue;
    // Smooth: visible fractions around the ring change by at most kMaxStep between neighbours.
    constexpr double kMaxStep = 0.15;
    bool smooth = ring_valid;
    for (int i = 0; i < 12 && smooth; ++i) {
      double a = fraction(ws.result(ring[i], l)), b = fraction(ws.result(ring[(i + 1) % 12], l));
      smooth = std::fabs(a - b) <= kMaxStep;
    }
    if (!smooth) {
      fallback[l] = any_fallback = true;
      continue;
    }
    for (int p : inner) {
      const int ix = p % ws.grid.width - x0, iy = p / ws.grid.width - y0;
      // Coons (bilinearly blended) interpolation of the visible fraction from the boundary.
      auto f = [&](int x, int y) { return fraction(ws.result(ws.index(x0 + x, y0 + y), l)); };
      const double u = ix / 3.0, v = iy / 3.0;
      const double coons = (1 - u) * f(0, iy) + u * f(3, iy) + (1 - v) * f(ix, 0) + v * f(ix, 3) -
                           ((1 - u) * (1 - v) * f(0, 0) + u * (1 - v) * f(3, 0) +
                            (1 - u) * v * f(0, 3) + u * v * f(3, 3));
      LightResult& r = ws.result(p, l);
      if (r.solved) continue;
      r.total = factor_total(l, ws.point(p));
      r.visible = std::clamp(coons, 0.0, 1.0) * r.total;
      r.status = r.total > 0 ? Status::mixed : Status::none;
      r.solved = true;
    }
  }
  ws.counters.named[kInterpolatedPoints] += any_fallback ? 0 : inner.size();
  if (any_fallback) solve_points(ws, inner, fallback);
}

// One surface, gently curved: all points valid, on one mesh, normals within ~25 degrees.
bool AdaptiveEstimator::block_is_one_smooth_surface(const Workspace& ws, int x0, int y0, int w,
                                                    int h) const {
  const ShadingPoint& ref = ws.point(ws.index(x0, y0));
  if (!ref.valid) return false;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) {
      const ShadingPoint& p = ws.point(ws.index(x, y));
      if (!p.valid || p.mesh != ref.mesh || dot(p.normal, ref.normal) < 0.9f) return false;
    }
  return true;
}

}  // namespace penumbra::integrator::adaptive
