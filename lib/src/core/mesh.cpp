#include "penumbra/mesh.h"

namespace penumbra {

Bounds3 TriangleMesh::bounds() const {
  Bounds3 b;
  for (Vec3 p : positions) b.extend(p);
  return b;
}

void PolygonMesh::add_face(const uint32_t* indices, size_t count) {
  face_indices.insert(face_indices.end(), indices, indices + count);
  face_offsets.push_back(uint32_t(face_indices.size()));
}

bool PolygonMesh::is_triangles() const {
  for (size_t f = 0; f < face_count(); ++f)
    if (face_size(f) != 3) return false;
  return true;
}

Bounds3 PolygonMesh::bounds() const {
  Bounds3 b;
  for (Vec3 p : positions) b.extend(p);
  return b;
}

TriangleMesh triangulate(const PolygonMesh& mesh) {
  TriangleMesh tri;
  tri.positions = mesh.positions;
  tri.normals = mesh.normals;
  tri.triangles.reserve(mesh.face_indices.size());
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    const uint32_t* v = mesh.face(f);
    for (size_t k = 2; k < mesh.face_size(f); ++k) tri.triangles.push_back({v[0], v[k - 1], v[k]});
  }
  return tri;
}

PolygonMesh to_polygon_mesh(const TriangleMesh& mesh) {
  PolygonMesh poly;
  poly.positions = mesh.positions;
  poly.normals = mesh.normals;
  poly.face_indices.reserve(3 * mesh.triangles.size());
  poly.face_offsets.reserve(mesh.triangles.size() + 1);
  for (const auto& t : mesh.triangles) poly.add_face(t.data(), 3);
  return poly;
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
