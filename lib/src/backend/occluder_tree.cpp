// The occluder hierarchy (occluder_tree.h), built by Embree's BVH builder into our nodes.

#include "occluder_tree.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "penumbra/error.h"

namespace penumbra::backend {
namespace {

struct Node {
  bool leaf = false;
};

// Four children a node: half the depth of a binary tree, so fewer boxes to test on the way down.
constexpr unsigned kBranches = 4;
struct Inner : Node {
  Bounds3 bounds[kBranches];
  const Node* child[kBranches] = {};
  int children = 0;
};

// Clusters of kClusterTriangles consecutive triangles of one mesh.
struct Leaf : Node {
  static constexpr int kMax = 8;
  int count = 0;
  uint32_t mesh[kMax], first[kMax];
  Bounds3 box[kMax];  // each cluster's: most are culled here, before their triangles
};

Bounds3 to_bounds(const RTCBounds& b) {
  Bounds3 out;
  out.lo = {b.lower_x, b.lower_y, b.lower_z};
  out.hi = {b.upper_x, b.upper_y, b.upper_z};
  return out;
}

void* create_node(RTCThreadLocalAllocator alloc, unsigned int children, void*) {
  void* p = rtcThreadLocalAlloc(alloc, sizeof(Inner), 16);
  auto* node = new (p) Inner;
  node->children = int(std::min(children, kBranches));
  return node;
}

void set_children(void* node, void** children, unsigned int count, void*) {
  auto* inner = static_cast<Inner*>(node);
  for (unsigned i = 0; i < count && i < kBranches; ++i)
    inner->child[i] = static_cast<const Node*>(children[i]);
}

void set_bounds(void* node, const RTCBounds** bounds, unsigned int count, void*) {
  auto* inner = static_cast<Inner*>(node);
  for (unsigned i = 0; i < count && i < kBranches; ++i) inner->bounds[i] = to_bounds(*bounds[i]);
}

void* create_leaf(RTCThreadLocalAllocator alloc, const RTCBuildPrimitive* prims, size_t count,
                  void*) {
  void* p = rtcThreadLocalAlloc(alloc, sizeof(Leaf), 16);
  auto* leaf = new (p) Leaf;
  leaf->leaf = true;
  leaf->count = int(std::min<size_t>(count, Leaf::kMax));
  for (int i = 0; i < leaf->count; ++i) {
    leaf->mesh[i] = prims[i].geomID;
    leaf->first[i] = prims[i].primID;
    leaf->box[i].lo = {prims[i].lower_x, prims[i].lower_y, prims[i].lower_z};
    leaf->box[i].hi = {prims[i].upper_x, prims[i].upper_y, prims[i].upper_z};
  }
  return leaf;
}

}  // namespace

struct OccluderTree::Impl {
  const Scene& scene;
  RTCDevice device = nullptr;
  RTCBVH bvh = nullptr;
  const Node* root = nullptr;
  Bounds3 bounds;

