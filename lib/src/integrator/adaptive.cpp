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

#include <x86intrin.h>

#include <algorithm>
#include <array>

#include "../lights/light_model.h"
#include "adaptive_params.h"
#include "direct_light_estimator.h"
#include "light_set_estimator.h"
#include "penumbra/stopwatch.h"
#include "ray_batch.h"
#include "ring_samples.h"
#include "sample_cache.h"
#include "sampled_visibility.h"
#include "sampler.h"
#include "shaft.h"

namespace penumbra::integrator {
namespace {

constexpr int kMaxLanes = 16;

// What the estimator counts, reported by name in the render statistics.
enum Counter {
  kPatchesVisited,      // patches whose visibility was classified
  kSubdivisions,        // patches split
  kCoherentPackets,     // 4x4 packets traced together
  kSplitPackets,        // packets split into single points
  kInterpolatedPoints,  // inner points solved by boundary-value interpolation
  kClassifiedPoints,    // block-interior points their block's perimeter decided (no rays)
  kComplexPoints,       // points x lights solved by the ratio-estimator fallback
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
  kCounterCount
};
const char* const kCounterNames[] = {
    "patches_visited",     "subdivisions",      "coherent_packets",  "split_packets",
    "interpolated_points", "classified_points", "complex_points",    "shaft_tests",
    "proven_lit_points",   "shaft_nodes",       "shaft_nanoseconds", "tests_initial",
    "tests_split",         "tests_noise",       "tests_probes",      "tests_fallback",
    "proven_by_32x32",     "proven_by_16x16",   "proven_by_8x8",     "proven_by_4x4",
    "proven_by_point",     "ring_inferred",     "tests_dither"};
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
                    const AdaptiveParams& p, EstimatorCache* cache)
      : rays_(rays), params_(p), lights_(lights) {
    // Minor lights: four initial patches, two splits, no thin-occluder guard. One patch and one
    // split left a minor light's penumbra (up to tail_share of a point's light) in blotches that
    // HDR-FLIP weighed at 2.2-3.7x brute-100's on every many-light scene (grid-4, grid-16, the
    // corridor, the office); four and two bring them to 0.65-1.8x for 1.0-1.3x the time
    // (docs/BENCHMARKS.md, "Minor lights").
    coarse_ = params_;
    coarse_.initial_patches = kMinorInitialPatches;
    coarse_.illumination_threshold = 0;
    coarse_.max_depth = kMinorMaxDepth;
    coarse_.noise_extra_depth = 0;
    coarse_.complex_samples = 0;
    coarse_.split_tolerance = 0;
    if (params_.shaft_culling == ShaftCulling::on) {
      auto build = [&] { return std::make_unique<backend::OccluderTree>(scene); };
      occluders_ = cache ? cache->get<backend::OccluderTree>("occluder tree", build)
                         : std::shared_ptr<const backend::OccluderTree>(build());
      for (const auto& light : lights_) hulls_.push_back(light->hull());
    }
  }

