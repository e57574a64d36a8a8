#pragma once
// The geometry stage's output: an indexed triangle mesh with one normal per vertex.
// Mesh files are read into this by mesh_io.h; the scene places copies of it in the world.

#include <array>
#include <cstdint>
#include <vector>

#include "penumbra/math.h"

namespace penumbra {

/// An indexed triangle mesh. `normals` is empty or has one unit normal per position.
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<std::array<uint32_t, 3>> triangles;

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }
  Bounds3 bounds() const;
};

/// A parallelogram corner + [0,1]*edge_u + [0,1]*edge_v as two triangles, facing
/// cross(edge_u, edge_v).
TriangleMesh make_quad_mesh(Vec3 corner, Vec3 edge_u, Vec3 edge_v);

/// Area-weighted smooth vertex normals (degenerate triangles contribute nothing).
std::vector<Vec3> compute_vertex_normals(const TriangleMesh& mesh);

}  // namespace penumbra
