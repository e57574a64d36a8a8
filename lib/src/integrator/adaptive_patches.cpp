// Patches: the initial grid shaped like the light or sized by the pivot's factor, the samples of
// each level (corner lattice or jittered), the noise measure and the classification of a level,
// inference along an edge, the mixed leaves' dither, and splits.

#include "adaptive_estimator.h"

namespace penumbra::integrator::adaptive {

// Initial patches, shaped like the light, split as the pivot sees them.
void AdaptiveEstimator::make_initial_patches(Workspace& ws, PacketSolve& ps) const {
  const lights::LightModel& light = *ps.light;
  const ShadingPoint& pv = ws.point(ps.packet->point[ps.pivot]);
  const AdaptiveParams& params = *ps.params;
  int count = params.initial_patches;
  if (params.illumination_threshold > 0)
    count = std::clamp(
        int(std::ceil(light.apparent_size(pv.position, pv.normal) / params.illumination_threshold)),
        1, AdaptiveParams::kMaxInitialPatches);
  int nu = count, nv = 1;
  if (ps.domain.has_axis(1)) {
    const lights::ParamRect whole;
    const double aspect = light.extent(whole, 0) / light.extent(whole, 1);
    nu = std::max(1, int(std::lround(std::sqrt(count * aspect))));
    nv = std::max(1, int(std::lround(double(count) / nu)));
  }
  ps.su = initial_cuts(light, pv, nu, 0);
  ps.tv = initial_cuts(light, pv, nv, 1);
  nu = int(ps.su.size()) - 1, nv = int(ps.tv.size()) - 1;  // one more with an offset
  ws.level.clear();
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i)
      ws.level.push_back({{ps.su[i], ps.su[i + 1], ps.tv[j], ps.tv[j + 1]}, 0, ps.next_id++, {}});
  ws.cache.clear();
}

// Step 1 of a level: the samples its patches need, tracing the new ones in one batch. Returns
// how many distinct samples the level has.
uint32_t AdaptiveEstimator::trace_level_samples(Workspace& ws, PacketSolve& ps,
                                                uint32_t level) const {
  const lights::LightModel& light = *ps.light;
  ws.patch_samples.assign(ws.level.size() * size_t(ps.per_patch), 0);
  uint32_t distinct = 0;
  // An interior packet of a block whose perimeter agreed on some positions (corner samples:
  // the perimeter's positions are these).
  const RingSamples* ring =
      ws.ring_reading && ps.corner ? &(*ws.ring_reading)[ps.l - ws.first] : nullptr;
  for (size_t pi = 0; pi < ws.level.size(); ++pi) {
    const Patch& patch = ws.level[pi];
    for (int b = 0; b < ps.domain.rows(ps.lattice); ++b)
      for (int a = 0; a < ps.lattice; ++a) {
        const auto [s, t] = sample_position(ps, patch, a, b);
        const auto key = light.canonical(s, t);
        auto [index, is_new] =
            ps.corner ? ws.cache.find_or_add(key[0], key[1]) : std::pair{ws.cache.add(s, t), true};
        Sample& smp = ws.cache[index];
        if (is_new) {
          const LaneMask trace = infer_from_edge(ws, ps, patch, s, t, smp.visible);
          // Asked only where a lane still needs a ray (edge inference may have answered all).
          const int known = ring && trace ? ring->agreed(key[0], key[1]) : -1;
          queue_sample(ws, *ps.packet, trace, ps.proven, light.point(s, t), &smp.visible, ps.batch,
                       known);
        }
        if (smp.level_stamp != level) {
          smp.level_stamp = level;
          ++distinct;
        }
        ws.patch_samples[pi * size_t(ps.per_patch) + size_t(b * ps.lattice + a)] = index;
      }
  }
  ps.batch.flush();
  return distinct;
}

