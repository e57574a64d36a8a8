// The shaft proofs: for each light, regions of points that nothing can shadow are proven lit
// without a ray (a shaft from the points to the light's hull, tested against the occluder tree
// and then against the list of its candidates), 32x32 regions down to single points.

#include "adaptive_estimator.h"

namespace penumbra::integrator::adaptive {

uint64_t AdaptiveEstimator::shaft_node_budget(size_t points) const {
  return std::max<uint64_t>(64, uint64_t(params_.shaft_effort) * points);
}

// Every 32x32 region of the tile, for every light: proven lit as a whole, else by quarters
// down to 4x4 blocks and then point by point. A region's shaft collects the triangles that may
// block it, and the shafts inside it test only those: the Haines-Wallace candidate list, which
// makes a point's own shaft (the pyramid of its rays, exact but for the triangles' own
// planes) cost a few hundred plane tests instead of a descent of the tree.
void AdaptiveEstimator::prove_lit_regions(Workspace& ws) const {
  ws.shaft_candidates.resize(kShaftLevels);  // once: the descent points into them
  for (size_t l = ws.first; l < ws.end; ++l)
    for (int y = 0; y < ws.grid.height; y += kShaftRegion)
      for (int x = 0; x < ws.grid.width; x += kShaftRegion)
        prove_lit_down(ws, x, y, std::min(kShaftRegion, ws.grid.width - x),
                       std::min(kShaftRegion, ws.grid.height - y), kShaftRegion, l, nullptr, 0);
}

void AdaptiveEstimator::prove_lit_down(Workspace& ws, int x0, int y0, int w, int h, int size,
                                       size_t l, const backend::TriangleList* outer,
                                       int depth) const {
  backend::TriangleList& candidates = ws.shaft_candidates[size_t(depth)];
  bool complete = false;
  if (prove_lit(ws, x0, y0, w, h, l, outer, candidates, complete, depth) ||
      size <= params_.shaft_smallest)
    return;
  if (!complete && size <= shaft_crowded_smallest()) return;  // crowded: the rays decide
  const backend::TriangleList* list = complete ? &candidates : nullptr;
  if (size > 4) {
    const int inner = size / 2;
    for (int y = y0; y < y0 + h; y += inner)
      for (int x = x0; x < x0 + w; x += inner)
        prove_lit_down(ws, x, y, std::min(inner, x0 + w - x), std::min(inner, y0 + h - y), inner, l,
                       list, depth + 1);
    return;
  }
  // A block's points one by one, its corners first: where none of them is proven the block
  // lies in a penumbra or an umbra wider than itself (the bunny's under a line light: 6% of
  // the points' shafts proved their point), and its other points are left to the rays.
  const int corners[4][2] = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
  bool any = false;
  for (const auto& c : corners) {
    const int x = x0 + c[0], y = y0 + c[1], p = ws.index(x, y);
    const LightResult& r = ws.result(p, l);
    if (!ws.point(p).valid || !open(r)) continue;  // done, or a repeated corner
    prove_lit_down(ws, x, y, 1, 1, 1, l, list, depth + 1);
    any = any || r.proven;
  }
  if (!any) return;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x)
      if ((x != x0 && x != x0 + w - 1) || (y != y0 && y != y0 + h - 1))  // not a corner
        prove_lit_down(ws, x, y, 1, 1, 1, l, list, depth + 1);
}

bool AdaptiveEstimator::prove_lit(Workspace& ws, int x0, int y0, int w, int h, size_t l,
                                  const backend::TriangleList* outer,
                                  backend::TriangleList& candidates, bool& complete,
                                  int depth) const {
  std::vector<const ShadingPoint*>& points = ws.shaft_points;
  points.clear();
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x)
      if (ws.point(ws.index(x, y)).valid && open(ws.result(ws.index(x, y), l)))
        points.push_back(&ws.point(ws.index(x, y)));
  if (points.empty()) return true;
  ++ws.counters.named[kShaftTests];
  Shaft& shaft = ws.shaft;
  shaft.reset(points, hulls_[l]);
  // A single point has no quarters to hand its list to: its first candidate settles it.
  const bool last = w == 1 && h == 1;
  if (outer) {
    candidates.clear();
    const backend::TriangleSpan all = outer->span();
    uint8_t* may = ws.shaft_may;
    for (size_t first = 0; first < all.count && !(last && !candidates.empty());
         first += Workspace::kShaftBatch) {
      const backend::TriangleSpan batch =
          all.sub(first, std::min(Workspace::kShaftBatch, all.count - first));
      shaft.which_may_block(batch, may);
      for (size_t i = 0; i < batch.count; ++i)
        if (may[i]) candidates.push_back((*outer)[first + i]);
    }
    complete = true;
  } else {
    // The tree's nodes a shaft may visit grow with the points it would prove: a 32x32
    // region's proof saves a thousand points' rays, a 4x4 block's sixteen.
    complete =
        occluders_->collect(shaft, last ? 0 : shaft_candidates(), shaft_node_budget(points.size()),
                            candidates, &ws.counters.named[kShaftNodes]);
  }
  if (!complete || !candidates.empty()) return false;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) {
      const int p = ws.index(x, y);
      LightResult& r = ws.result(p, l);
      if (!ws.point(p).valid || !open(r) || !above_facet(ws.point(p), hulls_[l])) continue;
      r.proven = true;
      ++ws.counters.named[kProvenLitPoints];
      ++ws.counters.named[kProven32 + depth];  // the levels: 32, 16, 8, 4, 1
    }
  return true;
}

// Whether the whole light (its hull) lies above a point's facet. Where part of it lies below,
// the facet itself blocks that part's rays (RayBatch::add_from_surface), which an empty shaft
// cannot prove away.
bool AdaptiveEstimator::above_facet(const ShadingPoint& p, const std::vector<Vec3>& hull) {
  for (Vec3 v : hull)
    if (!(dot(p.geometric_normal, v - p.shadow_origin) > 0)) return false;
  return true;
}

}  // namespace penumbra::integrator::adaptive
