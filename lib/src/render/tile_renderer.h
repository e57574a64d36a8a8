#pragma once
// One tile of the image: camera rays, the estimator on their hits, mirror bounces, and adaptive
// anti-aliasing.
//
// Anti-aliasing supersamples only the pixels whose centre sees another surface than one of its
// eight neighbours' (surface_key.h: the mesh, the normal, a depth step, or what a mirror
// shows). Such a pixel gets `pixel_samples` camera rays at scrambled-Sobol' positions inside it
// (a box filter: the pixel's own area, so tiles stay independent and the result is exactly the
// mean a converged supersampled render converges to). The samples are grouped by the surface
// they see: those on the centre's surface take the centre's shading, and each other surface is
// shaded once, through the estimator like any point ("layers": a grid of the tile's shape whose
// points are the pixels' first sample on a surface not yet shaded). The lights are thus solved
// once per surface a pixel sees, not once per sample, and shadow edges stay the estimator's
// business. Everything depends only on the pixel, its neighbours and the seed, so images do not
// depend on the tile size or the thread count.

#include <atomic>
#include <cstdint>
#include <vector>

#include "../backend/ray_queries.h"
#include "../integrator/direct_light_estimator.h"
#include "../lights/environment.h"
#include "../lights/light_model.h"
#include "penumbra/camera.h"
#include "penumbra/image.h"
#include "penumbra/scene.h"
#include "surface_key.h"

namespace penumbra::renderer {

/// What the tiles of one render share.
struct TileSettings {
  Camera camera;
  uint64_t seed = 0;
  int reflection_depth = 1;
  int pixel_samples = 1;                     ///< 1: one ray through each pixel centre
  bool terminator_offset = true;             ///< RenderParams::terminator_offset
  const lights::Environment* sky = nullptr;  ///< the scene's sky, when it has one
};

/// What a thread's tiles cost, summed by the renderer.
struct TileCounters {
  integrator::EstimatorCounters estimator;
  uint64_t reflection_rays = 0;
  uint64_t supersampled_pixels = 0;  ///< pixels that took pixel_samples camera rays
  uint64_t extra_shaded_points = 0;  ///< surfaces shaded beyond each pixel's centre
  void add(const TileCounters& other) {
    estimator.queries.add(other.estimator.queries);
    for (int c = 0; c < integrator::EstimatorCounters::kMaxNamed; ++c)
      estimator.named[c] += other.estimator.named[c];
    reflection_rays += other.reflection_rays;
    supersampled_pixels += other.supersampled_pixels;
    extra_shaded_points += other.extra_shaded_points;
  }
};

/// What shades a hit: its material, and the albedo there (the material's, tinted by the mesh's
/// vertex colours).
struct SurfaceMaterial {
  uint32_t index = 0;
  Vec3 albedo;
  Vec3 emission;  ///< what the surface emits towards the ray (zero from its back)
  /// The ray saw a visible light (RectLight::visible) before any surface: `emission` is its
  /// radiance, and there is no point to shade.
  bool light = false;
};

class TileRenderer {
 public:
  TileRenderer(const Scene& scene, const backend::RayQueries& rays,
               const integrator::DirectLightEstimator& estimator, const TileSettings& settings,
               const std::atomic<bool>* cancel);

  /// The image's channels, width x height floats each; or, with a stride, a window of it
  /// whose top-left pixel is (x_origin, y_origin) (the quality pilot packs its tiles so).
  struct Output {
    float *R, *G, *B, *A, *tests, *fraction, *noise;
    int stride = 0;  ///< floats a row; 0: the camera's width
    int x_origin = 0, y_origin = 0;
    /// Adds the channels a render writes to `image` (R G B A and the visibility AOVs) and
    /// points at them.
    static Output channels_of(Image& image);
    /// The window of this output that starts `offset` floats in, `stride` floats a row, with
    /// pixel (x_origin, y_origin) first.
    Output window(size_t offset, int stride, int x_origin, int y_origin) const;
  };

  /// Renders the tile at (x0, y0) of size w x h into `out`.
  void render(int x0, int y0, int w, int h, const Output& out, TileCounters& counters) const;

