#pragma once
// The integrator's interface to the renderer: the direct illumination of a grid of surface
// points (one tile's hits at one bounce) by every light, with soft shadows. Estimators get the
// whole grid so that they can share work between neighbouring points (blocks, packets). The
// estimator owns the visibility loop: lights only describe themselves and samplers only make
// numbers.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../backend/ray_queries.h"
#include "../lights/environment.h"
#include "estimator_cache.h"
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
  /// The plane below which a light position is blocked without a ray: the facet's, through
  /// shadow_origin (geometric_normal); or, where the origin was lifted onto the smooth surface
  /// the vertex normals describe (the shadow terminator fix), the shading normal's plane through
  /// position, the one below which the light's factor has no share.
  Vec3 horizon_point, horizon_normal;
  uint32_t mesh = 0;
  /// The specular lobe (penumbra::Material): its F0 per channel, zero where the surface has
  /// none; its roughness; and the unit direction back along the ray that found the point.
  Vec3 specular_f0{0, 0, 0};
  float roughness = 1;
  Vec3 to_viewer;
  bool glossy() const { return max_component(specular_f0) > 0; }
};

/// Irradiance at a point, the specular lobe's reflected radiance, how much of the lights'
/// unoccluded illumination reached it (luminance-weighted, for the visible-fraction AOV), and what
/// it cost.
struct DirectLight {
  Vec3 irradiance;
  Vec3 specular;  ///< radiance the specular lobe reflects towards to_viewer (glossy points)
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
  /// Which shading of the pixels this is: 0 for their centres, 1.. for the other surfaces an
  /// anti-aliased pixel sees (render/tile_renderer.h). Estimators draw independent numbers for
  /// each (bounce, layer): seed_stream().
  int layer = 0;
  const ShadingPoint* points = nullptr;
  /// When set, estimators stop early (the results are then discarded): a long tile does not
  /// delay a cancel.
  const std::atomic<bool>* cancel = nullptr;
  bool cancelled() const { return cancel && cancel->load(std::memory_order_relaxed); }
  /// A number for (bounce, layer), the bounce itself on layer 0.
  uint32_t seed_stream() const {
    return uint32_t(bounce + layer * (RenderLimits::kMaxReflectionDepth + 1));
  }
};

/// Counters an estimator adds to (one per thread; summed by the renderer): the backend's, and
/// the estimator's own, which it names in counter_names().
struct EstimatorCounters {
  static constexpr int kMaxNamed = 32;
  backend::QueryCounters queries;
  uint64_t named[kMaxNamed] = {};
};

class DirectLightEstimator {
 public:
  virtual ~DirectLightEstimator() = default;
  /// Fills out[i] for every valid grid point (others are left as they are). `seed` is the render
  /// seed; the result must depend only on it, the scene and the grid's pixel coordinates.
  virtual void estimate(const PointGrid& grid, uint64_t seed, EstimatorCounters& counters,
                        DirectLight* out) const = 0;
  /// Tiles start on multiples of this many pixels, so that an estimator that works on pixel
  /// blocks sees the same blocks whatever the tile size and thread count.
  virtual int tile_alignment() const { return 1; }
  /// The names of EstimatorCounters::named[0 .. size), for statistics.
  virtual std::vector<std::string> counter_names() const { return {}; }
  /// The parameters in use, for statistics.
  virtual std::vector<ParameterSetting> parameters() const { return {}; }
};

/// What an estimator is made from.
struct EstimatorContext {
  const Scene& scene;
  const backend::RayQueries& rays;
  const RenderLimits& limits;
  const lights::Environment* sky = nullptr;  ///< the scene's sky, when it has one
  /// The image's pixels, for choices that weigh a cost per scene against a saving per pixel.
  uint64_t pixels = 0;
  /// Structures shared by the estimators made for one render; null: each builds its own.
  EstimatorCache* cache = nullptr;
  /// A budget's render (--budget): visibility tests, not time, are what it spends.
  bool budget = false;
};

/// Given parameter values by key (only the integrator's own are read).
using GivenParameters = std::map<std::string, GivenParameter>;

/// The parameter a quality goal turns (--target-error, --budget; render/quality_pilot.h): one
/// real or integer parameter along which error falls and cost rises, with how they move.
struct QualityKnob {
  std::string parameter;  ///< empty: the integrator takes no quality goal
  double min = 0, max = 0;
  /// Locally, error ~ value^error_exponent and tests ~ value^tests_exponent: the pilot's
  /// first steps, before it has measured the scene's own.
  double error_exponent = 0, tests_exponent = 0;
  double start = 0;  ///< the value first tried for a budget: the integrator's default
  /// The value first tried for a target error (the median of the bench scenes' fits).
  std::function<double(double error)> for_error;
  bool integer = false;  ///< an integer parameter: values are rounded
  /// Parameters of the pilot's reference beside a finer value (and another seed): what makes
  /// its errors its own rather than a finer copy of the trials' (the adaptive one: a shifted
  /// lattice of corner samples).
  std::vector<std::pair<std::string, ParameterValue>> reference;
};

/// An integrator: its name, its parameters, and how to make its estimator (which throws
/// InputError for a bad value). The registry is integrators.cpp.
struct Integrator {
  std::string name;
  std::string summary;
  std::vector<ParameterInfo> parameters;
  std::function<std::unique_ptr<DirectLightEstimator>(const EstimatorContext&,
                                                      const GivenParameters&)>
      make;
  QualityKnob quality;
  /// Its unoccluded light is the closed form, not an estimate: where nothing blocks a light the
  /// image is exact (the conformance suite, tests/test_estimator_conformance.cpp, holds it to).
  bool unoccluded_exact = true;
};

/// The integrator called `name`, or nullptr.
const Integrator* find_integrator(const std::string& name);

/// Adds `integrator` (which must outlive every render) to the registry, after the built-in
/// ones; before any render or thread reads it. A name taken already is a logic_error.
void register_integrator(const Integrator& integrator);

}  // namespace penumbra::integrator
