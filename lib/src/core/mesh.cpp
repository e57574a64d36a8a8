#include "penumbra/mesh.h"

#include <string>

#include "penumbra/error.h"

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

namespace {

// Each fan triangle's material: its face's.
std::vector<uint32_t> fan_materials(const PolygonMesh& mesh) {
  std::vector<uint32_t> out;
  if (mesh.face_materials.size() != mesh.face_count()) return out;
  for (size_t f = 0; f < mesh.face_count(); ++f)
    if (mesh.face_size(f) >= 3)
      out.insert(out.end(), mesh.face_size(f) - 2, mesh.face_materials[f]);
  return out;
}

// Fan triangles of every face, in order.
std::vector<std::array<uint32_t, 3>> fan_triangles(const PolygonMesh& mesh) {
  size_t count = 0;
  for (size_t f = 0; f < mesh.face_count(); ++f)
    if (mesh.face_size(f) >= 3) count += mesh.face_size(f) - 2;
  std::vector<std::array<uint32_t, 3>> triangles(count);
  auto* out = triangles.data();
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    const uint32_t* v = mesh.face(f);
    for (size_t k = 2; k < mesh.face_size(f); ++k) *out++ = {v[0], v[k - 1], v[k]};
  }
  return triangles;
}

}  // namespace

TriangleMesh triangulate(const PolygonMesh& mesh) {
  TriangleMesh tri;
  tri.positions = mesh.positions;
  tri.normals = mesh.normals;
  tri.colors = mesh.colors;
  tri.texcoords = mesh.texcoords;
  tri.triangles = fan_triangles(mesh);
  tri.triangle_materials = fan_materials(mesh);
  if (!tri.triangle_materials.empty()) tri.materials = mesh.materials;
  return tri;
}

TriangleMesh triangulate(PolygonMesh&& mesh) {
  TriangleMesh tri;
  tri.triangles = fan_triangles(mesh);
  tri.triangle_materials = fan_materials(mesh);
  if (!tri.triangle_materials.empty()) tri.materials = std::move(mesh.materials);
  tri.positions = std::move(mesh.positions);
  tri.normals = std::move(mesh.normals);
  tri.colors = std::move(mesh.colors);
  tri.texcoords = std::move(mesh.texcoords);
  return tri;
}

PolygonMesh triangulated(const PolygonMesh& mesh) {
  return to_polygon_mesh(triangulate(mesh));
}

PolygonMesh to_polygon_mesh(const TriangleMesh& mesh) {
  PolygonMesh poly;
  poly.positions = mesh.positions;
  poly.normals = mesh.normals;
  poly.colors = mesh.colors;
  poly.texcoords = mesh.texcoords;
  if (mesh.triangle_materials.size() == mesh.triangles.size()) {
    poly.materials = mesh.materials;
    poly.face_materials = mesh.triangle_materials;
  }
  poly.face_indices.reserve(3 * mesh.triangles.size());
  poly.face_offsets.reserve(mesh.triangles.size() + 1);
  for (const auto& t : mesh.triangles) poly.add_face(t.data(), 3);
  return poly;
}

TriangleMesh make_triangle_mesh(const float* positions, size_t vertex_count,
                                const uint32_t* indices, size_t triangle_count,
                                const float* normals) {
  TriangleMesh mesh;
  mesh.positions.reserve(vertex_count);
  for (size_t i = 0; i < vertex_count; ++i) {
    const Vec3 p{positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]};
    if (!is_finite(p))
      throw InputError("mesh arrays: vertex " + std::to_string(i) + " is not finite");
    mesh.positions.push_back(p);
  }
  mesh.triangles.reserve(triangle_count);
  for (size_t t = 0; t < triangle_count; ++t) {
    std::array<uint32_t, 3> tri{indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
    for (uint32_t v : tri)
      if (v >= vertex_count)
        throw InputError("mesh arrays: triangle " + std::to_string(t) + " indexes vertex " +
                         std::to_string(v) + " of " + std::to_string(vertex_count));
    mesh.triangles.push_back(tri);
  }
  if (normals) {
    for (size_t i = 0; i < vertex_count; ++i)
      mesh.normals.push_back(
          normalize(Vec3{normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]}));
  } else {
    mesh.normals = compute_vertex_normals(mesh);
  }
  return mesh;
}

TriangleMesh make_quad_mesh(Vec3 corner, Vec3 edge_u, Vec3 edge_v) {
  TriangleMesh quad;
  quad.positions = {corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v};
  quad.normals.assign(4, normalize(cross(edge_u, edge_v)));
  quad.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  return quad;
}

std::vector<Vec3> compute_vertex_normals(const TriangleMesh& mesh) {
  std::vector<Vec3> normals;
  compute_vertex_normals(mesh, normals);
  return normals;
}

void compute_vertex_normals(const TriangleMesh& mesh, std::vector<Vec3>& normals) {
  normals.assign(mesh.positions.size(), Vec3{});
  for (const auto& t : mesh.triangles) {
    Vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    Vec3 area_weighted = cross(b - a, c - a);  // length = 2 * area
    for (uint32_t v : t) normals[v] += area_weighted;
  }
  for (Vec3& n : normals) {
    n = normalize(n);
    if (n == Vec3{}) n = Vec3{0, 1, 0};  // isolated or degenerate-only vertex: any unit vector
  }
}

}  // namespace penumbra