 private:
  // One shading of the tile: a camera ray per active pixel, through the bounces.
  struct Layer {
    std::vector<Vec3> radiance;
    std::vector<Vec3> direct;  // the first hit's direct light, a part of radiance
    std::vector<float> alpha, fraction, noise;
    std::vector<uint32_t> tests;
    std::vector<SurfaceKey> key;
  };
  void shade(int x0, int y0, int w, int h, const std::vector<Vec3>& directions,
             const std::vector<uint8_t>* active, int layer, Layer& out,
             TileCounters& counters) const;
  // Supersamples the pixels on edges; replaces their radiance, alpha and tests in `centre`.
  void antialias(int x0, int y0, int w, int h, Layer& centre, TileCounters& counters) const;
  // An edge pixel's samples: where they look, what they hit, and the layer that shades each.
  struct EdgeSample {
    Vec3 direction;
    SurfaceKey key;
    integrator::ShadingPoint point;  // the camera ray's hit
    SurfaceMaterial material;
    int layer = -1;  // -1 until a shaded surface matches
  };
  struct EdgePixel {
    size_t index;
    std::vector<EdgeSample> samples;
  };
  // The keys of the tile's pixels and of a ring of kEdgeReach pixels around it (traced, not
  // shaded), by (x + kEdgeReach, y + kEdgeReach) in rows of w + 2 kEdgeReach.
  std::vector<std::optional<SurfaceKey>> key_ring(int x0, int y0, int w, int h, const Layer& centre,
                                                  TileCounters& counters) const;
  // The pixels whose neighbours within kEdgeReach see another surface, with their samples.
  std::vector<EdgePixel> edge_pixels(int x0, int y0, int w, int h,
                                     const std::vector<std::optional<SurfaceKey>>& ring,
                                     TileCounters& counters) const;
  // Shades layer after layer the first sample of each pixel on a surface no layer has yet.
  void shade_layers(int x0, int y0, int w, int h, std::vector<EdgePixel>& edges,
                    std::vector<Layer>& layers, TileCounters& counters) const;
  void filter(const std::vector<EdgePixel>& edges, const std::vector<Layer>& layers,
              Layer& centre) const;
  // The keys of `count` camera rays, tracing exactly what shade() traces for them (no
  // shading), in packets of 16; the camera rays' hits in `primary`.
  void trace_keys(const Vec3* directions, int count, TileCounters& counters, SurfaceKey* keys,
                  integrator::ShadingPoint* primary, SurfaceMaterial* primary_material) const;
  // Every light's and the sky's irradiance at `p` as if nothing stood between (closed forms).
  Vec3 unoccluded_light(const integrator::ShadingPoint& p) const;
  bool trace(const backend::Ray& ray, integrator::ShadingPoint& sp, SurfaceMaterial& material,
             TileCounters& counters) const;
  // At most 16 rays traced as one packet: hit[i] says whether ray i hit.
  void trace(const backend::Ray* rays, int count, integrator::ShadingPoint* sp,
             SurfaceMaterial* material, bool* hit, TileCounters& counters) const;
  // The shading point and material of a ray's hit (false: it hit nothing).
  bool take_hit(const backend::Ray& ray, const std::optional<backend::SurfaceHit>& hit,
                integrator::ShadingPoint& sp, SurfaceMaterial& material) const;
  // The mirror direction at `p` for a ray along `d`, or none when the shading normal bends it
  // below the surface.
  bool reflect(const integrator::ShadingPoint& p, Vec3 d, Vec3& reflected) const;
  bool is_mirror(uint32_t material) const;
  // What a ray that leaves the scene along `d` sees: the background, or the sky.
  Vec3 escaped(Vec3 d) const;
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }

  // The lights camera and mirror rays see (RectLight::visible, PolygonLight::visible).
  std::vector<std::unique_ptr<lights::LightModel>> visible_lights_;
  const Scene& scene_;
  const backend::RayQueries& rays_;
  const integrator::DirectLightEstimator& estimator_;
  const TileSettings& settings_;
  const std::atomic<bool>* cancel_;
};

}  // namespace penumbra::renderer
