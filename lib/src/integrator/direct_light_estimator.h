#pragma once
// The integrator's interface to the renderer: the direct illumination of a grid of surface
// points (one tile's hits at one bounce) by every light, with soft shadows. Estimators get the
// whole grid so that they can share work between neighbouring points (blocks, packets). The
// estimator owns the visibility loop: lights only describe themselves and samplers only make
// numbers.

#include <cstdint>
#include <memory>

#include "../backend/ray_queries.h"
#include "penumbra/render.h"
#include "penumbra/scene.h"

namespace penumbra::integrator {

/// A point to shade. Normals face the side the camera (or reflection) ray came from.
struct ShadingPoint {
  bool valid = false;  ///< false where the ray hit nothing (or no ray was traced)
  Vec3 position;
  Vec3 normal;            ///< shading normal
  Vec3 geometric_normal;  ///< true surface normal, same side as `normal`
  Vec3 shadow_origin;     ///< position moved off the surface, where shadow rays start
  uint32_t mesh = 0;
};

/// Irradiance at a point, how much of the lights' unoccluded illumination reached it
/// (luminance-weighted, for the visible-fraction AOV), and what it cost.
struct DirectLight {
  Vec3 irradiance;
  float unoccluded = 0;
  float visible = 0;
  uint32_t visibility_tests = 0;
  float noise = 0;  ///< the largest noise measure a decision for this point saw (adaptive)
};

/// A rectangle of shading points in global pixel coordinates: points[y * width + x] belongs to
/// pixel (x0 + x, y0 + y).
struct PointGrid {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  int bounce = 0;
  const ShadingPoint* points = nullptr;
};

/// Counters an estimator adds to (one per thread; summed by the renderer).
struct EstimatorCounters {
  backend::QueryCounters queries;
  uint64_t patches_visited = 0;
  uint64_t subdivisions = 0;
  uint64_t coherent_packets = 0;
  uint64_t split_packets = 0;
  uint64_t interpolated_points = 0;
  uint64_t classified_points = 0;  ///< interior points a block's perimeter decided (no rays)
  uint64_t complex_points = 0;     ///< point-lights solved by the ratio-estimator fallback
};

class DirectLightEstimator {
 public:
  virtual ~DirectLightEstimator() = default;
  /// Fills out[i] for every valid grid point (others are left as they are). `seed` is the render
  /// seed; the result must depend only on it, the scene and the grid's pixel coordinates.
  virtual void estimate(const PointGrid& grid, uint64_t seed, EstimatorCounters& counters,
                        DirectLight* out) const = 0;
};

/// Monte Carlo baselines (DESIGN.md §2.8) with `samples` scrambled-Sobol' points per light:
/// brute force estimates the full illumination; the ratio estimator multiplies the analytic
/// unoccluded irradiance by the contribution-weighted visible fraction of the samples.
std::unique_ptr<DirectLightEstimator> make_monte_carlo_estimator(const Scene& scene,
                                                                 const backend::RayQueries& rays,
                                                                 int samples, bool ratio);

/// The adaptive linear/area-light estimator (adaptive.cpp).
std::unique_ptr<DirectLightEstimator> make_adaptive_estimator(const Scene& scene,
                                                              const backend::RayQueries& rays,
                                                              const AdaptiveParams& params);

}  // namespace penumbra::integrator
