#pragma once
// The adaptive linear/area-light estimator (docs/DESIGN.md §2, with the changes §2.10 measured).
//
// For each light and each set of points (a "packet": up to 16 points of a 4x4 pixel block, or
// one point), the light's parameter domain is split into patches; a few visibility samples per
// patch classify it for every point as lit (all samples visible), dark (none) or mixed. Lit
// patches cost nothing more: a point's result starts from its analytic unoccluded factor and
// subtracts deficits, so only patches with occluded samples evaluate their own closed form.
// Mixed patches are split while the noise measure is above the threshold and the patch is above
// the size floor; the packet makes one decision per patch (split when any point is mixed), while
// every point accumulates its own visibility and its own analytic patch factors.
//
// Sample placement:
//  - corner (default): samples on a lattice that includes the patch corners, so neighbouring
//    patches share them and a split adds only the new lattice points (2 for a rect bisection at
//    k = 1, 1 for a line). Results are cached per packet and light by parameter position.
//  - jittered: the paper's literal reading, k x k stratified jittered samples inside each patch,
//    not shared; a split draws new ones.
//
// Noise measure: discontinuities per sample. Corner mode takes it over the whole light at the
// current subdivision level (adjacent lattice pairs of that level's patches that differ, over the
// distinct samples of that level); jittered mode over each patch's own k x k samples.
//
// On top, per N x N pixel block: the block's perimeter is shaded first; for each light where the
// whole perimeter is lit (or umbra) and the block is one smooth surface, the interior takes the
// analytic value (or zero) without rays. Optionally, boundary-value illumination fills the
// inner 2x2 points of a 4x4 block from its 12 boundary points where those vary smoothly.
//
// The estimator is one class in parts, a file each: adaptive.cpp (the light job and the sky),
// adaptive_blocks.cpp (blocks, ring and edge inference, boundary values), adaptive_packets.cpp
// (packets and the pivot), adaptive_patches.cpp (patches, their samples, the noise measure and
// splits), adaptive_fallback.cpp (the thin-occluder guard) and adaptive_shafts.cpp (the shaft
// proofs).

#include <x86intrin.h>

#include <algorithm>
#include <array>
#include <optional>

#include "../lights/light_model.h"
#include "../shading/glossy_lobe.h"
#include "adaptive_params.h"
#include "direct_light_estimator.h"
#include "light_estimator.h"
#include "ray_batch.h"
#include "ring_samples.h"
#include "sample_cache.h"
#include "sampled_visibility.h"
#include "sampler.h"
#include "shaft.h"

