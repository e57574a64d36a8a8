#pragma once
// The sky: a uniform radiance arriving from every direction the scene does not block. Its
// unoccluded irradiance on any surface is pi times the radiance; what the estimators decide is
// how much of each point's hemisphere is open. The hemisphere is the shading normal's, as the
// lights' cosine is: around the facet's normal the open share would jump from facet to facet
// and show a smooth mesh's facets. Its directions below the facet are blocked by the surface
// itself (no ray).
//
// The hemisphere is parameterised so that equal areas of the parameter square have equal form
// factors (Malley's mapping: radius sqrt(u) on the unit disk, angle 2 pi v, lifted onto the
// hemisphere), which is the seed method's "patches the point sees evenly" applied to the sky.
// The adaptive estimate splits the square into rings x sectors patches, traces their corners,
// counts a patch whose corners all see the sky as open and one whose corners are all blocked as
// closed, and splits only the mixed ones (2 x 2, down to `depth` levels, where a mixed patch
// counts the share of its corners that see the sky). Corners are shared between neighbouring
// patches and levels. The Monte Carlo estimate takes cosine-weighted scrambled-Sobol'
// directions, the estimator the adaptive one is measured against.
//
// Both estimate the open share of the sky's light and multiply the unoccluded irradiance (the
// closed form) by it, as the ratio estimator does. A sky map (lights/environment.h) makes the
// share weigh each part of the hemisphere by its radiance: a patch by the map's mean over it
// (one lookup in the pyramid level of its size; a mixed patch at the last level, over its open
// corners), a Monte Carlo direction by the map's radiance along it. An open point gets the
// closed form exactly, so the map's texels show only in the shadows.

#include <cstdint>
#include <vector>

#include "../backend/ray_queries.h"
#include "../lights/environment.h"
#include "direct_light_estimator.h"

namespace penumbra::integrator {

struct SkyPatches {
  int rings = 6;     ///< initial patches along u (from the zenith to the horizon)
  int sectors = 16;  ///< initial patches around the normal
  int depth = 2;     ///< 2 x 2 splits of a mixed patch
  /// A mixed patch at the last level takes one more direction of its own, at a random position
  /// seeded by adaptive_sky's seed, correcting its corners' bilinear estimate there (as the
  /// lights' leaf dither, adaptive_params.h): unbiased, and noise where corners alone left
  /// the lattice's polygons and streaks.
  bool dither = true;
  /// The finest lattice is (rings << depth) x (sectors << depth) corners.
  static constexpr int kMaxLattice = 1 << 12;
};

/// The sky's irradiance at `p` by adaptive patches, added to `out` (irradiance, unoccluded and
/// visible luminance, tests). `seed` places the dithered leaves' directions.
void adaptive_sky(const ShadingPoint& p, const lights::Environment& sky, const SkyPatches& patches,
                  uint64_t seed, const backend::RayQueries& rays, backend::QueryCounters& counters,
                  DirectLight& out);

/// The sky's irradiance at `p` by `samples` cosine-weighted directions, added to `out`.
void sampled_sky(const ShadingPoint& p, const lights::Environment& sky, int samples, uint64_t seed,
                 const backend::RayQueries& rays, backend::QueryCounters& counters,
                 DirectLight& out);

/// The direction of parameters (u, v) in the hemisphere over unit normal `n`: equal areas of
/// (u, v) have equal projected solid angles (pi times the area).
Vec3 sky_direction(Vec3 n, double u, double v);

}  // namespace penumbra::integrator