  void solve(const LightJob& job) const override {
    const PointGrid& grid = job.grid;
    Workspace ws(grid, job.first, job.end - job.first, job.seed, job.counters);
    open_tasks(ws, job);
    // Only the pixels' centres: reflected points scatter, so their shafts are wide and rarely
    // empty, and an anti-aliased pixel's other surfaces are few to a region, along edges
    // (measured on the default scene: 0.013 thread-seconds for 0.03 tests a pixel).
    if (shafts() && grid.bounce == 0 && grid.layer == 0) {
      const Stopwatch clock;
      prove_lit_regions(ws);
      job.counters.named[kShaftNanoseconds] += uint64_t(clock.seconds() * 1e9);
    }
    const int B = params_.block_size > 0 ? params_.block_size : 4;
    for (int by = 0; by < grid.height; by += B)
      for (int bx = 0; bx < grid.width; bx += B) {
        if (grid.cancelled()) return;
        solve_block(ws, bx, by, std::min(B, grid.width - bx), std::min(B, grid.height - by));
      }
    const int points = grid.width * grid.height;
    for (int i = 0; i < points; ++i) {
      for (uint32_t k = job.offset[i]; k < job.offset[i + 1]; ++k) {
        const size_t l = job.tasks[k].light;
        const LightResult& r = ws.result(i, l);
        LightEstimate& e = job.estimates[k];
        if (job.tasks[k].representative) {
          e.seen = r.total > 0 ? float(std::clamp(r.visible / r.total, 0.0, 1.0)) : 1;
          continue;
        }
        const Vec3 scale = lights_[l]->irradiance_scale();
        e.irradiance = scale * float(r.visible);
        e.unoccluded = luminance(scale) * float(r.total);
        e.visible = luminance(scale) * float(r.visible);
        e.noise = r.noise;
      }
      job.tests[i] += ws.tests[size_t(i)];
    }
  }

  // The sky, after the lights: where they outshine it, its error weighs less in the pixel, so
  // the point gets fewer patches (sky_scaling): rings and sectors by the square root of the
  // sky's share of what reaches the point. A ratio of two estimates, so it does not depend on
  // absolute intensity.
  void solve_sky(const PointGrid& grid, int i, uint64_t seed, const lights::Environment& sky,
                 EstimatorCounters& counters, DirectLight& out) const override {
    const uint64_t point_seed =
        pixel_seed(seed, uint32_t(grid.x0 + i % grid.width), uint32_t(grid.y0 + i / grid.width),
                   uint32_t(grid.seed_stream() * 64)) ^
        0x5c1e5c1eu;
    const ShadingPoint& p = grid.points[i];
    double share = 1;
    if (params_.sky_scaling) {
      const double open = luminance(sky.irradiance(p.normal));
      share = open / (open + std::max(0.0f, out.visible));
    }
    if (params_.sky_sampled(sky.uniform())) {
      // Samples in proportion to the sky's share: the variance it adds, weighed.
      const int n = std::max(16, int(std::lround(params_.sky_samples * share)));
      sampled_sky(p, sky, n, point_seed, rays_, counters.queries, out);
      return;
    }
    const SkyPatches full = params_.sky();
    SkyPatches patches = full;
    if (params_.sky_scaling) {
      const double scale = std::sqrt(share);
      patches.rings = std::max(2, int(std::lround(full.rings * scale)));
      patches.sectors = std::max(4, int(std::lround(full.sectors * scale)));
    }
    adaptive_sky(p, sky, patches, point_seed, rays_, counters.queries, out);
  }

  // Shaft culling's regions are 32x32 in image coordinates: tiles hold them whole.
  int tile_alignment() const override {
    return std::max({4, params_.block_size, shafts() ? kShaftRegion : 0});
  }
  std::vector<std::string> counter_names() const override {
    return {std::begin(kCounterNames), std::end(kCounterNames)};
  }
  std::vector<ParameterSetting> parameters() const override {
    return adaptive_parameters().values(params_);
  }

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
    SampleCache cache;
    std::vector<Patch> level, next;
    std::vector<uint32_t> patch_samples;  // per patch of the level: its sample indices
    // A level's mixed leaves that take a sample of their own per point (leaf_dither).
    struct LeafDither {
      int lane;
      double factor;      // the patch's unoccluded factor at the lane's point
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
  static void open_tasks(Workspace& ws, const LightJob& job) {
    const int points = ws.grid.width * ws.grid.height;
    for (int i = 0; i < points; ++i)
      for (uint32_t k = job.offset[i]; k < job.offset[i + 1]; ++k) {
        const LightTask& task = job.tasks[k];
        LightResult& r = ws.result(i, task.light);
        // Minor lights and representatives at the coarsest setting: solving representatives in
        // full measured no better, the representative's view standing for the cluster's is the
        // larger error.
        r.coarse = task.coarse;
        // A representative below the horizon stays solved: its cluster counts as seen.
        r.solved = task.representative && !(task.factor > 0);
        r.preset = task.has_factor;
        if (task.has_factor) r.total = std::max(0.0, task.factor);
      }
  }