namespace penumbra::integrator::adaptive {

constexpr int kMaxLanes = 16;

// What the estimator counts, reported by name in the render statistics.
enum Counter {
  kPatchesVisited,      // patches whose visibility was classified
  kSubdivisions,        // patches split
  kCoherentPackets,     // 4x4 packets traced together
  kSplitPackets,        // packets split into single points
  kInterpolatedPoints,  // inner points solved by boundary-value interpolation
  kClassifiedPoints,    // block-interior points their block's perimeter decided (no rays)
  kComplexPoints,       // points x lights solved by the guard's fallback (sampled or exact)
  kShaftTests,          // shafts tested (regions x lights)
  kProvenLitPoints,     // points x lights an empty shaft proved lit (no rays)
  kShaftNodes,          // occluder-tree nodes the shaft tests visited
  kShaftNanoseconds,    // thread-nanoseconds the shaft tests took (not deterministic)
  kTestsInitial,        // visibility tests of the initial patches' samples
  kTestsSplit,          // ... of the samples of splits down to max_depth
  kTestsNoise,          // ... of the splits past max_depth that the noise measure asked for
  kTestsProbes,         // ... of the thin-occluder guard's probes
  kTestsFallback,       // ... of the ratio-estimator fallback
  kProven32,            // points x lights proven lit by a 32x32 region's shaft
  kProven16,            // ... by a 16x16 region's
  kProven8,             // ... by an 8x8 block's
  kProven4,             // ... by a 4x4 block's
  kProven1,             // ... by their own
  kRingInferred,        // samples x points a block's perimeter decided for its interior
  kTestsDither,         // visibility tests of the mixed leaves' own samples (leaf_dither)
  kComplexExact,        // of the complex points, those solved exactly (complex_exact)
  kCounterCount
};
inline const char* const kCounterNames[] = {
    "patches_visited",     "subdivisions",      "coherent_packets",  "split_packets",
    "interpolated_points", "classified_points", "complex_points",    "shaft_tests",
    "proven_lit_points",   "shaft_nodes",       "shaft_nanoseconds", "tests_initial",
    "tests_split",         "tests_noise",       "tests_probes",      "tests_fallback",
    "proven_by_32x32",     "proven_by_16x16",   "proven_by_8x8",     "proven_by_4x4",
    "proven_by_point",     "ring_inferred",     "tests_dither",      "complex_exact_points"};
static_assert(std::size(kCounterNames) == kCounterCount, "a name for every counter");
static_assert(kCounterCount + kSelectionCounterCount <= EstimatorCounters::kMaxNamed);

enum class Status : uint8_t { none, lit, umbra, mixed };

// What solving one light for one point gave.
struct LightResult {
  double total = 0;    // analytic unoccluded factor
  double visible = 0;  // estimated visible factor
  Status status = Status::none;
  float noise = 0;
  bool solved = false;
  bool complex = false;  // estimated by the ratio-estimator fallback
  bool preset = false;   // `total` was given by the light selection
  bool proven = false;   // a shaft proved it lit: its rays are not traced (they would all pass)
  bool coarse = false;   // a minor light of the selection: solved at the coarsest setting
  // A glossy point's share of its lobe that the light's visible patches carry (the packet's
  // patches, each its own closed form); < 0 where the visible part was found otherwise (block
  // inference, interpolation, the fallback): the light's whole share times fraction().
  double lobe_visible = -1;
};

struct Patch {
  lights::ParamRect r;
  int depth = 0;
  uint32_t id = 0;           // jittered mode: seeds the patch's samples
  lights::ParamRect parent;  // the patch it was split from (depth > 0)
};

// A set of points that share one decision per patch.
struct Packet {
  int count = 0;
  int point[kMaxLanes];  // indices into the grid
};

class AdaptiveEstimator final : public LightEstimator {
 public:
  static constexpr int kMinorInitialPatches = 4, kMinorMaxDepth = 2;

  AdaptiveEstimator(const Scene& scene, const LightModels& lights, const backend::RayQueries& rays,
                    const AdaptiveParams& p, EstimatorCache* cache);

  void solve(const LightJob& job) const override;

  // The sky, after the lights: where they outshine it, its error weighs less in the pixel, so
  // the point gets fewer patches (sky_scaling): rings and sectors by the square root of the
  // sky's share of what reaches the point. A ratio of two estimates, so it does not depend on
  // absolute intensity.
  void solve_sky(const PointGrid& grid, int i, uint64_t seed, const lights::Environment& sky,
                 EstimatorCounters& counters, DirectLight& out) const override;

  // Shaft culling's regions are 32x32 in image coordinates: tiles hold them whole.
  int tile_alignment() const override;
  std::vector<std::string> counter_names() const override;
  std::vector<ParameterSetting> parameters() const override;

