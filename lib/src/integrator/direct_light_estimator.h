#pragma once
// The integrator's interface to the renderer: the direct illumination of one surface point by
// every light of the scene, with soft shadows. The estimator owns the visibility loop (it
// decides which shadow rays to trace); lights only describe themselves and samplers only make
// numbers.

#include <cstdint>
#include <memory>

#include "../backend/ray_queries.h"
#include "penumbra/scene.h"

namespace penumbra::integrator {

/// A point to shade. Normals face the side the camera (or reflection) ray came from.
struct ShadingPoint {
  Vec3 position;
  Vec3 normal;            ///< shading normal
  Vec3 geometric_normal;  ///< true surface normal, same side as `normal`
  Vec3 shadow_origin;     ///< position moved off the surface, where shadow rays start
};

/// Irradiance at a point and how much of the lights' unoccluded illumination reached it
/// (luminance-weighted), for the visible-fraction AOV.
struct DirectLight {
  Vec3 irradiance;
  float unoccluded = 0;
  float visible = 0;
};

class DirectLightEstimator {
 public:
  virtual ~DirectLightEstimator() = default;
  /// `seed` is unique to the pixel and bounce; the result must depend on nothing else.
  virtual DirectLight estimate(const ShadingPoint& point, uint64_t seed,
                               backend::QueryCounters& counters) const = 0;
};

/// Brute force: `samples` quasi-random points on each light, one shadow ray each, traced in
/// 16-wide packets; the Monte Carlo estimate of the full illumination (DESIGN.md §2.8).
std::unique_ptr<DirectLightEstimator> make_brute_force_estimator(const Scene& scene,
                                                                 const backend::RayQueries& rays,
                                                                 int samples);

}  // namespace penumbra::integrator
