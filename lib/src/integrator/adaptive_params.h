#pragma once
// The adaptive integrator's parameters: the typed struct its hot loop reads (member initialisers
// are the defaults measured best, docs/BENCHMARKS_HISTORY.md) and the table that binds each to its
// key. Adding a parameter is a member here and its row below (docs/DESIGN.md, "How to add an
// integrator parameter").

#include <algorithm>
#include <cmath>

#include "light_selection.h"
#include "parameter_table.h"
#include "sky.h"

namespace penumbra::integrator {

/// Whether blocks are proven lit by shafts (shaft.h) before any ray.
enum class ShaftCulling {
  automatic,  ///< where the occluder tree's build pays (AdaptiveParams::shafts_pay)
  on,
  off
};

/// Whether packets are solved exactly before any ray (AdaptiveParams::exact_first).
enum class ExactFirst { automatic, on, off };

/// Where the adaptive integrator's visibility samples sit in a patch.
enum class PatchSamples {
  corner,   ///< on a lattice including the patch corners, shared with neighbouring patches
  jittered  ///< the paper's literal reading: stratified jittered samples inside each patch
};

/// How patches are split.
enum class PatchSplit {
  midpoint,  ///< at the parameter midpoint (samples shared exactly between neighbours)
  even       ///< so that the pivot sees the halves evenly: equal angle (lines), equal form
             ///< factor (areas)
};

/// How the adaptive integrator estimates the sky.
enum class SkyMethod {
  automatic,  ///< by the sky's kind (AdaptiveParams::sky_sampled)
  patches,    ///< adaptive patches of the hemisphere (sky.h, adaptive_sky)
  sampled     ///< cosine-weighted directions, as brute force (sky.h, sampled_sky)
};

/// The light selection's parameters (light_selection.h) come first, from its base.
struct AdaptiveParams : LightSelectionParams {
  static constexpr int kMaxInitialPatches = 256;
  PatchSamples patch_samples = PatchSamples::corner;
  PatchSplit split = PatchSplit::midpoint;
  /// Initial patches per light: an area light gets about this many in a grid shaped like the
  /// light, a line this many segments. Ignored when illumination_threshold > 0.
  int initial_patches = 9;
  /// When > 0: the initial count is the pivot's form factor of the light divided by this (a
  /// form-factor quantum per patch), clamped to [1, kMaxInitialPatches].
  double illumination_threshold = 0;
  /// Partly visible patches are split down to max_depth bisections below their initial size;
  /// past that, up to noise_extra_depth more, only while their noise measure (discontinuities
  /// per sample) is above noise_threshold.
  int max_depth = 4;
  double noise_threshold = 0.5;
  int noise_extra_depth = 4;
  /// Tolerance mode, when > 0: the continuous form of max_depth, and the knob a quality goal
  /// turns (--target-error, --budget: render/quality_pilot.h). A mixed patch is split while
  /// its share of the light's unoccluded factor, as the pivot sees it, is above this (above
  /// this / 2^noise_extra_depth where its noise measure is above noise_threshold); with 9
  /// initial patches, 1 / (9 * 2^d) splits as max_depth d does. Unless they are given,
  /// initial_patches, complex_samples and edge_inference_depth follow it (tolerance_defaults),
  /// and the guard's probes check the accepted patches too (few initial patches leave thin
  /// occluders to it).
  double split_tolerance = 0;
  static constexpr int kMaxToleranceDepth = 14;
  /// The finest tolerance a quality goal may take (the knob's range, adaptive.cpp).
  static constexpr double kFinestTolerance = 1e-4;
  /// Tolerance mode's initial patches and fallback samples for a tolerance: 9 patches down to
  /// 0.02, fewer above (the error can then grow to what coarse asks); the fallback's samples
  /// so that its error keeps pace with the subdivision's (2% of the penumbra with 100 samples
  /// on an area light, about the error of a 0.02 tolerance; its Sobol' error falls about as
  /// fast as the tolerance's), so that no few packets hold most of the error (measured in
  /// docs/BENCHMARKS_HISTORY.md, "Quality as the one knob"). A line's fallback takes fewer samples
  /// (kLineFallbackShare): Sobol' points on a segment converge faster. The fallback follows
  /// the tolerance over the knob's whole range (20,000 samples at the finest): capped at 4,096
  /// it stopped growing below a tolerance of 5e-4, and where the fallback is most of a
  /// render's tests a budget near the finest could not be spent.
  static int tolerance_initial_patches(double tolerance) {
    return int(std::clamp(std::lround(9 * std::pow(0.02 / tolerance, 1.6)), 1l, 9l));
  }
  static int tolerance_fallback_samples(double tolerance) {
    const double n = 100 * (0.02 / std::max(tolerance, kFinestTolerance));
    return int(std::clamp(std::ceil(n / 16) * 16, 16.0, double(kMaxFallbackSamples)));
  }
  static constexpr double kLineFallbackShare = 0.4;
  /// Edge inference in tolerance mode: in the last two bisections the tolerance reaches, as the
  /// default's from the third of max_depth 4 (1/144: 3).
  static int tolerance_inference_depth(double tolerance) {
    return std::max(3, int(std::lround(std::log2(1 / (9 * tolerance)))) - 1);
  }
  /// With several lights, the share of a point's light left to its minor lights (solved at the
  /// coarsest setting, light_selection.h) is an error floor no tolerance removes: 1.0% of the
  /// penumbra at the default 0.1 under a tube and a triangle, 0.34% at 0.03 (measured). In
  /// tolerance mode it follows the tolerance, at most the default.
  static double tolerance_tail_share(double tolerance, double tail_share) {
    return std::clamp(4 * tolerance, 0.005, tail_share);
  }
  bool fallback_from_tolerance = false;  // complex_samples was set by the tolerance
  /// The fallback's samples for a light.
  int fallback_samples(const lights::ParamDomain& domain) const {
    if (domain.has_axis(1) || !fallback_from_tolerance) return complex_samples;
    return std::max(16, int(std::ceil(kLineFallbackShare * complex_samples / 16)) * 16);
  }
  /// The initial grid shifted by this share of a patch (midpoint splits): a lattice of corner
  /// samples that shares no point with the unshifted one, whose errors are its own. The quality
  /// pilot's reference takes 0.5 (render/quality_pilot.h). 0: none.
  double lattice_offset = 0;
  /// Visibility samples per patch side: corner mode puts (k+1) per side on the lattice (k = 1:
  /// the corners); jittered mode puts k per side inside (default 2).
  int samples_per_patch = 1;
  /// Share one decision per patch among the points of a 4x4 pixel block, tracing 16-wide packets.
  bool packets = true;
  /// Block classification: shade an N x N block's perimeter first; where it is all lit (or all
  /// umbra) for a light, the interior takes the analytic value (or zero). 0 = off.
  int block_size = 8;
  /// Boundary-value illumination: the inner 2x2 points of a 4x4 block take their visible
  /// fraction from the 12 boundary points where those vary smoothly.
  bool boundary_value = false;
  /// Edge inference: a split's new corner sample, on an edge of its parent patch, takes the
  /// value of the edge's two ends for the lanes where those agree (lit or occluded) instead of
  /// a ray: each lane refines only where its own corners disagree, as if it had decided alone.
  /// Corner samples only.
  bool edge_inference = true;
  /// Edge inference only for splits this deep and deeper (1: every split): a coarse patch's
  /// edge is long enough to cross a shadow's boundary twice between ends that agree, and a
  /// neighbour's split there refines a lane's estimate for free (measured: from every split,
  /// 1.1-1.8x the error of none; from the third, 1.00-1.06x for 18-30% fewer tests).
  int edge_inference_depth = 3;
  /// Ring inference: where block classification cannot decide a light for a block's interior,
  /// its interior packets take a sample position every perimeter point saw lit (or dark)
  /// without a ray; the block must be one smooth surface, as for classification. A shadow
  /// that at that light position reaches none of the perimeter points and yet falls inside is
  /// smaller than the block: the risk classification takes, per position instead of per light
  /// (measured in docs/BENCHMARKS_HISTORY.md: 11-24% fewer tests on soft shadows, the same errors).
  /// Corner samples only.
  bool ring_inference = true;
  /// Leaf dither: a patch accepted while mixed for a point takes one more sample for that point,
  /// at the point's own random position, correcting the corners' bilinear estimate there
  /// (adaptive_patches.cpp, leaf_dither). Unbiased; the corners' quantised shares, the same for
  /// neighbouring points, became bands along straight shadow edges, and are noise instead.
  /// Corner samples with one sample per side only.
  bool leaf_dither = true;
  /// Corner mode's guard against occluders thinner than a patch, which corners can miss: after
  /// the initial patches are classified, `complex_probes` scrambled-Sobol' probes of the light
  /// are traced from the packet's pivot. Where one disagrees with the patch it falls in, the
  /// packet (and the interior of its block when it is on a block's perimeter) is estimated by
  /// the ratio estimator with `complex_samples` samples instead. complex_samples 0 = off.
  int complex_samples = 64;
  static constexpr int kMaxFallbackSamples = 20000;
  int complex_probes = 16;
  /// Those points are solved exactly instead (exact_visibility.h: the light less the shadows of
  /// the triangles in the point's shaft, no samples) where the shaft holds at most this many
  /// triangles; 0 = always sampled. A thin occluder's penumbra is where sampling is noisiest
  /// and a few triangles cast it.
  int complex_exact = 64;
  static constexpr int kMaxExactCandidates = 65536;
  /// The occluder-tree nodes the search for a point's triangles may visit: where they are many
  /// and scattered, finding them costs more than the samples they save (the armadillo's
  /// render took 1.49 s instead of 0.58 s with 4,096 nodes a point, for 13% of its complex
  /// points solved exactly; with 16, 0.59 s: docs/BENCHMARKS_HISTORY.md, "Exact visibility").
  static constexpr uint64_t kExactNodes = 16;
  /// Packets solved exactly before any ray, where their shaft to the light holds at most
  /// complex_exact triangles; automatic: on where the whole scene holds at most that many and
  /// no split_tolerance is given (a quality goal's pilot gives one: it asks for the adaptive
  /// method's own error and tests). A box, a grille: every packet is then solved, with no
  /// error, no bands and no rays, in less time (at 512 px the grille's render 0.230 s instead of
  /// 0.251, the cube's 0.117 instead of 0.143). Off by default: on scenes of more triangles,
  /// trying each packet's shaft cost more than it saved (the bunny on its ground +3%, the teapot
  /// by its tube +6%), and on by the rule it would make the adaptive method the exact one on
  /// every small scene (docs/BENCHMARKS_HISTORY.md, "Exact visibility").
  ExactFirst exact_first = ExactFirst::off;
  /// Whether the occluder tree is built for them when shafts are off: where its build pays, by
  /// shafts_pay (the 871k dragon at 512 px solved 65 of its 3,335 complex points exactly).
  /// Set by the integrator from the scene and image, not a parameter.
  bool exact_tree = true;
  /// Shaft culling: a region whose shaft to a light holds no triangle is lit by all of it,
  /// proven without a ray (32x32 regions down to single points, shaft.h). It changes no pixel,
  /// only what they cost. Automatic: on where the occluder tree's build and the shaft tests
  /// cost less than the rays they save, judged by shafts_pay.
  ShaftCulling shaft_culling = ShaftCulling::automatic;
  /// The smallest regions shafts try to prove, in pixels a side (32, 16, 8, 4 or 1: single
  /// points, a 4x4 block's corners first).
  int shaft_smallest = 1;
  /// The automatic choice: wherever the occluder tree's build, linear in the triangles, is
  /// shared by enough points and lights (at 384x384 the 871k dragon's tree costs more than its
  /// proofs save). Measured with the command at 512 and 1024 wide (docs/BENCHMARKS_HISTORY.md,
  /// "Shafts on small scenes"), a render with them takes -9% to +4% of the time without, for 12-71%
  /// fewer tests; the 26-triangle grille, whose rays are the cheapest, +2.4%. (Until a tile's
  /// freed buffers were kept, shafts' 32-pixel tiles paid page faults, 22% of a small scene's
  /// render, and they were off below 5,000 triangles.) Not a function of the scene's size
  /// below that: a bunny of 3,700 triangles on its ground has its lit pixels at 0.63 tests
  /// with them, 7.93 without, in the same time.
  static bool shafts_pay(uint64_t triangles, uint64_t pixels, size_t lights) {
    return triangles <= 2 * pixels * std::max<uint64_t>(1, lights);
  }
  /// How far shafts search a crowded region before leaving its points to the rays (1-64; 0:
  /// chosen by shaft_effort_for). A region's list of possible occluders may hold 256 times this
  /// many triangles and its descent of the occluder tree visit this many nodes a point; from 4
  /// crowded 8x8 regions try their 4x4 blocks, from 16 crowded 4x4 blocks their points. More
  /// effort proves more points lit for more shaft tests, and the rays it saves are the cheapest
  /// there are (unblocked): by time 1 pays best, by tests the most (measured in
  /// docs/BENCHMARKS_HISTORY.md: at 16 the dragon's lit pixels cost 0.61 tests instead of 3.33, and
  /// the render 1.37x the time).
  int shaft_effort = 0;
  /// By time without a budget, by tests with one (a budget counts tests: a proof frees them for
  /// the penumbra).
  static int shaft_effort_for(bool budget) { return budget ? 16 : 1; }
  /// The sky's patches (sky.h), where the scene has a sky.
  int sky_rings = SkyPatches{}.rings, sky_sectors = SkyPatches{}.sectors,
      sky_depth = SkyPatches{}.depth;
  SkyPatches sky() const { return {sky_rings, sky_sectors, sky_depth, leaf_dither}; }
  SkyMethod sky_method = SkyMethod::automatic;
  /// The sampled sky's directions a point (fewer where the lights outshine the sky, with
  /// sky_scaling: in proportion to its share, at least 16).
  int sky_samples = 256;
  /// Whether the sky is sampled: as asked, or automatically patches for a uniform sky and
  /// samples for a map. On Blender's studio-light maps, 256 samples beat the patches by FLIP
  /// in less time (the maps' detail needs more patches than a uniform sky's shadows do, and
  /// the patches' corners leave their polygons in the shadows; docs/BENCHMARKS_HISTORY.md, "Sky
  /// maps as shipped").
  bool sky_sampled(bool uniform) const {
    if (sky_method != SkyMethod::automatic) return sky_method == SkyMethod::sampled;
    return !uniform;
  }
  /// Fewer sky patches where the lights outshine the sky (adaptive.cpp, solve_sky).
  bool sky_scaling = true;
};

/// The adaptive sky's rows (each changes only how the sky is estimated).
inline ParameterTable<AdaptiveParams> add_sky_rows(ParameterTable<AdaptiveParams> table) {
  using P = AdaptiveParams;
  table.integer("sky_rings", &P::sky_rings, 1, 8, "sky: initial patches from zenith to horizon")
      .needing_sky()
      .integer("sky_sectors", &P::sky_sectors, 1, 32, "sky: initial patches around the normal")
      .needing_sky()
      .integer("sky_depth", &P::sky_depth, 0, 5, "sky: 2x2 splits of a partly open patch")
      .needing_sky()
      .boolean("sky_scaling", &P::sky_scaling,
               "sky: fewer patches where the lights outshine the sky")
      .needing_sky()
      .choice("sky_method", &P::sky_method,
              {{"auto", SkyMethod::automatic},
               {"patches", SkyMethod::patches},
               {"sampled", SkyMethod::sampled}},
              "sky: adaptive patches or cosine-weighted samples (auto: patches for a "
              "uniform sky, samples for a map)")
      .needing_sky()
      .integer("sky_samples", &P::sky_samples, 1, 4096,
               "sky: cosine-weighted directions a point when sampled (default 256)")
      .needing_sky();
  return table;
}

/// One row per parameter: key, member, range or choices, help.
inline const ParameterTable<AdaptiveParams>& adaptive_parameters() {
  using P = AdaptiveParams;
  static const ParameterTable<P> table =
      add_sky_rows(
          add_light_selection_rows(ParameterTable<P>())
              .choice("patch_samples", &P::patch_samples,
                      {{"corner", PatchSamples::corner}, {"jittered", PatchSamples::jittered}},
                      "visibility samples on the patch lattice (corner) or jittered inside")
              .choice("split", &P::split,
                      {{"midpoint", PatchSplit::midpoint}, {"even", PatchSplit::even}},
                      "split at the midpoint or evenly for the pivot (equal angle / form factor)")
              .integer("initial_patches", &P::initial_patches, 1, P::kMaxInitialPatches,
                       "initial patches per light")
              .real("illumination_threshold", &P::illumination_threshold, 0, 1,
                    "form factor per initial patch; > 0 replaces initial_patches")
              .real("noise_threshold", &P::noise_threshold, 0, 4,
                    "past max_depth, more bisections while discontinuities/sample exceed this")
              .real("split_tolerance", &P::split_tolerance, 0, 1,
                    "when > 0: mixed patches split while their share of the light exceeds this "
                    "(the continuous max_depth; --target-error and --budget set it)")
              .real("lattice_offset", &P::lattice_offset, 0, 0.99,
                    "the initial grid shifted by this share of a patch (a lattice of other points)")
              .integer("max_depth", &P::max_depth, 0, 16,
                       "bisections of a partly visible patch below its initial size")
              .integer("samples_per_patch", &P::samples_per_patch, 1, 4,
                       "samples per patch side (corner: 1 = the corners; jittered: default 2)")
              .boolean("packets", &P::packets,
                       "4x4 points share decisions, traced as 16-wide packets")
              .choice("blocks", &P::block_size, {{"4", 4}, {"8", 8}, {"16", 16}, {"off", 0}},
                      "block classification size: a block's perimeter decides its interior")
              .boolean("edge_inference", &P::edge_inference,
                       "a split's new corner takes its edge's value where the edge's ends agree, "
                       "per lane, instead of a ray")
              .integer("edge_inference_depth", &P::edge_inference_depth, 1, 16,
                       "edge inference for splits this deep and deeper (1: every split; default 3)")
              .boolean("ring_inference", &P::ring_inference,
                       "a block's interior takes the sample positions its perimeter saw all lit or "
                       "all dark without rays")
              .boolean("leaf_dither", &P::leaf_dither,
                       "a mixed leaf patch takes one more sample per point at its own random "
                       "position (bands become noise)")
              .boolean("boundary_value", &P::boundary_value,
                       "boundary-value illumination of the inner 2x2 points of a 4x4 block")
              .integer("complex_samples", &P::complex_samples, 0, P::kMaxFallbackSamples,
                       "samples of the ratio-estimator fallback where corners can miss thin "
                       "occluders; 0 = off")
              .integer("complex_exact", &P::complex_exact, 0, P::kMaxExactCandidates,
                       "the fallback's points are solved exactly where their shaft to the light "
                       "holds at most this many triangles; 0 = always sampled")
              .choice("exact_first", &P::exact_first,
                      {{"auto", ExactFirst::automatic},
                       {"on", ExactFirst::on},
                       {"off", ExactFirst::off}},
                      "solve packets exactly before any ray where their shaft to the light holds "
                      "at most complex_exact triangles (auto: where the whole scene does, "
                      "unless a split_tolerance or a quality goal is given; default off)")
              .integer("complex_probes", &P::complex_probes, 0, 16,
                       "Sobol' probes per packet (from its pivot) that check the corners' "
                       "classification")
              .choice("shaft_culling", &P::shaft_culling,
                      {{"auto", ShaftCulling::automatic},
                       {"on", ShaftCulling::on},
                       {"off", ShaftCulling::off}},
                      "prove regions lit without rays where their shaft to a light is empty "
                      "(auto: where the scene has at most twice the pixels times the lights "
                      "in triangles, so that the tree's build pays)")
              .integer(
                  "shaft_smallest", &P::shaft_smallest, 1, 32,
                  "the smallest regions shafts prove, pixels a side: 1 (single points), 4, 8, 16 "
                  "or 32")
              .integer("shaft_effort", &P::shaft_effort, 0, 64,
                       "how far shafts search crowded regions: 256 x E candidate triangles, E tree "
                       "nodes a point, from 4 (16) crowded 8x8 (4x4) regions go on down; 0 = 1, or "
                       "16 with a budget"))
          .derive([](P& p, const std::set<std::string>& given) {
            if (!given.count("samples_per_patch") && p.patch_samples == PatchSamples::jittered)
              p.samples_per_patch = 2;
            if (p.split_tolerance > 0) {
              if (!given.count("initial_patches"))
                p.initial_patches = P::tolerance_initial_patches(p.split_tolerance);
              if (!given.count("complex_samples")) {
                p.complex_samples = P::tolerance_fallback_samples(p.split_tolerance);
                p.fallback_from_tolerance = true;
              }
              if (!given.count("tail_share"))
                p.tail_share = P::tolerance_tail_share(p.split_tolerance, p.tail_share);
              // A tolerance splits deeper than max_depth does: from the third split there the
              // inferred corners' errors added up (the dragon at 0.5%: 46 tests a pixel instead
              // of 36; the grille at 1.00%), in the last two bisections they do not.
              if (!given.count("edge_inference_depth"))
                p.edge_inference_depth = P::tolerance_inference_depth(p.split_tolerance);
            }
          });
  return table;
}

}  // namespace penumbra::integrator