  // ---- shafts -------------------------------------------------------------------------------

  static constexpr int kShaftRegion = 32, kShaftLevels = 5;  // 32, 16, 8, 4, 1
  // How far a shaft searches before its region counts as crowded (AdaptiveParams::shaft_effort,
  // E): its list of possible occluders holds at most 256 E triangles (past it, its quarters ask
  // the tree again), and its descent of the occluder tree visits at most E nodes per point it
  // would prove, and at least 64. Crowded regions of 8x8 and smaller leave their points to the
  // rays; from E = 4 those of 8x8 try their 4x4 blocks, from E = 16 those of 4x4 their points.
  size_t shaft_candidates() const { return 256 * size_t(params_.shaft_effort); }
  uint64_t shaft_node_budget(size_t points) const {
    return std::max<uint64_t>(64, uint64_t(params_.shaft_effort) * points);
  }
  int shaft_crowded_smallest() const {
    return params_.shaft_effort >= 16 ? 1 : params_.shaft_effort >= 4 ? 4 : 8;
  }

  // Every 32x32 region of the tile, for every light: proven lit as a whole, else by quarters
  // down to 4x4 blocks and then point by point. A region's shaft collects the triangles that may
  // block it, and the shafts inside it test only those: the Haines-Wallace candidate list, which
  // makes a point's own shaft (the pyramid of its rays, exact but for the triangles' own
  // planes) cost a few hundred plane tests instead of a descent of the tree.
  void prove_lit_regions(Workspace& ws) const {
    ws.shaft_candidates.resize(kShaftLevels);  // once: the descent points into them
    for (size_t l = ws.first; l < ws.end; ++l)
      for (int y = 0; y < ws.grid.height; y += kShaftRegion)
        for (int x = 0; x < ws.grid.width; x += kShaftRegion)
          prove_lit_down(ws, x, y, std::min(kShaftRegion, ws.grid.width - x),
                         std::min(kShaftRegion, ws.grid.height - y), kShaftRegion, l, nullptr, 0);
  }