 private:
  // The lights first .. end - 1 of a tile's points: their results and the scratch space.
  struct Workspace {
    // Every result starts solved (a light not asked for at a point is another's, the tail's or
    // none); open_tasks opens those asked for.
    Workspace(const PointGrid& g, size_t first_light, size_t lights, uint64_t s,
              EstimatorCounters& c)
        : grid(g),
          first(first_light),
          end(first_light + lights),
          light_count(lights),
          seed(s),
          counters(c),
          results(result_storage()),
          tests(size_t(g.width) * size_t(g.height), 0) {
      LightResult start;
      start.solved = true;
      results.assign(size_t(g.width) * size_t(g.height) * lights, start);
    }
    // The results' storage, reused from call to call on each thread (a tile's results are
    // megabytes; allocating them anew each time faulted their pages in every time).
    static std::vector<LightResult>& result_storage() {
      thread_local std::vector<LightResult> storage;
      return storage;
    }
    LightResult& result(int point, size_t light) {
      return results[size_t(point) * light_count + (light - first)];
    }
    const ShadingPoint& point(int i) const { return grid.points[i]; }
    int index(int x, int y) const { return y * grid.width + x; }

    const PointGrid& grid;
    size_t first, end;  // the lights, by their index in the scene
    size_t light_count;
    uint64_t seed;
    EstimatorCounters& counters;
    std::vector<LightResult>& results;
    std::vector<uint32_t> tests;
    // Per point: its specular lobe, where it has one (open_tasks makes them; empty when no
    // point of the grid is glossy).
    std::vector<std::optional<shading::GlossyLobe>> lobes;
    const shading::GlossyLobe* lobe(int point) const {
      return lobes.empty() || !lobes[size_t(point)] ? nullptr : &*lobes[size_t(point)];
    }
    SampleCache cache;
    std::vector<Patch> level, next;
    std::vector<uint32_t> patch_samples;  // per patch of the level: its sample indices
    // A level's mixed leaves that take a sample of their own per point (leaf_dither).
    struct LeafDither {
      int lane;
      double factor;      // the patch's unoccluded factor at the lane's point
      double lobe;        // ... and its share of the point's lobe (glossy points)
      double estimate;    // the corners' share, less their bilinear value at the sample
      double s, t;        // the lane's own sample
      LaneMask seen = 0;  // bit 0: the sample sees the light
    };
    std::vector<LeafDither> dithers;
    // Per light of the chunk, what a block's perimeter saw (ring_inference): recorded while
    // the perimeter is solved, read while its interior is.
    std::vector<RingSamples> ring;
    std::vector<RingSamples>* ring_recording = nullptr;      // the tables packets write, if any
    const std::vector<RingSamples>* ring_reading = nullptr;  // ... and those they read
    std::vector<const ShadingPoint*> shaft_points;  // a region's unsolved points, for its shaft
    std::vector<backend::TriangleList> shaft_candidates;  // per level of the descent
    Shaft shaft;                                          // reused: keeps its storage
    // Candidates are tested against a shaft this many at once (a multiple of backend::kLanes).
    static constexpr size_t kShaftBatch = 64;
    uint8_t shaft_may[kShaftBatch];  // which of a batch may block the shaft
  };

  // Opens the job's tasks for solving; the factors the selection computed are taken as they
  // are.
  static void open_tasks(Workspace& ws, const LightJob& job);

  // ---- shafts -------------------------------------------------------------------------------

  static constexpr int kShaftRegion = 32, kShaftLevels = 5;  // 32, 16, 8, 4, 1
  // How far a shaft searches before its region counts as crowded (AdaptiveParams::shaft_effort,
  // E): its list of possible occluders holds at most 256 E triangles (past it, its quarters ask
  // the tree again), and its descent of the occluder tree visits at most E nodes per point it
  // would prove, and at least 64. Crowded regions of 8x8 and smaller leave their points to the
  // rays; from E = 4 those of 8x8 try their 4x4 blocks, from E = 16 those of 4x4 their points.
  size_t shaft_candidates() const { return 256 * size_t(params_.shaft_effort); }
  uint64_t shaft_node_budget(size_t points) const;
  int shaft_crowded_smallest() const {
    return params_.shaft_effort >= 16 ? 1 : params_.shaft_effort >= 4 ? 4 : 8;
  }

