// Packets and the pivot: the coherent points of a 4x4 block (one mesh, close normals, close
// together for the light) share one decision per patch, driven by the pivot, and trace their
// rays 16 wide; incoherent ones are solved point by point.

#include "adaptive_estimator.h"

namespace penumbra::integrator::adaptive {

// Solves `points` for the lights flagged in `lights`, in packets of up to 16 coherent points
// (or one point each when packets are off or the points are not coherent).
void AdaptiveEstimator::solve_points(Workspace& ws, const std::vector<int>& points,
                                     const std::vector<bool>& lights) const {
  for (size_t l = ws.first; l < ws.end; ++l) {
    if (!lights[l]) continue;
    for (size_t start = 0; start < points.size(); start += kMaxLanes) {
      // A light's major and minor points (light selection) are solved as separate packets.
      Packet packets[2];
      for (size_t i = start; i < std::min(points.size(), start + kMaxLanes); ++i)
        if (ws.point(points[i]).valid && !ws.result(points[i], l).solved) {
          Packet& packet = packets[ws.result(points[i], l).coarse];
          packet.point[packet.count++] = points[i];
        }
      for (const Packet& packet : packets) solve_packet_or_points(ws, packet, l);
    }
  }
}

void AdaptiveEstimator::solve_packet_or_points(Workspace& ws, const Packet& packet,
                                               size_t l) const {
  if (packet.count == 0) return;
  // Every lane proven: what the packet would give, the closed form, without its bookkeeping.
  bool all_proven = true;
  for (int i = 0; i < packet.count; ++i) all_proven &= ws.result(packet.point[i], l).proven;
  if (all_proven) {
    for (int i = 0; i < packet.count; ++i) {
      LightResult& r = ws.result(packet.point[i], l);
      if (!r.preset) r.total = factor_total(l, ws.point(packet.point[i]));
      r.total = std::max(0.0, r.total);
      r.visible = r.total;
      r.status = r.total > 0 ? Status::lit : Status::none;
      r.noise = 0;
      r.solved = true;
      if (ws.ring_recording) (*ws.ring_recording)[l - ws.first].count_point(true);
    }
    return;
  }
  if (params_.packets && packet.count > 1 && coherent(ws, packet, l)) {
    ++ws.counters.named[kCoherentPackets];
    solve_packet(ws, packet, l);
    return;
  }
  if (packet.count > 1) ++ws.counters.named[kSplitPackets];
  for (int i = 0; i < packet.count; ++i) {
    Packet single;
    single.count = 1;
    single.point[0] = packet.point[i];
    solve_packet(ws, single, l);
  }
}

// Points that can share patch decisions: one surface, similar normals, close together
// relative to their distance from the light.
bool AdaptiveEstimator::coherent(const Workspace& ws, const Packet& packet, size_t l) const {
  const ShadingPoint& ref = ws.point(packet.point[0]);
  const Vec3 centre = lights_[l]->point(0.5, 0.5);
  const float reach = 0.25f * length(centre - ref.position);
  for (int i = 1; i < packet.count; ++i) {
    const ShadingPoint& p = ws.point(packet.point[i]);
    if (p.mesh != ref.mesh || dot(p.normal, ref.normal) < 0.8f ||
        length(p.position - ref.position) > reach)
      return false;
  }
  return true;
}

// The heart: adaptive subdivision of light l for the points of one packet. Each level traces
// the samples its patches need, checks the corners against the guard's probes (first level),
// measures the noise, then classifies every patch: split it, or accept its visible share.
void AdaptiveEstimator::solve_packet(Workspace& ws, const Packet& packet, size_t l) const {
  PacketSolve ps(rays_, ws.counters.queries);
  start_packet(ws, packet, l, ps);
  if (!ps.active) return finish_packet(ws, ps, false);
  if (ps.params->exact_first == ExactFirst::on && exact_occluders_ &&
      solve_packet_exactly(ws, packet, l, ps.total)) {
    if (ws.ring_recording) (*ws.ring_recording)[l - ws.first].spoil();
    return;
  }
  make_initial_patches(ws, ps);
  uint64_t& tests = ws.counters.queries.visibility_tests;
  for (uint32_t level = 1; !ws.level.empty(); ++level) {
    // Where the tests go: a level's patches all have depth level - 1.
    const uint64_t before = tests;
    const uint32_t distinct = trace_level_samples(ws, ps, level);
    ws.counters.named[level == 1                                    ? kTestsInitial
                      : level - 1 <= uint32_t(ps.params->max_depth) ? kTestsSplit
                                                                    : kTestsNoise] +=
        tests - before;
    const uint64_t before_probes = tests;
    // Occluders thinner than the initial patches, which the corners missed: the packet takes
    // the fallback. Probed from the pivot alone: the packet's points are coherent, so they see
    // the same occluders, and 16 probes cost one ray per probe rather than 16.
    if (level == 1 && ps.corner && ps.params->complex_samples > 0 &&
        ps.params->complex_probes > 0 && probe_disagreements(ws, ps)) {
      ws.counters.named[kTestsProbes] += tests - before_probes;
      solve_complex_points(ws, packet.point, packet.count, l, ps.total);
      if (ws.ring_recording) (*ws.ring_recording)[l - ws.first].spoil();
      return;
    }
    ws.counters.named[kTestsProbes] += tests - before_probes;
    float level_noise[kMaxLanes] = {};
    if (ps.corner) corner_noise(ws, ps, distinct, level_noise);
    if (!classify_level(ws, ps, level_noise)) {
      solve_complex_points(ws, packet.point, packet.count, l, ps.total);
      if (ws.ring_recording) (*ws.ring_recording)[l - ws.first].spoil();
      return;
    }
    std::swap(ws.level, ws.next);
  }
  if (ws.ring_recording) record_ring(ws, ps);
  finish_packet(ws, ps, true);
}

// A perimeter packet's samples into its block's ring (every lane is a perimeter point).
void AdaptiveEstimator::record_ring(Workspace& ws, const PacketSolve& ps) const {
  RingSamples& ring = (*ws.ring_recording)[ps.l - ws.first];
  if (!ps.corner) return ring.spoil();  // jittered samples are the packet's own
  const LaneMask traced = LaneMask(ps.active & ~ps.proven);
  for (int k = 0; k < ps.n; ++k)
    if (ps.active >> k & 1) ring.count_point(!(traced >> k & 1));
  const uint32_t points = uint32_t(__builtin_popcount(traced));
  if (points == 0) return;
  for (uint32_t i = 0; i < ws.cache.size(); ++i) {
    const Sample& smp = ws.cache[i];
    ring.add(smp.s, smp.t, points, uint32_t(__builtin_popcount(smp.visible & traced)));
  }
}

// Every lane's unoccluded factor, the active lanes (those the light reaches) and the pivot
// (the lane that sees most of the light), and the sampling layout.
void AdaptiveEstimator::start_packet(Workspace& ws, const Packet& packet, size_t l,
                                     PacketSolve& ps) const {
  ps.light = lights_[l].get();
  ps.params = ws.result(packet.point[0], l).coarse ? &coarse_ : &params_;
  ps.packet = &packet;
  ps.l = l;
  ps.n = packet.count;
  for (int k = 0; k < ps.n; ++k) {
    const LightResult& r = ws.result(packet.point[k], l);
    ps.total[k] = r.preset ? r.total : factor_total(l, ws.point(packet.point[k]));
    if (ps.total[k] > 0) ps.active |= LaneMask(1u << k);
    if (r.proven) ps.proven |= LaneMask(1u << k);
    if (ps.total[k] > ps.total[ps.pivot]) ps.pivot = k;
    if (const shading::GlossyLobe* lobe = ws.lobe(packet.point[k])) {
      ps.glossy |= LaneMask(1u << k);
      ps.lobe_total[k] =
          ps.total[k] > 0
              ? ps.light->lobe_share(*lobe, ws.point(packet.point[k]).position, lights::ParamRect{})
              : 0.0;
    }
  }
  ps.seed = pixel_seed(ws.seed, uint32_t(ws.grid.x0 + packet.point[0] % ws.grid.width),
                       uint32_t(ws.grid.y0 + packet.point[0] / ws.grid.width),
                       uint32_t(ws.grid.seed_stream() * 64 + l));
  ps.corner = params_.patch_samples == PatchSamples::corner;
  ps.k_side = params_.samples_per_patch;
  ps.lattice = ps.corner ? (ps.k_side + 1) : ps.k_side;
  ps.domain = ps.light->domain();
  ps.per_patch = ps.domain.samples(ps.lattice);
}

// Writes every lane's result.
void AdaptiveEstimator::finish_packet(Workspace& ws, const PacketSolve& ps, bool with_noise) const {
  for (int k = 0; k < ps.n; ++k) {
    LightResult& r = ws.result(ps.packet->point[k], ps.l);
    r.solved = true;
    r.total = ps.total[k];
    const bool on = ps.active & (1u << k);
    r.visible = on ? std::clamp(ps.total[k] - ps.deficit[k], 0.0, ps.total[k]) : 0.0;
    const bool occ = ps.any_occluded & (1u << k), vis = ps.any_visible & (1u << k);
    r.status = !on ? Status::none : (!occ ? Status::lit : (!vis ? Status::umbra : Status::mixed));
    // Exact where every sample agreed: the sum of deficits would leave rounding residue.
    if (r.status == Status::umbra) r.visible = 0;
    if (r.status == Status::lit) r.visible = ps.total[k];
    r.noise = with_noise ? ps.noise[k] : 0.0f;
    r.lobe_visible = -1;
    if (ps.glossy >> k & 1)
      r.lobe_visible =
          r.status == Status::lit ? ps.lobe_total[k]
          : r.status == Status::mixed
              ? std::clamp(ps.lobe_total[k] - ps.lobe_deficit[k], 0.0, ps.lobe_total[k])
              : 0.0;
  }
}

}  // namespace penumbra::integrator::adaptive
