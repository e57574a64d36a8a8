#include "penumbra/mesh.h"

namespace penumbra {

Bounds3 TriangleMesh::bounds() const {
  Bounds3 b;
  for (Vec3 p : positions) b.extend(p);
  return b;
}

TriangleMesh make_quad_mesh(Vec3 corner, Vec3 edge_u, Vec3 edge_v) {
  TriangleMesh quad;
  quad.positions = {corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v};
  quad.normals.assign(4, normalize(cross(edge_u, edge_v)));
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  return quad;
}

std::vector<Vec3> compute_vertex_normals(const TriangleMesh& mesh) {
  std::vector<Vec3> normals(mesh.positions.size());
  for (const auto& t : mesh.triangles) {
    Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    Vec3 area_weighted = cross(b - a, c - a);  // length = 2 * area
    for (uint32_t v : t) normals[v] += area_weighted;
  }
  for (Vec3& n : normals) {
    n = normalize(n);
    if (n == Vec3{}) n = Vec3{0, 1, 0};  // isolated or degenerate-only vertex: any unit vector
  }
  return normals;
}

}  // namespace penumbra
