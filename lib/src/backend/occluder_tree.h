#pragma once
// A coarse hierarchy of the scene's triangles for conservative questions about regions of space
// ("can anything between these receivers and that light block a ray?"), beside the ray-tracing
// BVH. Built with Embree's BVH builder (rtcBuildBVH) into nodes of Penumbra's own: Embree's
// scene BVH answers rays, not regions.
//
// Leaves hold clusters of 16 consecutive triangles of one mesh, each with its box (mesh files are
// written in spatially coherent order, and a cluster's box is only ever a conservative bound of
// what it holds). Clusters, not triangles, are what Embree sorts: the 871k-triangle dragon's tree
// builds in 0.07 s (0.24 s with clusters of 4), and the clusters' boxes in the leaves keep the
// queries as selective. Nodes have four children.

#include <cstdint>
#include <memory>
#include <vector>

#include "penumbra/math.h"
#include "penumbra/scene.h"
#include "triangle_list.h"

namespace penumbra::backend {

/// What a region query asks of the tree. Both answers may err only towards "yes".
class RegionQuery {
 public:
  virtual ~RegionQuery() = default;
  /// Could something inside `box` matter?
  virtual bool may_overlap(const Bounds3& box) const = 0;
  /// Could the triangle (a, b, c) matter?
  virtual bool may_block(Vec3 a, Vec3 b, Vec3 c) const = 0;
  /// may[i] = may_block(triangle i of `span`), for a run of triangles. The default asks
  /// may_block of each; a query that can test many at once overrides it.
  virtual void which_may_block(const TriangleSpan& span, uint8_t* may) const;
};

class OccluderTree {
 public:
  static constexpr int kClusterTriangles = 16;
  /// Builds the hierarchy over every mesh of `scene`, which must outlive it. Throws Error.
  explicit OccluderTree(const Scene& scene);
  ~OccluderTree();
  OccluderTree(const OccluderTree&) = delete;
  OccluderTree& operator=(const OccluderTree&) = delete;

  /// True when some triangle may matter to `query`: descends through the boxes it may overlap
  /// down to the triangles. Adds the nodes it visited to `*visited` when given.
  bool any(const RegionQuery& query, uint64_t* visited = nullptr) const;
  /// Every triangle that may matter to `query`, into `out` (cleared first): the candidate list
  /// that queries inside this one can test instead of the tree. False when there are more than
  /// `cap`, or when finding them would visit more than `max_nodes` nodes: then `out` holds
  /// some of them.
  bool collect(const RegionQuery& query, size_t cap, uint64_t max_nodes, TriangleList& out,
               uint64_t* visited = nullptr) const;

 private:
  bool descend(const RegionQuery& query, uint64_t max_nodes, uint64_t* visited, size_t limit,
               TriangleList* out) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra::backend