  // Every 32x32 region of the tile, for every light: proven lit as a whole, else by quarters
  // down to 4x4 blocks and then point by point. A region's shaft collects the triangles that may
  // block it, and the shafts inside it test only those: the Haines-Wallace candidate list, which
  // makes a point's own shaft (the pyramid of its rays, exact but for the triangles' own
  // planes) cost a few hundred plane tests instead of a descent of the tree.
  void prove_lit_regions(Workspace& ws) const;

  void prove_lit_down(Workspace& ws, int x0, int y0, int w, int h, int size, size_t l,
                      const backend::TriangleList* outer, int depth) const;

  // When nothing in the shaft from the region's points to light l can block a ray, they are lit
  // by all of it. A proven point is still solved with its packet and block, as a passenger: its
  // lanes take "visible" for every sample without a ray, which is what tracing would give, so
  // its neighbours' shared decisions, seeds and pivots are those of a render without shafts and
  // no pixel changes. Packets and blocks of proven points only cost no ray at all.
  // `outer`, when given, holds every triangle that may block an enclosing region; `candidates`
  // gets those that may block this one (`complete` when they are all there).
  static bool open(const LightResult& r) { return !r.solved && !r.proven; }
  bool prove_lit(Workspace& ws, int x0, int y0, int w, int h, size_t l,
                 const backend::TriangleList* outer, backend::TriangleList& candidates,
                 bool& complete, int depth) const;

  // Whether the whole light (its hull) lies above a point's facet. Where part of it lies below,
  // the facet itself blocks that part's rays (RayBatch::add_from_surface), which an empty shaft
  // cannot prove away.
  static bool above_facet(const ShadingPoint& p, const std::vector<Vec3>& hull);

  // ---- blocks -------------------------------------------------------------------------------

  void solve_block(Workspace& ws, int bx, int by, int w, int h) const;

  // Solves a block's perimeter for `lights`, writing what its points saw into `record` when
  // given (ring inference).
  void solve_ring(Workspace& ws, const std::vector<int>& points, const std::vector<bool>& lights,
                  std::vector<RingSamples>* record) const;

  // A 4x4 (or smaller) packet: solved directly, or boundary first and the inner 2x2 by
  // boundary-value interpolation where that is safe.
  void solve_4x4(Workspace& ws, int x0, int y0, int w, int h,
                 const std::vector<bool>& lights) const;

  static double fraction(const LightResult& r) { return r.total > 0 ? r.visible / r.total : 1.0; }

  // One surface, gently curved: all points valid, on one mesh, normals within ~25 degrees.
  bool block_is_one_smooth_surface(const Workspace& ws, int x0, int y0, int w, int h) const;

  // The fallback for light l at one point: the ratio estimator (analytic unoccluded factor times
  // the sampled visible fraction), seeded by the pixel so images do not depend on threads.
  // `total` is the point's unoccluded factor when the caller already has it (< 0: compute it).
  // The fallback for light l at one point: solved exactly (complex_exact) from `candidates`
  // when given, else sampled.
  void solve_complex(Workspace& ws, int point, size_t l, double total = -1,
                     const backend::TriangleList* candidates = nullptr) const;
  // The fallback for every point of a packet (totals: their unoccluded factors, or null), or of
  // a block's interior: the exact solve's triangles collected once, from their shaft.
  void solve_complex_points(Workspace& ws, const int* points, int count, size_t l,
                            const double* totals) const;
  bool solve_packet_exactly(Workspace& ws, const Packet& packet, size_t l,
                            const double* totals) const;

  // ---- packets ------------------------------------------------------------------------------

  // Solves `points` for the lights flagged in `lights`, in packets of up to 16 coherent points
  // (or one point each when packets are off or the points are not coherent).
  void solve_points(Workspace& ws, const std::vector<int>& points,
                    const std::vector<bool>& lights) const;

  void solve_packet_or_points(Workspace& ws, const Packet& packet, size_t l) const;

