// Flat arrays from OpenMesh's readers (flat_importer.h).

#include "flat_importer.h"

#include <OpenMesh/Core/System/omstream.hh>

namespace penumbra::geometry {

FlatImporter::VertexHandle FlatImporter::add_vertex(const Vec3f& p) {
  const int index = int(n_vertices());
  mesh_.positions.insert(mesh_.positions.end(), {p[0], p[1], p[2]});
  // Attributes already present grow with the vertices, so that they stay one per vertex.
  if (!mesh_.normals.empty()) mesh_.normals.resize(mesh_.positions.size());
  if (!mesh_.colors.empty()) mesh_.colors.resize(mesh_.positions.size());
  if (!mesh_.texcoords.empty()) mesh_.texcoords.resize(2 * n_vertices());
  return VertexHandle(index);
}

FlatImporter::FaceHandle FlatImporter::add_face(const VHandles& vertices) {
  const size_t n = vertices.size();
  if (n < 3) return FaceHandle();
  // Handles are indices; as unsigned, an invalid one (-1) is out of range too.
  const uint32_t count = uint32_t(n_vertices());
  const uint32_t* v = reinterpret_cast<const uint32_t*>(vertices.data());
  static_assert(sizeof(VertexHandle) == sizeof(uint32_t));
  for (size_t i = 0; i < n; ++i) {
    if (v[i] >= count) {
      omerr() << "FlatImporter: Face contains invalid vertex index\n";
      return FaceHandle();
    }
    for (size_t j = 0; j < i; ++j)
      if (v[j] == v[i]) {
        omerr() << "FlatImporter: Face has equal vertices\n";
        return FaceHandle();
      }
  }
  mesh_.indices.insert(mesh_.indices.end(), v, v + n);
  mesh_.add_face_size(uint32_t(n));
  return FaceHandle(int(mesh_.faces - 1));
}

void FlatImporter::set_point(VertexHandle v, const Vec3f& p) {
  if (!v.is_valid() || size_t(v.idx()) >= n_vertices()) return;
  for (int k = 0; k < 3; ++k) mesh_.positions[3 * size_t(v.idx()) + k] = p[k];
}

void FlatImporter::set_attribute(std::pmr::vector<float>& values, size_t width, VertexHandle v,
                                 const float* x) {
  if (!v.is_valid() || size_t(v.idx()) >= n_vertices()) return;
  if (values.empty()) values.resize(width * n_vertices());
  for (size_t k = 0; k < width; ++k) values[width * size_t(v.idx()) + k] = x[k];
}

void FlatImporter::set_normal(VertexHandle v, const Vec3f& n) {
  set_attribute(mesh_.normals, 3, v, n.data());
}

void FlatImporter::set_normal(FaceHandle f, const Vec3f& n) {
  if (!f.is_valid() || size_t(f.idx()) >= mesh_.faces) return;
  if (mesh_.face_normals.size() < 3 * mesh_.faces) mesh_.face_normals.resize(3 * mesh_.faces);
  for (int k = 0; k < 3; ++k) mesh_.face_normals[3 * size_t(f.idx()) + size_t(k)] = n[k];
}

void FlatImporter::set_color(VertexHandle v, const Vec3uc& c) {
  set_color(v, Vec3f(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f));
}

void FlatImporter::set_color(VertexHandle v, const Vec3f& c) {
  set_attribute(mesh_.colors, 3, v, c.data());
}

void FlatImporter::set_texcoord(VertexHandle v, const Vec2f& t) {
  set_attribute(mesh_.texcoords, 2, v, t.data());
}

void FlatImporter::reserve(unsigned int vertices, unsigned int, unsigned int faces) {
  // Bounded, so that a corrupt header cannot reserve the machine away.
  constexpr unsigned kMaxReserve = 1u << 26;
  mesh_.positions.reserve(3 * size_t(std::min(vertices, kMaxReserve)));
  mesh_.indices.reserve(3 * size_t(std::min(faces, kMaxReserve)));
}

}  // namespace penumbra::geometry