  void prove_lit_down(Workspace& ws, int x0, int y0, int w, int h, int size, size_t l,
                      const backend::TriangleList* outer, int depth) const {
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
          prove_lit_down(ws, x, y, std::min(inner, x0 + w - x), std::min(inner, y0 + h - y), inner,
                         l, list, depth + 1);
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
                 bool& complete, int depth) const {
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
      complete = occluders_->collect(shaft, last ? 0 : shaft_candidates(),
                                     shaft_node_budget(points.size()), candidates,
                                     &ws.counters.named[kShaftNodes]);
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
  static bool above_facet(const ShadingPoint& p, const std::vector<Vec3>& hull) {
    for (Vec3 v : hull)
      if (!(dot(p.geometric_normal, v - p.shadow_origin) > 0)) return false;
    return true;
  }

  // ---- blocks -------------------------------------------------------------------------------

  void solve_block(Workspace& ws, int bx, int by, int w, int h) const {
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
        for (int y = by + 1; y < by + h - 1; ++y)
          for (int x = bx + 1; x < bx + w - 1; ++x)
            if (ws.point(ws.index(x, y)).valid && !ws.result(ws.index(x, y), l).solved)
              solve_complex(ws, ws.index(x, y), l);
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
  void solve_ring(Workspace& ws, const std::vector<int>& points, const std::vector<bool>& lights,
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
  void solve_4x4(Workspace& ws, int x0, int y0, int w, int h,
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

  static double fraction(const LightResult& r) { return r.total > 0 ? r.visible / r.total : 1.0; }

  // One surface, gently curved: all points valid, on one mesh, normals within ~25 degrees.
  bool block_is_one_smooth_surface(const Workspace& ws, int x0, int y0, int w, int h) const {
    const ShadingPoint& ref = ws.point(ws.index(x0, y0));
    if (!ref.valid) return false;
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) {
        const ShadingPoint& p = ws.point(ws.index(x, y));
        if (!p.valid || p.mesh != ref.mesh || dot(p.normal, ref.normal) < 0.9f) return false;
      }
    return true;
  }

  // The fallback for light l at one point: the ratio estimator (analytic unoccluded factor times
  // the sampled visible fraction), seeded by the pixel so images do not depend on threads.
  // `total` is the point's unoccluded factor when the caller already has it (< 0: compute it).
  void solve_complex(Workspace& ws, int point, size_t l, double total = -1) const {
    const ShadingPoint& p = ws.point(point);
    LightResult& r = ws.result(point, l);
    r.total = total >= 0 ? total : factor_total(l, p);
    r.solved = r.complex = true;
    r.status = Status::none;
    r.visible = 0;
    if (!(r.total > 0)) return;
    if (r.proven) {  // every sample would pass: the ratio estimate is the closed form
      r.visible = r.total;
      r.status = Status::lit;
      ++ws.counters.named[kComplexPoints];
      return;
    }
    const uint64_t seed = mix64(pixel_seed(ws.seed, uint32_t(ws.grid.x0 + point % ws.grid.width),
                                           uint32_t(ws.grid.y0 + point / ws.grid.width),
                                           uint32_t(ws.grid.seed_stream() * 64 + l)) ^
                                0x9e3779b97f4a7c15ull);
    const uint64_t before = ws.counters.queries.visibility_tests;
    const SampledVisibility v =
        sample_visibility(*lights_[l], p, seed, params_.fallback_samples(lights_[l]->is_area()),
                          rays_, ws.counters.queries, &ws.tests[size_t(point)]);
    ws.counters.named[kTestsFallback] += ws.counters.queries.visibility_tests - before;
    const double f = v.fraction();
    r.visible = r.total * f;
    r.status = f >= 1 ? Status::lit : (f <= 0 ? Status::umbra : Status::mixed);
    ++ws.counters.named[kComplexPoints];
  }

  // ---- packets ------------------------------------------------------------------------------

  // Solves `points` for the lights flagged in `lights`, in packets of up to 16 coherent points
  // (or one point each when packets are off or the points are not coherent).
  void solve_points(Workspace& ws, const std::vector<int>& points,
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

  void solve_packet_or_points(Workspace& ws, const Packet& packet, size_t l) const {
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
  bool coherent(const Workspace& ws, const Packet& packet, size_t l) const {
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

  double factor_total(size_t l, const ShadingPoint& p) const {
    return lights_[l]->factor(p.position, p.normal, lights::ParamRect{});
  }

  // What solving one light for one packet carries from step to step.
  struct PacketSolve {
    PacketSolve(const backend::RayQueries& rays, backend::QueryCounters& counters)
        : batch(rays, counters) {}
    const lights::LightModel* light = nullptr;
    const AdaptiveParams* params = nullptr;  // the estimator's, or the coarse ones (minor lights)
    const Packet* packet = nullptr;
    size_t l = 0;
    int n = 0, pivot = 0;
    double total[kMaxLanes], deficit[kMaxLanes] = {};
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
  LaneMask probe_disagreements(Workspace& ws, PacketSolve& ps) const {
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
      const double s = u.u, t = light.is_area() ? double(u.v) : 0.0;
      const int i = std::clamp(
          int(std::upper_bound(ps.su.begin(), ps.su.end(), s) - ps.su.begin()) - 1, 0, nu - 1);
      const int j = std::clamp(
          int(std::upper_bound(ps.tv.begin(), ps.tv.end(), t) - ps.tv.begin()) - 1, 0, nv - 1);
      const size_t patch = size_t(light.is_area() ? j * nu + i : i);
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
  // let thin occluders through in their halves (measured on the grille, docs/BENCHMARKS.md).
  bool leaf_contradicts_probes(const PacketSolve& ps, const Patch& patch, LaneMask all,
                               LaneMask none) const {
    const LaneMask pivot = LaneMask(1u << ps.pivot);
    if (!((all | none) & pivot)) return false;  // mixed for the pivot: nothing to contradict
    const bool lit = all & pivot;
    for (int q = 0; q < ps.probes; ++q)
      if (ps.probe_seen[q] != lit && ps.probe_s[q] >= patch.r.s0 && ps.probe_s[q] <= patch.r.s1 &&
          (!ps.light->is_area() || (ps.probe_t[q] >= patch.r.t0 && ps.probe_t[q] <= patch.r.t1)))
        return true;
    return false;
  }

  // The heart: adaptive subdivision of light l for the points of one packet. Each level traces
  // the samples its patches need, checks the corners against the guard's probes (first level),
  // measures the noise, then classifies every patch: split it, or accept its visible share.
  void solve_packet(Workspace& ws, const Packet& packet, size_t l) const {
    PacketSolve ps(rays_, ws.counters.queries);
    start_packet(ws, packet, l, ps);
    if (!ps.active) return finish_packet(ws, ps, false);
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
        for (int k = 0; k < ps.n; ++k) solve_complex(ws, packet.point[k], l, ps.total[k]);
        if (ws.ring_recording) (*ws.ring_recording)[l - ws.first].spoil();
        return;
      }
      ws.counters.named[kTestsProbes] += tests - before_probes;
      float level_noise[kMaxLanes] = {};
      if (ps.corner) corner_noise(ws, ps, distinct, level_noise);
      if (!classify_level(ws, ps, level_noise)) {
        for (int k = 0; k < ps.n; ++k) solve_complex(ws, packet.point[k], l, ps.total[k]);
        if (ws.ring_recording) (*ws.ring_recording)[l - ws.first].spoil();
        return;
      }
      std::swap(ws.level, ws.next);
    }
    if (ws.ring_recording) record_ring(ws, ps);
    finish_packet(ws, ps, true);
  }

  // A perimeter packet's samples into its block's ring (every lane is a perimeter point).
  void record_ring(Workspace& ws, const PacketSolve& ps) const {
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
  void start_packet(Workspace& ws, const Packet& packet, size_t l, PacketSolve& ps) const {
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
    }
    ps.seed = pixel_seed(ws.seed, uint32_t(ws.grid.x0 + packet.point[0] % ws.grid.width),
                         uint32_t(ws.grid.y0 + packet.point[0] / ws.grid.width),
                         uint32_t(ws.grid.seed_stream() * 64 + l));
    ps.corner = params_.patch_samples == PatchSamples::corner;
    ps.k_side = params_.samples_per_patch;
    ps.lattice = ps.corner ? (ps.k_side + 1) : ps.k_side;
    ps.per_patch = ps.light->is_area() ? ps.lattice * ps.lattice : ps.lattice;
  }

  // Writes every lane's result.
  void finish_packet(Workspace& ws, const PacketSolve& ps, bool with_noise) const {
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
    }
  }

  // Initial patches, shaped like the light, split as the pivot sees them.
  void make_initial_patches(Workspace& ws, PacketSolve& ps) const {
    const lights::LightModel& light = *ps.light;
    const ShadingPoint& pv = ws.point(ps.packet->point[ps.pivot]);
    const AdaptiveParams& params = *ps.params;
    int count = params.initial_patches;
    if (params.illumination_threshold > 0)
      count = std::clamp(int(std::ceil(light.apparent_size(pv.position, pv.normal) /
                                       params.illumination_threshold)),
                         1, AdaptiveParams::kMaxInitialPatches);
    int nu = count, nv = 1;
    if (light.is_area()) {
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

  // The position of lattice sample (a, b) of a patch: on the lattice through its corners, or
  // jittered inside (seeded by the packet and the patch, so lanes share positions).
  std::array<double, 2> sample_position(const PacketSolve& ps, const Patch& patch, int a,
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
      t = ps.light->is_area() ? patch.r.t0 + (patch.r.t1 - patch.r.t0) *
                                                 (b + to_unit_float(uint32_t(h >> 32))) / ps.lattice
                              : 0;
    }
    if (!ps.light->is_area()) t = 0;
    return {s, t};
  }

  // Step 1 of a level: the samples its patches need, tracing the new ones in one batch. Returns
  // how many distinct samples the level has.
  uint32_t trace_level_samples(Workspace& ws, PacketSolve& ps, uint32_t level) const {
    const lights::LightModel& light = *ps.light;
    ws.patch_samples.assign(ws.level.size() * size_t(ps.per_patch), 0);
    uint32_t distinct = 0;
    // An interior packet of a block whose perimeter agreed on some positions (corner samples:
    // the perimeter's positions are these).
    const RingSamples* ring =
        ws.ring_reading && ps.corner ? &(*ws.ring_reading)[ps.l - ws.first] : nullptr;
    for (size_t pi = 0; pi < ws.level.size(); ++pi) {
      const Patch& patch = ws.level[pi];
      for (int b = 0; b < (light.is_area() ? ps.lattice : 1); ++b)
        for (int a = 0; a < ps.lattice; ++a) {
          const auto [s, t] = sample_position(ps, patch, a, b);
          const auto key = light.canonical(s, t);
          auto [index, is_new] = ps.corner ? ws.cache.find_or_add(key[0], key[1])
                                           : std::pair{ws.cache.add(s, t), true};
          Sample& smp = ws.cache[index];
          if (is_new) {
            const LaneMask trace = infer_from_edge(ws, ps, patch, s, t, smp.visible);
            // Asked only where a lane still needs a ray (edge inference may have answered all).
            const int known = ring && trace ? ring->agreed(key[0], key[1]) : -1;
            queue_sample(ws, *ps.packet, trace, ps.proven, light.point(s, t), &smp.visible,
                         ps.batch, known);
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

  // Edge inference (AdaptiveParams::edge_inference): a new corner (s, t) of a split patch lies
  // on an edge of its parent, whose ends were traced at the level before. For the lanes where
  // the ends agree it takes their value; returns the lanes that still need a ray.
  LaneMask infer_from_edge(const Workspace& ws, const PacketSolve& ps, const Patch& patch, double s,
                           double t, LaneMask& visible) const {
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
  void add_discontinuities(const Workspace& ws, const PacketSolve& ps, size_t pi,
                           int* per_lane) const {
    const uint32_t* idx = &ws.patch_samples[pi * size_t(ps.per_patch)];
    auto mask = [&](int a, int b) { return ws.cache[idx[b * ps.lattice + a]].visible; };
    auto count = [&](LaneMask differ) {
      for (differ &= ps.active; differ; differ &= LaneMask(differ - 1))
        ++per_lane[__builtin_ctz(differ)];
    };
    const int rows = ps.light->is_area() ? ps.lattice : 1;
    for (int b = 0; b < rows; ++b)
      for (int a = 0; a + 1 < ps.lattice; ++a) count(LaneMask(mask(a, b) ^ mask(a + 1, b)));
    if (ps.light->is_area())
      for (int b = 0; b + 1 < ps.lattice; ++b)
        for (int a = 0; a < ps.lattice; ++a) count(LaneMask(mask(a, b) ^ mask(a, b + 1)));
  }

  // Step 2, corner mode: the noise measure of the whole light at this level. On an area light,
  // interior lattice edges are shared by two patches and counted twice, hence the half (edges
  // on the light's boundary are counted once, so the measure reads a little low there); on a
  // line, every pair belongs to one segment.
  void corner_noise(const Workspace& ws, const PacketSolve& ps, uint32_t distinct,
                    float* level_noise) const {
    int d[kMaxLanes] = {};
    for (size_t pi = 0; pi < ws.level.size(); ++pi) add_discontinuities(ws, ps, pi, d);
    const float share = ps.light->is_area() ? 0.5f : 1.0f;
    for (int k = 0; k < ps.n; ++k)
      level_noise[k] = distinct ? share * float(d[k]) / float(distinct) : 0.0f;
  }

  // Step 3: classify every patch; split the mixed ones the measure says are too noisy, and
  // accept the others (every lane with occluded samples loses that share of the patch).
  // Returns false where a leaf contradicts the guard's probes (tolerance mode): the packet then
  // takes the fallback.
  bool classify_level(Workspace& ws, PacketSolve& ps, const float* level_noise) const {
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
        if (dither && (mixed >> k & 1))
          ws.dithers.push_back(leaf_dither(ws, ps, patch, idx, k, factor, share));
        else
          ps.deficit[k] += factor * (1.0 - share);
      }
    }
    trace_dithers(ws, ps);
    return true;
  }

  // Leaf dither (AdaptiveParams::leaf_dither): a mixed leaf's corners give its visible share
  // in steps of a quarter, the same for neighbouring points, so a straight shadow edge crossing
  // the lattice shows as bands. The lane's own sample at a random position u of the patch
  // corrects the corners' estimate by v(u) - bilinear(u): unbiased (the bilinear interpolant's
  // mean over the patch is the corners' share), and its error is each point's own, noise
  // instead of steps.
  Workspace::LeafDither leaf_dither(const Workspace& ws, const PacketSolve& ps, const Patch& patch,
                                    const uint32_t* idx, int k, double factor, double share) const {
    const uint64_t h =
        mix64(ps.seed ^ (uint64_t(patch.id) * 0x9e3779b97f4a7c15ull) ^ (uint64_t(k + 1) << 58));
    const double x = to_unit_float(uint32_t(h)), y = to_unit_float(uint32_t(h >> 32));
    auto v = [&](int q) { return double((ws.cache[idx[q]].visible >> k) & 1); };
    // Corners in lattice order: (s0, t0), (s1, t0) and, on an area light, (s0, t1), (s1, t1).
    const double bilinear = ps.light->is_area() ? (1 - y) * ((1 - x) * v(0) + x * v(1)) +
                                                      y * ((1 - x) * v(2) + x * v(3))
                                                : (1 - x) * v(0) + x * v(1);
    const double s = patch.r.s0 + (patch.r.s1 - patch.r.s0) * x;
    const double t = ps.light->is_area() ? patch.r.t0 + (patch.r.t1 - patch.r.t0) * y : 0.0;
    return {k, factor, share - bilinear, s, t};
  }

  // Traces a level's leaf dithers and takes their shares.
  void trace_dithers(Workspace& ws, PacketSolve& ps) const {
    if (ws.dithers.empty()) return;
    uint64_t& tests = ws.counters.queries.visibility_tests;
    const uint64_t before = tests;
    for (Workspace::LeafDither& d : ws.dithers)
      queue_ray(ws, ps.packet->point[d.lane], ps.light->point(d.s, d.t), &d.seen, 1, ps.batch);
    ps.batch.flush();
    ws.counters.named[kTestsDither] += tests - before;
    for (const Workspace::LeafDither& d : ws.dithers)
      ps.deficit[d.lane] += d.factor * (1.0 - (d.estimate + double(d.seen)));
    ws.dithers.clear();
  }

  // Whether a mixed patch is split. Only mixed patches ask: tolerance mode's share is a closed
  // form, not to be spent on the lit and dark ones.
  bool split_more(const PacketSolve& ps, const ShadingPoint& pv, const Patch& patch,
                  float decision_noise) const {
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

  // Rays from every active lane to light point `target`. Lanes that see it below their horizon
  // count it visible: the closed forms already clipped that part away (counting it occluded
  // darkens grazing points). `known` (ring inference: 1 lit, 0 dark) answers for the lanes in
  // place of rays; -1 traces them.
  void queue_sample(Workspace& ws, const Packet& packet, LaneMask active, LaneMask proven,
                    Vec3 target, LaneMask* mask, RayBatch& batch, int known = -1) const {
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
  void queue_ray(Workspace& ws, int point, Vec3 target, LaneMask* mask, LaneMask bit,
                 RayBatch& batch) const {
    const ShadingPoint& p = ws.point(point);
    if (dot(p.normal, target - p.position) <= 0)
      *mask |= bit;
    else
      batch.add_from_surface(p.shadow_origin, p.horizon_point, p.horizon_normal, target, mask, bit,
                             &ws.tests[size_t(point)]);
  }

  // Cut positions of the initial grid along one axis.
  std::vector<double> initial_cuts(const lights::LightModel& light, const ShadingPoint& pivot,
                                   int count, int axis) const {
    std::vector<double> cuts(size_t(count) + 1);
    for (int i = 0; i <= count; ++i) cuts[size_t(i)] = double(i) / count;
    if (params_.lattice_offset > 0 && params_.split == PatchSplit::midpoint &&
        (axis == 0 || light.is_area())) {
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
  void split(const lights::LightModel& light, const ShadingPoint& pivot, const Patch& patch,
             uint32_t& next_id, std::vector<Patch>& out) const {
    const int axis = light.is_area() && light.extent(patch.r, 1) > light.extent(patch.r, 0) ? 1 : 0;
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

  const backend::RayQueries& rays_;
  AdaptiveParams params_;
  AdaptiveParams coarse_;  // the minor lights' (light selection)
  const LightModels& lights_;
  bool shafts() const { return occluders_ != nullptr; }
  std::shared_ptr<const backend::OccluderTree> occluders_;  // when shaft culling is on
  std::vector<std::vector<Vec3>> hulls_;                    // each light's hull, for its shafts
};

}  // namespace

const Integrator& adaptive_integrator() {
  static const Integrator i = {
      "adaptive",
      "adaptive patch subdivision: a few shadow rays per patch, analytic patch illumination",
      adaptive_parameters().info(),
      [](const EstimatorContext& c, const GivenParameters& given) {
        AdaptiveParams p = adaptive_parameters().read(given);
        // Decided once per render from the scene and the image, never per tile or rank.
        if (p.shaft_effort == 0) p.shaft_effort = AdaptiveParams::shaft_effort_for(c.budget);
        if (p.shaft_culling == ShaftCulling::automatic)
          p.shaft_culling =
              AdaptiveParams::shafts_pay(c.scene.triangle_count(), c.pixels, c.scene.lights.size())
                  ? ShaftCulling::on
                  : ShaftCulling::off;
        return make_light_set_estimator(c, p, [&](const LightModels& models) {
          return std::make_unique<AdaptiveEstimator>(c.scene, models, c.rays, p, c.cache);
        });
      },
      // Tolerance mode's share of the light; the default's (max_depth 4 below 9 patches) is
      // 1/144. Bench fits (docs/BENCHMARKS.md): error about the tolerance, falling as its 3/4
      // power; tests as its -0.35 power.
      {"split_tolerance",
       AdaptiveParams::kFinestTolerance,
       1,
       0.75,
       -0.35,
       1.0 / 144,
       [](double e) { return e; },
       false,
       // Not a dyadic share: no corner of the shifted lattice is one of the trials' at any
       // depth (a half patch is a corner one bisection down).
       {{"lattice_offset", 0.3819660113}}}};
  return i;
}

}  // namespace penumbra::integrator