// Step 3: classify every patch; split the mixed ones the measure says are too noisy, and
// accept the others (every lane with occluded samples loses that share of the patch).
// Returns false where a leaf contradicts the guard's probes (tolerance mode): the packet then
// takes the fallback.
bool AdaptiveEstimator::classify_level(Workspace& ws, PacketSolve& ps,
                                       const float* level_noise) const {
  const ShadingPoint& pv = ws.point(ps.packet->point[ps.pivot]);
  const AdaptiveParams& params = *ps.params;
  ws.next.clear();
  ws.dithers.clear();  // a level left for the fallback leaves its dithers untraced
  const bool dither = ps.corner && ps.k_side == 1 && params.leaf_dither;
  for (size_t pi = 0; pi < ws.level.size(); ++pi) {
    const Patch& patch = ws.level[pi];
    ++ws.counters.named[kPatchesVisited];
    const uint32_t* idx = &ws.patch_samples[pi * size_t(ps.per_patch)];
    LaneMask all = ps.active, none = ps.active;
    for (int q = 0; q < ps.per_patch; ++q) {
      const LaneMask v = ws.cache[idx[q]].visible;
      all &= v;
      none &= LaneMask(~v);
    }
    const LaneMask mixed = LaneMask(ps.active & ~all & ~none);
    ps.any_occluded |= LaneMask(ps.active & ~all);
    ps.any_visible |= LaneMask(ps.active & ~none);
    float decision_noise = 0;
    if (mixed) {
      float patch_noise[kMaxLanes];
      if (ps.corner) {
        std::copy(level_noise, level_noise + ps.n, patch_noise);
      } else {
        int d[kMaxLanes] = {};
        add_discontinuities(ws, ps, pi, d);
        for (int k = 0; k < ps.n; ++k) patch_noise[k] = float(d[k]) / float(ps.per_patch);
      }
      for (LaneMask m = mixed; m; m &= LaneMask(m - 1)) {
        const int k = __builtin_ctz(m);
        decision_noise = std::max(decision_noise, patch_noise[k]);
        ps.noise[k] = std::max(ps.noise[k], patch_noise[k]);
      }
    }
    // Mixed patches split down to the size floor; past it, only while the noise measure says
    // the reconstruction is unreliable (visibility flipping from sample to sample). In
    // tolerance mode the floor is the patch's share of the light rather than its depth.
    if (mixed && split_more(ps, pv, patch, decision_noise)) {
      split(*ps.light, pv, patch, ps.next_id, ws.next);
      ++ws.counters.named[kSubdivisions];
      continue;
    }
    if (params.split_tolerance > 0 && patch.depth > 0 &&
        leaf_contradicts_probes(ps, patch, all, none))
      return false;
    for (LaneMask m = LaneMask(ps.active & ~all); m; m &= LaneMask(m - 1)) {
      const int k = __builtin_ctz(m);
      int visible_count = 0;
      for (int q = 0; q < ps.per_patch; ++q) visible_count += (ws.cache[idx[q]].visible >> k) & 1;
      const ShadingPoint& p = ws.point(ps.packet->point[k]);
      const double factor = ps.light->approximate_factor(p.position, p.normal, patch.r);
      const double share = double(visible_count) / ps.per_patch;
      const double lobe = ps.glossy >> k & 1 ? lobe_share(ws, ps, k, patch) : 0.0;
      if (dither && (mixed >> k & 1)) {
        ws.dithers.push_back(leaf_dither(ws, ps, patch, idx, k, factor, lobe, share));
      } else {
        ps.deficit[k] += factor * (1.0 - share);
        ps.lobe_deficit[k] += lobe * (1.0 - share);
      }
    }
  }
  trace_dithers(ws, ps);
  return true;
}

// A patch's share of lane k's lobe: the specular counterpart of its factor, kept the same way.
double AdaptiveEstimator::lobe_share(const Workspace& ws, const PacketSolve& ps, int k,
                                     const Patch& patch) const {
  return ps.light->lobe_share(*ws.lobe(ps.packet->point[k]), ws.point(ps.packet->point[k]).position,
                              patch.r);
}

// Leaf dither (AdaptiveParams::leaf_dither): a mixed leaf's corners give its visible share
// in steps of a quarter, the same for neighbouring points, so a straight shadow edge crossing
// the lattice shows as bands. The lane's own sample at a random position u of the patch
// corrects the corners' estimate by v(u) - bilinear(u): unbiased (the bilinear interpolant's
// mean over the patch is the corners' share), and its error is each point's own, noise
// instead of steps.
AdaptiveEstimator::Workspace::LeafDither AdaptiveEstimator::leaf_dither(
    const Workspace& ws, const PacketSolve& ps, const Patch& patch, const uint32_t* idx, int k,
    double factor, double lobe, double share) const {
  const uint64_t h =
      mix64(ps.seed ^ (uint64_t(patch.id) * 0x9e3779b97f4a7c15ull) ^ (uint64_t(k + 1) << 58));
  const double x = to_unit_float(uint32_t(h)), y = to_unit_float(uint32_t(h >> 32));
  auto v = [&](int q) { return double((ws.cache[idx[q]].visible >> k) & 1); };
  // Corners in lattice order: (s0, t0), (s1, t0) and, on an area light, (s0, t1), (s1, t1).
  const double bilinear = ps.domain.has_axis(1) ? (1 - y) * ((1 - x) * v(0) + x * v(1)) +
                                                      y * ((1 - x) * v(2) + x * v(3))
                                                : (1 - x) * v(0) + x * v(1);
  const double s = patch.r.s0 + (patch.r.s1 - patch.r.s0) * x;
  const double t = ps.domain.t(patch.r.t0 + (patch.r.t1 - patch.r.t0) * y);
  return {k, factor, lobe, share - bilinear, s, t};
}