  // Points that can share patch decisions: one surface, similar normals, close together
  // relative to their distance from the light.
  bool coherent(const Workspace& ws, const Packet& packet, size_t l) const;

  double factor_total(size_t l, const ShadingPoint& p) const {
    return lights_[l]->factor(p.position, p.normal, lights::ParamRect{});
  }

  // What solving one light for one packet carries from step to step.
  struct PacketSolve {
    PacketSolve(const backend::RayQueries& rays, backend::QueryCounters& counters)
        : batch(rays, counters) {}
    const lights::LightModel* light = nullptr;
    lights::ParamDomain domain;              // the light's (start_packet)
    const AdaptiveParams* params = nullptr;  // the estimator's, or the coarse ones (minor lights)
    const Packet* packet = nullptr;
    size_t l = 0;
    int n = 0, pivot = 0;
    double total[kMaxLanes], deficit[kMaxLanes] = {};
    // Glossy lanes: the light's share of the lobe, and what occluded patches take from it.
    LaneMask glossy = 0;
    double lobe_total[kMaxLanes] = {}, lobe_deficit[kMaxLanes] = {};
    float noise[kMaxLanes] = {};
    LaneMask active = 0, any_occluded = 0, any_visible = 0;
    LaneMask proven = 0;  // lanes a shaft proved lit: "visible" for every sample, no ray
    int probes = 0;       // the guard's probes, traced from the pivot (first level)
    double probe_s[16], probe_t[16];
    bool probe_seen[16];
    std::vector<double> su, tv;  // the initial grid's cuts
    uint32_t next_id = 1;
    uint64_t seed = 0;
    bool corner = true;
    int k_side = 1, lattice = 2, per_patch = 4;  // samples per patch side (k), lattice, patch
    RayBatch batch;
  };

  // Lanes for which a probe (a scrambled-Sobol' point of the light) disagrees with the initial
  // patch it falls in: occluded where every corner is visible, or the reverse. The pivot's
  // probes are kept (PacketSolve::probe_*) for the leaves' check in tolerance mode.
  LaneMask probe_disagreements(Workspace& ws, PacketSolve& ps) const;

  // Tolerance mode's guard on the leaves: a patch accepted as lit (or dark) for the pivot that
  // holds a probe which was occluded (or saw the light) hides an occluder between its corners.
  // With few initial patches most are mixed at first, so the first level's check alone would
  // let thin occluders through in their halves (measured on the grille,
  // docs/BENCHMARKS_HISTORY.md).
  bool leaf_contradicts_probes(const PacketSolve& ps, const Patch& patch, LaneMask all,
                               LaneMask none) const;

  // The heart: adaptive subdivision of light l for the points of one packet. Each level traces
  // the samples its patches need, checks the corners against the guard's probes (first level),
  // measures the noise, then classifies every patch: split it, or accept its visible share.
  void solve_packet(Workspace& ws, const Packet& packet, size_t l) const;

  // A perimeter packet's samples into its block's ring (every lane is a perimeter point).
  void record_ring(Workspace& ws, const PacketSolve& ps) const;

  // Every lane's unoccluded factor, the active lanes (those the light reaches) and the pivot
  // (the lane that sees most of the light), and the sampling layout.
  void start_packet(Workspace& ws, const Packet& packet, size_t l, PacketSolve& ps) const;

  // Writes every lane's result.
  void finish_packet(Workspace& ws, const PacketSolve& ps, bool with_noise) const;

  // Initial patches, shaped like the light, split as the pivot sees them.
  void make_initial_patches(Workspace& ws, PacketSolve& ps) const;

  // The position of lattice sample (a, b) of a patch: on the lattice through its corners, or
  // jittered inside (seeded by the packet and the patch, so lanes share positions).
  std::array<double, 2> sample_position(const PacketSolve& ps, const Patch& patch, int a,
                                        int b) const;

