#include "penumbra/mesh_analysis.h"

#include <algorithm>
#include <numeric>
#include <vector>

namespace penumbra {
namespace {

// Union-find over face corners, to count the fans around each vertex.
struct DisjointSets {
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  size_t find(size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(size_t a, size_t b) { parent[find(a)] = find(b); }
  std::vector<size_t> parent;
};

}  // namespace

MeshAnalysis analyze_mesh(const PolygonMesh& mesh) {
  MeshAnalysis a;
  a.vertices = mesh.vertex_count();
  a.faces = mesh.face_count();
  a.bounds = mesh.bounds();
  a.has_normals = mesh.normals.size() == mesh.positions.size() && !mesh.normals.empty();

  // Every directed edge of every face, as (min vertex, max vertex, corner index of its start).
  struct HalfEdge {
    uint32_t lo, hi;
    uint32_t corner_a, corner_b;  // the face corners at its two ends
  };
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(mesh.face_indices.size());
  std::vector<char> used(mesh.vertex_count(), 0);
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    const uint32_t* v = mesh.face(f);
    const size_t n = mesh.face_size(f);
    const uint32_t base = mesh.face_offsets[f];
    a.max_face_size = std::max(a.max_face_size, n);
    a.triangles += n >= 3 ? n - 2 : 0;
    bool repeated = false;
    Vec3 area{};
    for (size_t k = 0; k < n; ++k) {
      const uint32_t p = v[k], q = v[(k + 1) % n];
      used[p] = 1;
      repeated |= p == q || std::count(v, v + n, p) > 1;
      if (k >= 2)
        area += cross(mesh.positions[v[k - 1]] - mesh.positions[v[0]],
                      mesh.positions[v[k]] - mesh.positions[v[0]]);
      half_edges.push_back(
          {std::min(p, q), std::max(p, q), uint32_t(base + k), uint32_t(base + (k + 1) % n)});
    }
    const double face_area = 0.5 * double(length(area));
    a.surface_area += face_area;
    a.degenerate_faces += repeated || !(face_area > 0);
  }
  a.unused_vertices = size_t(std::count(used.begin(), used.end(), 0));

  // Edges: sort the half-edges so equal edges are adjacent.
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
  });
  // Corners around a vertex that share an edge belong to one fan.
  DisjointSets fans(mesh.face_indices.size());
  std::vector<char> vertex_on_bad_edge(mesh.vertex_count(), 0);
  for (size_t i = 0; i < half_edges.size();) {
    size_t j = i;
    while (j < half_edges.size() && half_edges[j].lo == half_edges[i].lo &&
           half_edges[j].hi == half_edges[i].hi)
      ++j;
    const size_t uses = j - i;
    ++a.edges;
    a.boundary_edges += uses == 1;
    if (uses > 2) {
      ++a.non_manifold_edges;
      vertex_on_bad_edge[half_edges[i].lo] = vertex_on_bad_edge[half_edges[i].hi] = 1;
    } else if (uses == 2) {
      // Join the corners at each end of the shared edge.
      const HalfEdge &x = half_edges[i], &y = half_edges[i + 1];
      const auto vertex_of = [&](uint32_t corner) { return mesh.face_indices[corner]; };
      for (uint32_t cx : {x.corner_a, x.corner_b})
        for (uint32_t cy : {y.corner_a, y.corner_b})
          if (vertex_of(cx) == vertex_of(cy)) fans.unite(cx, cy);
    }
    i = j;
  }
  // A manifold vertex has exactly one fan of corners (closed or open).
  std::vector<size_t> first_root(mesh.vertex_count(), SIZE_MAX);
  std::vector<char> many(mesh.vertex_count(), 0);
  for (size_t c = 0; c < mesh.face_indices.size(); ++c) {
    const uint32_t v = mesh.face_indices[c];
    const size_t root = fans.find(c);
    if (first_root[v] == SIZE_MAX)
      first_root[v] = root;
    else if (first_root[v] != root)
      many[v] = 1;
  }
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    a.non_manifold_vertices += many[v] || vertex_on_bad_edge[v];
  return a;
}

}  // namespace penumbra
