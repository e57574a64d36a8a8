#pragma once
// The intersection backend: closest-hit queries for camera and reflection rays, occlusion
// queries single and 4/8/16 wide for shadow rays. Embree is behind this interface; nothing
// here names an Embree type. Every occlusion query adds its active lanes to a caller-owned
// counter (the visibility tests Penumbra's claims are measured in), so counting costs no
// shared-memory traffic between threads.

#include <cstdint>
#include <memory>
#include <optional>

#include "penumbra/math.h"
#include "penumbra/render.h"
#include "penumbra/scene.h"

namespace penumbra::backend {

struct Ray {
  Vec3 origin;
  Vec3 direction;
  float tnear = 0;
  float tfar = INFINITY;
};

/// A closest hit: where, the surface's normals there and what it is made of.
struct SurfaceHit {
  float t = 0;
  Vec3 position;
  Vec3 geometric_normal;  ///< unit, as wound (not flipped toward the ray)
  Vec3 shading_normal;    ///< unit, interpolated vertex normal
  Vec3 color{1, 1, 1};    ///< the interpolated vertex colour (white without one)
  TexCoord texcoord;      ///< the interpolated texture coordinate (0, 0 without any)
  /// Where shadow rays should start instead of `position` so that a smooth-shaded low-poly
  /// surface does not shadow itself along its facets (Hanika, "Hacking the Shadow Terminator",
  /// Ray Tracing Gems II, 2021): the hit moved onto the curved surface the vertex normals
  /// describe, [0] for the side the normals face, [1] for the other. `position` where the
  /// triangle has no usable shading normal.
  Vec3 terminator_position[2];
  uint32_t mesh = 0;
  uint32_t material = 0;
};

/// N shadow rays in structure-of-arrays form, aligned as Embree's packets need. Inactive lanes
/// have valid = 0; after a query, occluded[i] is 1 for active lanes that hit something.
template <int N>
struct alignas(64) ShadowPacket {
  float org_x[N], org_y[N], org_z[N];
  float dir_x[N], dir_y[N], dir_z[N];
  float tnear[N], tfar[N];
  int32_t valid[N];
  int32_t occluded[N];

  void clear() {
    for (int i = 0; i < N; ++i) valid[i] = 0;
  }
  void set(int i, Vec3 origin, Vec3 dir, float t_max) {
    org_x[i] = origin.x, org_y[i] = origin.y, org_z[i] = origin.z;
    dir_x[i] = dir.x, dir_y[i] = dir.y, dir_z[i] = dir.z;
    tnear[i] = 0, tfar[i] = t_max;
    valid[i] = -1;
  }
};

/// Per-thread query counters, summed by the renderer.
struct QueryCounters {
  uint64_t visibility_tests = 0;
  uint64_t closest_hit_queries = 0;
  uint64_t occlusion_cycles = 0;  ///< TSC cycles spent inside occlusion queries
  uint64_t intersect_cycles = 0;  ///< TSC cycles spent inside closest-hit queries
  /// Occlusion queries issued, and their active lanes, by width: 1, 4, 8, 16.
  static constexpr int kWidths[4] = {1, 4, 8, 16};
  uint64_t queries_by_width[4] = {};
  uint64_t active_by_width[4] = {};
  static constexpr int width_index(int width) {
    return width == 1 ? 0 : width == 4 ? 1 : width == 8 ? 2 : 3;
  }
  void add(const QueryCounters& o) {
    visibility_tests += o.visibility_tests;
    closest_hit_queries += o.closest_hit_queries;
    occlusion_cycles += o.occlusion_cycles;
    intersect_cycles += o.intersect_cycles;
    for (int w = 0; w < 4; ++w)
      queries_by_width[w] += o.queries_by_width[w], active_by_width[w] += o.active_by_width[w];
  }
};

/// An acceleration structure over a scene's meshes.
class RayQueries {
 public:
  /// Builds the BVH at `quality` (not automatic). Meshes whose positions have room for one more
  /// element (Embree's SIMD loads read past the last vertex) are shared with Embree, not
  /// copied: the scene must outlive this. Throws Error on a device or build error.
  explicit RayQueries(const Scene& scene, BvhQuality quality = BvhQuality::medium);
  ~RayQueries();
  RayQueries(const RayQueries&) = delete;
  RayQueries& operator=(const RayQueries&) = delete;

  std::optional<SurfaceHit> intersect(const Ray& ray, QueryCounters& counters) const;
  /// The closest hits of `count` rays, traced 16 at a time as a packet (a pixel's camera
  /// samples, a row of pixels: coherent rays share their traversal).
  void intersect(const Ray* rays, int count, std::optional<SurfaceHit>* hits,
                 QueryCounters& counters) const;
  bool occluded(const Ray& ray, QueryCounters& counters) const;
  void occluded(ShadowPacket<4>& packet, QueryCounters& counters) const;
  void occluded(ShadowPacket<8>& packet, QueryCounters& counters) const;
  void occluded(ShadowPacket<16>& packet, QueryCounters& counters) const;

  /// How far to move a ray origin off the surface at p: scales with |p| so that huge and tiny
  /// scenes both avoid self-intersection (and light leaks through thin walls).
  float origin_offset(Vec3 p) const;

 private:
  SurfaceHit surface_hit(uint32_t geom, uint32_t prim, float u, float v, float t) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Sets flush-to-zero and denormals-are-zero on the calling thread (Embree's recommendation;
/// denormals slow traversal badly). Call at the start of every render task.
void enable_fast_float_mode();

}  // namespace penumbra::backend