  // Step 1 of a level: the samples its patches need, tracing the new ones in one batch. Returns
  // how many distinct samples the level has.
  uint32_t trace_level_samples(Workspace& ws, PacketSolve& ps, uint32_t level) const;

  // Edge inference (AdaptiveParams::edge_inference): a new corner (s, t) of a split patch lies
  // on an edge of its parent, whose ends were traced at the level before. For the lanes where
  // the ends agree it takes their value; returns the lanes that still need a ray.
  LaneMask infer_from_edge(const Workspace& ws, const PacketSolve& ps, const Patch& patch, double s,
                           double t, LaneMask& visible) const;

  // Discontinuities of patch pi: adjacent lattice pairs whose visibility differs, for all lanes
  // at once (XOR of the pair's masks), counted into per-lane totals.
  void add_discontinuities(const Workspace& ws, const PacketSolve& ps, size_t pi,
                           int* per_lane) const;

  // Step 2, corner mode: the noise measure of the whole light at this level. On an area light,
  // interior lattice edges are shared by two patches and counted twice, hence the half (edges
  // on the light's boundary are counted once, so the measure reads a little low there); on a
  // line, every pair belongs to one segment.
  void corner_noise(const Workspace& ws, const PacketSolve& ps, uint32_t distinct,
                    float* level_noise) const;

  // Step 3: classify every patch; split the mixed ones the measure says are too noisy, and
  // accept the others (every lane with occluded samples loses that share of the patch).
  // Returns false where a leaf contradicts the guard's probes (tolerance mode): the packet then
  // takes the fallback.
  bool classify_level(Workspace& ws, PacketSolve& ps, const float* level_noise) const;

  // Leaf dither (AdaptiveParams::leaf_dither): a mixed leaf's corners give its visible share
  // in steps of a quarter, the same for neighbouring points, so a straight shadow edge crossing
  // the lattice shows as bands. The lane's own sample at a random position u of the patch
  // corrects the corners' estimate by v(u) - bilinear(u): unbiased (the bilinear interpolant's
  // mean over the patch is the corners' share), and its error is each point's own, noise
  // instead of steps.
  double lobe_share(const Workspace& ws, const PacketSolve& ps, int k, const Patch& patch) const;
  Workspace::LeafDither leaf_dither(const Workspace& ws, const PacketSolve& ps, const Patch& patch,
                                    const uint32_t* idx, int k, double factor, double lobe,
                                    double share) const;

  // Traces a level's leaf dithers and takes their shares.
  void trace_dithers(Workspace& ws, PacketSolve& ps) const;

  // Whether a mixed patch is split. Only mixed patches ask: tolerance mode's share is a closed
  // form, not to be spent on the lit and dark ones.
  bool split_more(const PacketSolve& ps, const ShadingPoint& pv, const Patch& patch,
                  float decision_noise) const;

  // Rays from every active lane to light point `target`. Lanes that see it below their horizon
  // count it visible: the closed forms already clipped that part away (counting it occluded
  // darkens grazing points). `known` (ring inference: 1 lit, 0 dark) answers for the lanes in
  // place of rays; -1 traces them.
  void queue_sample(Workspace& ws, const Packet& packet, LaneMask active, LaneMask proven,
                    Vec3 target, LaneMask* mask, RayBatch& batch, int known = -1) const;

  // One point's shadow ray to a light position, into `batch`. Below the point's horizon the
  // position counts as seen without a ray: the light's factor has no share there.
  void queue_ray(Workspace& ws, int point, Vec3 target, LaneMask* mask, LaneMask bit,
                 RayBatch& batch) const;

  // Cut positions of the initial grid along one axis.
  std::vector<double> initial_cuts(const lights::LightModel& light, const ShadingPoint& pivot,
                                   int count, int axis) const;

  // Bisects a patch along its longer side (in world units), at the midpoint or evenly for the
  // pivot.
  void split(const lights::LightModel& light, const ShadingPoint& pivot, const Patch& patch,
             uint32_t& next_id, std::vector<Patch>& out) const;

