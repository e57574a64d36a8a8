#pragma once
// The shaft from a block of receivers to a light (after Haines & Wallace, "Shaft culling for
// efficient ray-cast radiosity", 1994): the box around both, cut by the faces of the convex hull
// of the receivers' box and the light's hull; for a single receiver, the pyramid from its
// shadow-ray origin over the light. It holds every shadow ray from the receivers to the light,
// so a block whose shaft holds no triangle is lit by the whole light: proven, with no ray.
//
// With receiver culling: when the whole light is above every receiver's tangent plane, geometry
// below all those planes cannot block any of their rays (the ground a block lies on, the surface
// around a point). And a triangle with the whole shaft on one side of its own plane cannot
// block either (a receiver's neighbours on its surface). Every test only ever errs towards
// "may block".
//
// It is the integrator's: the backend answers where triangles are (occluder_tree.h), the lights
// say where they are (LightModel::hull), and the integrator, which owns the visibility loop,
// decides what a proof is worth.

#include <vector>

#include "../backend/occluder_tree.h"
#include "direct_light_estimator.h"

namespace penumbra::integrator {

class Shaft final : public backend::RegionQuery {
 public:
  /// The shaft from `points` (their surface positions and shadow-ray origins) to the convex hull
  /// of `light_hull`.
  Shaft(const std::vector<const ShadingPoint*>& points, const std::vector<Vec3>& light_hull);
  Shaft() = default;
  /// Makes this the shaft from `points` to `light_hull`, reusing its storage.
  void reset(const std::vector<const ShadingPoint*>& points, const std::vector<Vec3>& light_hull);

  bool may_overlap(const Bounds3& box) const override;
  bool may_block(Vec3 a, Vec3 b, Vec3 c) const override;
  /// may_block of a run of triangles at once, in SIMD lanes (shaft_kernel.h).
  void which_may_block(const backend::TriangleSpan& span, uint8_t* may) const override;

  int plane_count() const { return int(planes_.size()); }
  bool culls_receivers() const { return !receivers_.empty(); }

 private:
  // Receivers of more tangent planes than this (a curved surface's) are not culled: every
  // box would be tested against each plane, and below them all is rare.
  static constexpr size_t kMaxReceiverPlanes = 8;
  struct Plane {
    Vec3 n;
    float d;  // inside: dot(n, x) <= d
  };
  // Receivers sharing a geometric normal share one plane: below it is below all of theirs.
  struct Receiver {
    Vec3 n;
    float below;  // culled: dot(n, x) < below for every vertex
  };
  bool below_receivers(const Vec3* corners, int count) const;
  bool pyramid(Vec3 apex, const std::vector<Vec3>& light, float pad);

  Bounds3 box_;
  std::vector<Vec3>
      hull_;  // the shaft's corners: the receivers' (or the ray origin) and the light's
  float pad_ = 0;
  // One receiver: hull_[0] is its shadow-ray origin, the apex of every ray, and a plane through
  // it and a triangle's edge with the light wholly on the other side separates the two (the
  // central projection's own test: the triangle's shadow on the light's plane misses the light).
  // The light's corners relative to that apex; empty for more receivers.
  std::vector<Vec3> apex_light_;
  std::vector<Plane> planes_;
  std::vector<Receiver> receivers_;
};

/// The triangles of `tree` that may block a ray from `points` to the light of hull
/// `light_hull`, into `out`: OccluderTree::collect through this thread's shaft (its storage
/// kept). False where there are more than `cap`, or finding them visits more than `max_nodes`.
bool collect_shaft_triangles(const backend::OccluderTree& tree,
                             const std::vector<const ShadingPoint*>& points,
                             const std::vector<Vec3>& light_hull, size_t cap, uint64_t max_nodes,
                             backend::TriangleList& out, uint64_t* visited);

}  // namespace penumbra::integrator
