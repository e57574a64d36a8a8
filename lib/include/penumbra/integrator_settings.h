#pragma once
// Integrator settings. A scene file's "integrator" block and the command line both fill an
// IntegratorSettings (every field optional); the renderer takes the command line's value, else
// the scene's, else the default in AdaptiveParams / the comments below.

#include <cstdint>
#include <optional>
#include <string>

namespace penumbra {

/// Which estimator of direct illumination the renderer uses.
enum class IntegratorType {
  brute,    ///< Monte Carlo, N light samples per point (DESIGN.md §2.8)
  ratio,    ///< analytic unoccluded irradiance x Monte Carlo visible fraction
  adaptive  ///< adaptive patch subdivision with analytic patches (DESIGN.md §2)
};

/// Where the adaptive integrator's visibility samples sit in a patch.
enum class PatchSamples {
  corner,   ///< on a lattice including the patch corners, shared with neighbouring patches
  jittered  ///< the paper's literal reading: stratified jittered samples inside each patch
};

/// How patches are split.
enum class PatchSplit {
  midpoint,  ///< at the parameter midpoint (samples shared exactly between neighbours)
  even       ///< so that the pivot sees the halves evenly: equal angle (lines), equal form factor
             ///< (rects)
};

/// The adaptive integrator's parameters, with the defaults measured best (docs/BENCHMARKS.md).
struct AdaptiveParams {
  PatchSamples patch_samples = PatchSamples::corner;
  PatchSplit split = PatchSplit::midpoint;
  /// Initial patches per light: a rect gets about this many in a grid shaped like the light,
  /// a line this many segments. Ignored when illumination_threshold > 0.
  int initial_patches = 9;
  /// When > 0: the initial count is the pivot's form factor of the light divided by this
  /// (a form-factor quantum per patch), clamped to [1, max_initial_patches].
  double illumination_threshold = 0;
  int max_initial_patches = 256;
  /// Partly visible patches are split down to max_depth bisections below their initial size;
  /// past that, up to noise_extra_depth more, only while their noise measure (discontinuities
  /// per sample) is above noise_threshold.
  int max_depth = 4;
  double noise_threshold = 0.5;
  int noise_extra_depth = 4;
  /// Visibility samples per patch side: corner mode puts (k+1) per side on the lattice
  /// (k = 1: the corners); jittered mode puts k per side inside (default 2).
  int samples_per_patch = 1;
  /// Share one decision per patch among the points of a 4x4 pixel block, tracing 16-wide packets.
  bool packets = true;
  /// Block classification: shade an N x N block's perimeter first; where it is all lit (or all
  /// umbra) for a light, the interior takes the analytic value (or zero). 0 = off.
  int block_size = 8;
  /// Boundary-value illumination: the inner 2x2 points of a 4x4 block take their visible
  /// fraction from the 12 boundary points where those vary smoothly.
  bool boundary_value = false;
  /// Corner mode's guard against occluders thinner than a patch, which corners can miss: after
  /// the initial patches are classified, `complex_probes` scrambled-Sobol' probes of the light
  /// are traced from the packet's pivot. Where one disagrees with the patch it falls in
  /// (occluded in a lit patch, visible in a dark one), the packet, and the interior of its
  /// block when it is on a block's perimeter, is estimated by the ratio estimator with
  /// `complex_samples` samples instead. complex_samples 0 = off.
  int complex_samples = 64;
  int complex_probes = 16;
};

/// Settings a scene file or command line may carry; unset fields fall through.
struct IntegratorSettings {
  std::optional<IntegratorType> type;    ///< default adaptive
  std::optional<int> samples_per_pixel;  ///< brute, ratio: light samples per point, default 100
  std::optional<uint64_t> seed;          ///< default 0
  std::optional<int> reflection_depth;   ///< mirror bounces, default 1
  std::optional<PatchSamples> patch_samples;
  std::optional<PatchSplit> split;
  std::optional<int> initial_patches;
  std::optional<double> illumination_threshold;
  std::optional<double> noise_threshold;
  std::optional<int> max_depth;
  std::optional<int> samples_per_patch;
  std::optional<bool> packets;
  std::optional<int> block_size;
  std::optional<bool> boundary_value;
  std::optional<int> complex_samples;
  std::optional<int> complex_probes;

  /// This, with unset fields taken from `fallback`.
  IntegratorSettings over(const IntegratorSettings& fallback) const;
  /// The adaptive parameters these settings give (defaults for unset fields). Throws InputError
  /// when a value is out of range.
  AdaptiveParams adaptive() const;
};

/// "brute", "ratio" or "adaptive".
const char* integrator_name(IntegratorType type);
/// Parses "brute", "ratio" or "adaptive"; throws InputError naming the choices otherwise.
IntegratorType parse_integrator(const std::string& name);
/// Parses "corner" or "jittered".
PatchSamples parse_patch_samples(const std::string& name);
/// Parses "midpoint" or "even".
PatchSplit parse_patch_split(const std::string& name);
/// Parses a block classification size: "4", "8", "16", or "off" (0).
int parse_block_size(const std::string& value);

}  // namespace penumbra
