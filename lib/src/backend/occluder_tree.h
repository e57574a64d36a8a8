#pragma once
// A coarse hierarchy of the scene's triangles for conservative questions about regions of space
// ("can anything between these receivers and that light block a ray?"), beside the ray-tracing
// BVH. Built with Embree's BVH builder (rtcBuildBVH) into nodes of Penumbra's own: Embree's
// scene BVH answers rays, not regions.
//
// Leaves hold clusters of a few consecutive triangles of one mesh (mesh files are written in
// spatially coherent order, and a cluster's box is only ever a conservative bound of what it
// holds): a quarter of the build's memory of one entry a triangle.

#include <cstdint>
#include <memory>

#include "penumbra/math.h"
#include "penumbra/scene.h"

namespace penumbra::backend {

/// What a region query asks of the tree. Both answers may err only towards "yes".
class RegionQuery {
 public:
  virtual ~RegionQuery() = default;
  /// Could something inside `box` matter?
  virtual bool may_overlap(const Bounds3& box) const = 0;
  /// Could the triangle (a, b, c) matter?
  virtual bool may_block(Vec3 a, Vec3 b, Vec3 c) const = 0;
};

class OccluderTree {
 public:
  static constexpr int kClusterTriangles = 4;
  /// Builds the hierarchy over every mesh of `scene`, which must outlive it. Throws Error.
  explicit OccluderTree(const Scene& scene);
  ~OccluderTree();
  OccluderTree(const OccluderTree&) = delete;
  OccluderTree& operator=(const OccluderTree&) = delete;

  /// True when some triangle may matter to `query`: descends through the boxes it may overlap
  /// down to the triangles. Adds the nodes it visited to `*visited` when given.
  bool any(const RegionQuery& query, uint64_t* visited = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra::backend
