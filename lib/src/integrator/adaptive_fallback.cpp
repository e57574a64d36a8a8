// The thin-occluder guard: probes from the pivot check the initial patches' corners, which can
// miss an occluder thinner than a patch; where they disagree, the points take the fallback:
// exact visibility where their shaft holds at most complex_exact triangles, else the ratio
// estimator (complex_samples scrambled-Sobol' samples).

#include "adaptive_estimator.h"
#include "exact_visibility.h"

namespace penumbra::integrator::adaptive {

// The fallback for light l at one point: exact from `candidates` when given and solvable, else
// the ratio estimator (analytic unoccluded factor times the sampled visible fraction), seeded by
// the pixel so images do not depend on threads.
// `total` is the point's unoccluded factor when the caller already has it (< 0: compute it).
void AdaptiveEstimator::solve_complex(Workspace& ws, int point, size_t l, double total,
                                      const backend::TriangleList* candidates) const {
  const ShadingPoint& p = ws.point(point);
  LightResult& r = ws.result(point, l);
  r.total = total >= 0 ? total : factor_total(l, p);
  r.solved = r.complex = true;
  r.status = Status::none;
  r.visible = 0;
  r.lobe_visible = -1;
  if (!(r.total > 0)) return;
  if (r.proven) {  // every sample would pass: the ratio estimate is the closed form
    r.visible = r.total;
    r.status = Status::lit;
    ++ws.counters.named[kComplexPoints];
    return;
  }
  if (candidates && solve_exactly(ws, point, l, *candidates, r)) {
    ++ws.counters.named[kComplexPoints];
    return;
  }
  const uint64_t seed = mix64(pixel_seed(ws.seed, uint32_t(ws.grid.x0 + point % ws.grid.width),
                                         uint32_t(ws.grid.y0 + point / ws.grid.width),
                                         uint32_t(ws.grid.seed_stream() * 64 + l)) ^
                              0x9e3779b97f4a7c15ull);
  const uint64_t before = ws.counters.queries.visibility_tests;
  const shading::GlossyLobe* lobe = ws.lobe(point);
  const SampledVisibility v =
      sample_visibility(*lights_[l], p, seed, params_.fallback_samples(lights_[l]->domain()), rays_,
                        ws.counters.queries, &ws.tests[size_t(point)], lobe);
  ws.counters.named[kTestsFallback] += ws.counters.queries.visibility_tests - before;
  const double f = v.fraction();
  r.visible = r.total * f;
  // A glossy point's lobe sees the light through the same samples, weighted by itself (the
  // ratio estimator's Heitz 2018 form): where the visible part is off the lobe's peak, the
  // diffuse fraction would overstate it several times.
  if (lobe) r.lobe_visible = lights_[l]->lobe_share(*lobe, p.position, {}) * v.lobe_fraction();
  r.status = f >= 1 ? Status::lit : (f <= 0 ? Status::umbra : Status::mixed);
  ++ws.counters.named[kComplexPoints];
}

void AdaptiveEstimator::solve_complex_points(Workspace& ws, const int* points, int count, size_t l,
                                             const double* totals) const {
  thread_local backend::TriangleList shared;
  thread_local std::vector<const ShadingPoint*> list;
  bool collected = false;
  if (exact_occluders_) {
    list.clear();
    for (int k = 0; k < count; ++k)
      if (ws.point(points[k]).valid) list.push_back(&ws.point(points[k]));
    collected = !list.empty() && collect_exact(ws, list, l, shared);
  }
  // Where their shaft is crowded, so are the points': they are sampled.
  for (int k = 0; k < count; ++k)
    solve_complex(ws, points[k], l, totals ? totals[k] : -1, collected ? &shared : nullptr);
}

// Exact first (exact_first): every point of the packet solved exactly from the triangles of
// the packet's shaft, before any ray; false where they are more than complex_exact.
bool AdaptiveEstimator::solve_packet_exactly(Workspace& ws, const Packet& packet, size_t l,
                                             const double* totals) const {
  thread_local backend::TriangleList shared;
  thread_local std::vector<const ShadingPoint*> points;
  points.clear();
  for (int k = 0; k < packet.count; ++k)
    if (ws.point(packet.point[k]).valid) points.push_back(&ws.point(packet.point[k]));
  if (points.empty() || !collect_exact(ws, points, l, shared)) return false;
  for (int k = 0; k < packet.count; ++k) solve_complex(ws, packet.point[k], l, totals[k], &shared);
  return true;
}

// The triangles that may block light l from `points`, at most complex_exact of them, found
// within kExactNodes of the occluder tree's nodes; false where there are more.
bool AdaptiveEstimator::collect_exact(Workspace& ws, const std::vector<const ShadingPoint*>& points,
                                      size_t l, backend::TriangleList& out) const {
  return collect_shaft_triangles(*exact_occluders_, points, hulls_[l],
                                 size_t(params_.complex_exact), AdaptiveParams::kExactNodes, out,
                                 &ws.counters.named[kShaftNodes]);
}

// The complex point's light in closed form from `candidates` (exact_visibility.h). False where
// their shadows cut the light too finely: the point is then sampled.
bool AdaptiveEstimator::solve_exactly(Workspace& ws, int point, size_t l,
                                      const backend::TriangleList& candidates,
                                      LightResult& r) const {
  const ShadingPoint& p = ws.point(point);
  const ExactVisibility v = exact_visibility(*lights_[l], hulls_[l], p, candidates, ws.lobe(point));
  if (!v.solved) return false;
  r.visible = std::min(r.total, v.factor);
  r.lobe_visible = v.lobe;
  const double f = r.visible / r.total;
  r.status = f >= 1 - 1e-9 ? Status::lit : (f <= 0 ? Status::umbra : Status::mixed);
  ++ws.counters.named[kComplexExact];
  return true;
}

// Lanes for which a probe (a scrambled-Sobol' point of the light) disagrees with the initial
// patch it falls in: occluded where every corner is visible, or the reverse. The pivot's
// probes are kept (PacketSolve::probe_*) for the leaves' check in tolerance mode.
LaneMask AdaptiveEstimator::probe_disagreements(Workspace& ws, PacketSolve& ps) const {
  const lights::LightModel& light = *ps.light;
  const LaneMask active = LaneMask(1u << ps.pivot);
  const int count = params_.complex_probes;
  const int nu = int(ps.su.size()) - 1, nv = int(ps.tv.size()) - 1;
  LaneMask seen[16] = {}, all[16], none[16];
  const uint64_t probe_seed = mix64(ps.seed ^ 0x5bd1e995u);
  // Only tolerance mode checks the leaves against the probes; otherwise a probe in a patch
  // whose corners disagree for the pivot can contradict nothing, and takes no ray.
  const bool for_leaves = ps.params->split_tolerance > 0;
  for (int q = 0; q < count; ++q) {
    const Sample2 u = sobol2(uint32_t(q), probe_seed);
    const double s = u.u, t = ps.domain.t(u.v);
    const int i = std::clamp(
        int(std::upper_bound(ps.su.begin(), ps.su.end(), s) - ps.su.begin()) - 1, 0, nu - 1);
    const int j = std::clamp(
        int(std::upper_bound(ps.tv.begin(), ps.tv.end(), t) - ps.tv.begin()) - 1, 0, nv - 1);
    const size_t patch = size_t(ps.domain.has_axis(1) ? j * nu + i : i);
    const uint32_t* idx = &ws.patch_samples[patch * size_t(ps.per_patch)];
    all[q] = none[q] = active;
    for (int c = 0; c < ps.per_patch; ++c) {
      all[q] &= ws.cache[idx[c]].visible;
      none[q] &= LaneMask(~ws.cache[idx[c]].visible);
    }
    ps.probe_s[q] = s, ps.probe_t[q] = t;
    if (for_leaves || (all[q] | none[q]))
      queue_sample(ws, *ps.packet, active, ps.proven, light.point(s, t), &seen[q], ps.batch);
  }
  ps.batch.flush();
  ps.probes = for_leaves ? count : 0;  // the leaves' check reads only probes that were traced
  LaneMask disagree = 0;
  for (int q = 0; q < count; ++q) {
    ps.probe_seen[q] = seen[q] & active;
    disagree |= LaneMask((all[q] & ~seen[q]) | (none[q] & seen[q]));
  }
  return LaneMask(disagree & active);
}

// Tolerance mode's guard on the leaves: a patch accepted as lit (or dark) for the pivot that
// holds a probe which was occluded (or saw the light) hides an occluder between its corners.
// With few initial patches most are mixed at first, so the first level's check alone would
// let thin occluders through in their halves (measured on the grille, docs/BENCHMARKS_HISTORY.md).
bool AdaptiveEstimator::leaf_contradicts_probes(const PacketSolve& ps, const Patch& patch,
                                                LaneMask all, LaneMask none) const {
  const LaneMask pivot = LaneMask(1u << ps.pivot);
  if (!((all | none) & pivot)) return false;  // mixed for the pivot: nothing to contradict
  const bool lit = all & pivot;
  for (int q = 0; q < ps.probes; ++q)
    if (ps.probe_seen[q] != lit && ps.probe_s[q] >= patch.r.s0 && ps.probe_s[q] <= patch.r.s1 &&
        ps.domain.covers_t(patch.r, ps.probe_t[q]))
      return true;
  return false;
}

}  // namespace penumbra::integrator::adaptive