  const backend::RayQueries& rays_;
  AdaptiveParams params_;
  AdaptiveParams coarse_;  // the minor lights' (light selection)
  const LightModels& lights_;
  bool shafts() const { return occluders_ != nullptr; }
  std::shared_ptr<const backend::OccluderTree> occluders_;  // when shaft culling is on
  std::vector<std::vector<Vec3>> hulls_;                    // each light's hull, for its shafts
  // The exact solve of complex points (complex_exact): the same tree, shafts on or off.
  std::shared_ptr<const backend::OccluderTree> exact_occluders_;
  bool solve_exactly(Workspace& ws, int point, size_t l, const backend::TriangleList& candidates,
                     LightResult& r) const;
  bool collect_exact(Workspace& ws, const std::vector<const ShadingPoint*>& points, size_t l,
                     backend::TriangleList& out) const;
};

// The small steps every part takes per sample: here, so that they inline into each.

// Rays from every active lane to light point `target`. Lanes that see it below their horizon
// count it visible: the closed forms already clipped that part away (counting it occluded
// darkens grazing points). `known` (ring inference: 1 lit, 0 dark) answers for the lanes in
// place of rays; -1 traces them.
inline void AdaptiveEstimator::queue_sample(Workspace& ws, const Packet& packet, LaneMask active,
                                            LaneMask proven, Vec3 target, LaneMask* mask,
                                            RayBatch& batch, int known) const {
  *mask |= LaneMask(active & proven);
  active = LaneMask(active & ~proven);
  for (int k = 0; k < packet.count; ++k) {
    const LaneMask bit = LaneMask(1u << k);
    if (!(active & bit)) continue;
    if (known >= 0) {
      const ShadingPoint& p = ws.point(packet.point[k]);
      if (known == 1 || dot(p.normal, target - p.position) <= 0) *mask |= bit;
      ++ws.counters.named[kRingInferred];
    } else {
      queue_ray(ws, packet.point[k], target, mask, bit, batch);
    }
  }
}

// One point's shadow ray to a light position, into `batch`. Below the point's horizon the
// position counts as seen without a ray: the light's factor has no share there.
inline void AdaptiveEstimator::queue_ray(Workspace& ws, int point, Vec3 target, LaneMask* mask,
                                         LaneMask bit, RayBatch& batch) const {
  const ShadingPoint& p = ws.point(point);
  if (dot(p.normal, target - p.position) <= 0)
    *mask |= bit;
  else
    batch.add_from_surface(p.shadow_origin, p.horizon_point, p.horizon_normal, target, mask, bit,
                           &ws.tests[size_t(point)]);
}

// The position of lattice sample (a, b) of a patch: on the lattice through its corners, or
// jittered inside (seeded by the packet and the patch, so lanes share positions).
inline std::array<double, 2> AdaptiveEstimator::sample_position(const PacketSolve& ps,
                                                                const Patch& patch, int a,
                                                                int b) const {
  double s, t;
  if (ps.corner) {
    s = a == 0 ? patch.r.s0
               : (a == ps.k_side ? patch.r.s1
                                 : patch.r.s0 + (patch.r.s1 - patch.r.s0) * a / ps.k_side);
    t = b == 0 ? patch.r.t0
               : (b == ps.k_side ? patch.r.t1
                                 : patch.r.t0 + (patch.r.t1 - patch.r.t0) * b / ps.k_side);
  } else {
    const uint64_t h = mix64(ps.seed ^ (uint64_t(patch.id) << 16) ^ uint64_t(b * ps.lattice + a));
    s = patch.r.s0 + (patch.r.s1 - patch.r.s0) * (a + to_unit_float(uint32_t(h))) / ps.lattice;
    t = patch.r.t0 +
        (patch.r.t1 - patch.r.t0) * (b + to_unit_float(uint32_t(h >> 32))) / ps.lattice;
  }
  t = ps.domain.t(t);
  return {s, t};
}

// Edge inference (AdaptiveParams::edge_inference): a new corner (s, t) of a split patch lies
// on an edge of its parent, whose ends were traced at the level before. For the lanes where
// the ends agree it takes their value; returns the lanes that still need a ray.
inline LaneMask AdaptiveEstimator::infer_from_edge(const Workspace& ws, const PacketSolve& ps,
                                                   const Patch& patch, double s, double t,
                                                   LaneMask& visible) const {
  // (edge_inference_depth >= 1: the initial patches, depth 0, have no parent.)
  if (!ps.params->edge_inference || !ps.corner || ps.k_side != 1 ||
      patch.depth < ps.params->edge_inference_depth)
    return ps.active;
  const lights::ParamRect& up = patch.parent;
  // The split ran across the axis whose range the child lost.
  const bool across_s = patch.r.s0 != up.s0 || patch.r.s1 != up.s1;
  const double s0 = across_s ? up.s0 : s, s1 = across_s ? up.s1 : s;
  const double t0 = across_s ? t : up.t0, t1 = across_s ? t : up.t1;
  const auto k0 = ps.light->canonical(s0, t0), k1 = ps.light->canonical(s1, t1);
  const int64_t e0 = ws.cache.find(k0[0], k0[1]), e1 = ws.cache.find(k1[0], k1[1]);
  if (e0 < 0 || e1 < 0) return ps.active;  // not an edge of traced corners: trace it
  const LaneMask m0 = ws.cache[uint32_t(e0)].visible, m1 = ws.cache[uint32_t(e1)].visible;
  const LaneMask agree = LaneMask(ps.active & ~(m0 ^ m1));
  visible |= LaneMask(agree & m0);
  return LaneMask(ps.active & ~agree);
}

// Discontinuities of patch pi: adjacent lattice pairs whose visibility differs, for all lanes
// at once (XOR of the pair's masks), counted into per-lane totals.
inline void AdaptiveEstimator::add_discontinuities(const Workspace& ws, const PacketSolve& ps,
                                                   size_t pi, int* per_lane) const {
  const uint32_t* idx = &ws.patch_samples[pi * size_t(ps.per_patch)];
  auto mask = [&](int a, int b) { return ws.cache[idx[b * ps.lattice + a]].visible; };
  auto count = [&](LaneMask differ) {
    for (differ &= ps.active; differ; differ &= LaneMask(differ - 1))
      ++per_lane[__builtin_ctz(differ)];
  };
  for (int b = 0; b < ps.domain.rows(ps.lattice); ++b)
    for (int a = 0; a + 1 < ps.lattice; ++a) count(LaneMask(mask(a, b) ^ mask(a + 1, b)));
  if (ps.domain.has_axis(1))
    for (int b = 0; b + 1 < ps.lattice; ++b)
      for (int a = 0; a < ps.lattice; ++a) count(LaneMask(mask(a, b) ^ mask(a, b + 1)));
}

// Step 2, corner mode: the noise measure of the whole light at this level. On an area light,
// interior lattice edges are shared by two patches and counted twice, hence the half (edges
// on the light's boundary are counted once, so the measure reads a little low there); on a
// line, every pair belongs to one segment.
inline void AdaptiveEstimator::corner_noise(const Workspace& ws, const PacketSolve& ps,
                                            uint32_t distinct, float* level_noise) const {
  int d[kMaxLanes] = {};
  for (size_t pi = 0; pi < ws.level.size(); ++pi) add_discontinuities(ws, ps, pi, d);
  const float share = ps.domain.pair_share();
  for (int k = 0; k < ps.n; ++k)
    level_noise[k] = distinct ? share * float(d[k]) / float(distinct) : 0.0f;
}

}  // namespace penumbra::integrator::adaptive