// Traces a level's leaf dithers and takes their shares.
void AdaptiveEstimator::trace_dithers(Workspace& ws, PacketSolve& ps) const {
  if (ws.dithers.empty()) return;
  uint64_t& tests = ws.counters.queries.visibility_tests;
  const uint64_t before = tests;
  for (Workspace::LeafDither& d : ws.dithers)
    queue_ray(ws, ps.packet->point[d.lane], ps.light->point(d.s, d.t), &d.seen, 1, ps.batch);
  ps.batch.flush();
  ws.counters.named[kTestsDither] += tests - before;
  for (const Workspace::LeafDither& d : ws.dithers) {
    const double hidden = 1.0 - (d.estimate + double(d.seen));
    ps.deficit[d.lane] += d.factor * hidden;
    ps.lobe_deficit[d.lane] += d.lobe * hidden;
  }
  ws.dithers.clear();
}

// Whether a mixed patch is split. Only mixed patches ask: tolerance mode's share is a closed
// form, not to be spent on the lit and dark ones.
bool AdaptiveEstimator::split_more(const PacketSolve& ps, const ShadingPoint& pv,
                                   const Patch& patch, float decision_noise) const {
  const AdaptiveParams& params = *ps.params;
  const bool noisy = decision_noise > params.noise_threshold;
  if (!(params.split_tolerance > 0))
    return patch.depth < params.max_depth ||
           (patch.depth < params.max_depth + params.noise_extra_depth && noisy);
  // Tolerance mode (AdaptiveParams::split_tolerance): the patch's share of the light's
  // unoccluded factor, as the pivot sees it.
  if (patch.depth >= AdaptiveParams::kMaxToleranceDepth) return false;
  const double total = ps.total[ps.pivot];
  const double share =
      total > 0 ? ps.light->approximate_factor(pv.position, pv.normal, patch.r) / total : 0;
  return share > params.split_tolerance / (noisy ? 1 << params.noise_extra_depth : 1);
}

// Cut positions of the initial grid along one axis.
std::vector<double> AdaptiveEstimator::initial_cuts(const lights::LightModel& light,
                                                    const ShadingPoint& pivot, int count,
                                                    int axis) const {
  std::vector<double> cuts(size_t(count) + 1);
  for (int i = 0; i <= count; ++i) cuts[size_t(i)] = double(i) / count;
  if (params_.lattice_offset > 0 && params_.split == PatchSplit::midpoint &&
      light.domain().has_axis(axis)) {
    // The grid shifted by the offset of a patch: count + 1 patches, the first and last
    // partial (a lattice none of whose points the unshifted one has).
    cuts.assign(1, 0.0);
    for (int i = 0; i < count; ++i) cuts.push_back((i + params_.lattice_offset) / count);
    cuts.push_back(1.0);
  }
  if (params_.split == PatchSplit::even && count > 1) {
    // Successive even splits of the remaining part keep each strip an equal share.
    for (int i = 1; i < count; ++i) {
      lights::ParamRect rest;
      (axis == 0 ? rest.s0 : rest.t0) = cuts[size_t(i) - 1];
      // Split off 1/(count-i+1) of the rest: repeated halving does not give thirds, so
      // bisection on the cut with the analytic factor does it directly.
      double lo = cuts[size_t(i) - 1], hi = 1;
      lights::ParamRect whole = rest;
      const double target = light.factor(pivot.position, pivot.normal, whole) / (count - i + 1);
      if (!(target > 0)) break;
      for (int it = 0; it < 14; ++it) {
        double m = 0.5 * (lo + hi);
        lights::ParamRect part = rest;
        (axis == 0 ? part.s1 : part.t1) = m;
        if (light.factor(pivot.position, pivot.normal, part) < target)
          lo = m;
        else
          hi = m;
      }
      cuts[size_t(i)] = 0.5 * (lo + hi);
    }
  }
  return cuts;
}

// Bisects a patch along its longer side (in world units), at the midpoint or evenly for the
// pivot.
void AdaptiveEstimator::split(const lights::LightModel& light, const ShadingPoint& pivot,
                              const Patch& patch, uint32_t& next_id,
                              std::vector<Patch>& out) const {
  const int axis =
      light.domain().has_axis(1) && light.extent(patch.r, 1) > light.extent(patch.r, 0) ? 1 : 0;
  const double lo = axis == 0 ? patch.r.s0 : patch.r.t0, hi = axis == 0 ? patch.r.s1 : patch.r.t1;
  const double cut = params_.split == PatchSplit::even
                         ? light.even_split(pivot.position, pivot.normal, patch.r, axis)
                         : 0.5 * (lo + hi);
  Patch a = patch, b = patch;
  a.parent = b.parent = patch.r;
  (axis == 0 ? a.r.s1 : a.r.t1) = cut;
  (axis == 0 ? b.r.s0 : b.r.t0) = cut;
  a.depth = b.depth = patch.depth + 1;
  a.id = next_id++;
  b.id = next_id++;
  out.push_back(a);
  out.push_back(b);
}

}  // namespace penumbra::integrator::adaptive