  explicit Impl(const Scene& s) : scene(s) {}
  ~Impl() {
    if (bvh) rtcReleaseBVH(bvh);
    if (device) rtcReleaseDevice(device);
  }
};

OccluderTree::OccluderTree(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {
  size_t clusters = 0;
  for (const SceneMesh& m : scene.meshes)
    clusters += (m.mesh.triangle_count() + kClusterTriangles - 1) / kClusterTriangles;
  if (clusters == 0) return;
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("cannot create an Embree device for the occluder tree");
  impl_->bvh = rtcNewBVH(impl_->device);

  // Embree wants its build primitives 32-byte aligned.
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  const size_t bytes = (clusters * sizeof(RTCBuildPrimitive) + 31) / 32 * 32;
  std::unique_ptr<RTCBuildPrimitive[], Free> prims(
      static_cast<RTCBuildPrimitive*>(std::aligned_alloc(32, bytes)));
  if (!prims) throw Error("not enough memory for the occluder tree");
  size_t n = 0;
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const TriangleMesh& mesh = scene.meshes[m].mesh;
    for (size_t t = 0; t < mesh.triangle_count(); t += kClusterTriangles) {
      Bounds3 b;
      for (size_t k = t; k < std::min(mesh.triangle_count(), t + kClusterTriangles); ++k)
        for (uint32_t v : mesh.triangles[k]) b.extend(mesh.positions[v]);
      RTCBuildPrimitive& p = prims[n++];
      p.lower_x = b.lo.x, p.lower_y = b.lo.y, p.lower_z = b.lo.z;
      p.upper_x = b.hi.x, p.upper_y = b.hi.y, p.upper_z = b.hi.z;
      p.geomID = unsigned(m);
      p.primID = unsigned(t);
      impl_->bounds.extend(b);
    }
  }
  RTCBuildArguments args = rtcDefaultBuildArguments();
  args.byteSize = sizeof(args);
  args.buildQuality = RTC_BUILD_QUALITY_LOW;  // Morton: boxes good enough for culling, fast
  args.maxBranchingFactor = kBranches;
  args.maxDepth = 64;
  args.minLeafSize = 1;
  args.maxLeafSize = Leaf::kMax;
  args.bvh = impl_->bvh;
  args.primitives = prims.get();
  args.primitiveCount = n;
  args.primitiveArrayCapacity = n;
  args.createNode = create_node;
  args.setNodeChildren = set_children;
  args.setNodeBounds = set_bounds;
  args.createLeaf = create_leaf;
  impl_->root = static_cast<const Node*>(rtcBuildBVH(&args));
  if (!impl_->root || rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw Error("Embree could not build the occluder tree");
}

OccluderTree::~OccluderTree() = default;

void RegionQuery::which_may_block(const TriangleSpan& span, uint8_t* may) const {
  for (size_t i = 0; i < span.count; ++i) {
    auto at = [&](size_t k) { return span.coord[k][i]; };
    may[i] = may_block({at(0), at(1), at(2)}, {at(3), at(4), at(5)}, {at(6), at(7), at(8)});
  }
}

// Depth first through the boxes `query` may overlap down to the triangles, each cluster's
// tested at once; those it may block go to `out` (when given) until there are `limit`. Returns
// true when stopped there or at `max_nodes` nodes.
bool OccluderTree::descend(const RegionQuery& query, uint64_t max_nodes, uint64_t* visited,
                           size_t limit, TriangleList* out) const {
  const Impl& impl = *impl_;
  const Node* root = impl.root;
  if (!root || !query.may_overlap(impl.bounds)) return false;
  const Node* stack[128];
  int top = 0;
  stack[top++] = root;
  uint64_t nodes = 0;
  size_t found = 0;
  bool stopped = false;
  // One cluster's triangles in the layout the query tests (padded to whole vectors).
  alignas(64) float cluster[9][padded(kClusterTriangles)] = {};
  uint8_t may[padded(kClusterTriangles)];
  while (top > 0 && !stopped) {
    const Node* node = stack[--top];
    if (++nodes > max_nodes) {
      stopped = true;
      break;
    }
    if (node->leaf) {
      const auto* leaf = static_cast<const Leaf*>(node);
      for (int i = 0; i < leaf->count && !stopped; ++i) {
        if (!query.may_overlap(leaf->box[i])) continue;
        const TriangleMesh& mesh = impl.scene.meshes[leaf->mesh[i]].mesh;
        const size_t first = leaf->first[i];
        const size_t n = std::min<size_t>(mesh.triangle_count() - first, kClusterTriangles);
        TriangleSpan span;
        span.count = n;
        for (size_t k = 0; k < 9; ++k) span.coord[k] = cluster[k];
        for (size_t t = 0; t < n; ++t) {
          const auto& tri = mesh.triangles[first + t];
          for (size_t v = 0; v < 3; ++v) {
            const Vec3 p = mesh.positions[tri[v]];
            cluster[3 * v][t] = p.x, cluster[3 * v + 1][t] = p.y, cluster[3 * v + 2][t] = p.z;
          }
        }
        query.which_may_block(span, may);
        for (size_t t = 0; t < n && !stopped; ++t) {
          if (!may[t]) continue;
          if (out)
            out->push_back(Triangle{{cluster[0][t], cluster[1][t], cluster[2][t]},
                                    {cluster[3][t], cluster[4][t], cluster[5][t]},
                                    {cluster[6][t], cluster[7][t], cluster[8][t]}});
          stopped = ++found >= limit;
        }
      }
      continue;
    }
    const auto* inner = static_cast<const Inner*>(node);
    for (int i = 0; i < inner->children; ++i)
      if (inner->child[i] && query.may_overlap(inner->bounds[i])) {
        if (top == 128) {  // deeper than expected: say "maybe", never miss
          stopped = true;
          break;
        }
        stack[top++] = inner->child[i];
      }
  }
  if (visited) *visited += nodes;
  return stopped;
}

bool OccluderTree::any(const RegionQuery& query, uint64_t* visited) const {
  return descend(query, UINT64_MAX, visited, 1, nullptr);
}

bool OccluderTree::collect(const RegionQuery& query, size_t cap, uint64_t max_nodes,
                           TriangleList& out, uint64_t* visited) const {
  out.clear();
  return !descend(query, max_nodes, visited, cap + 1, &out);
}

}  // namespace penumbra::backend
