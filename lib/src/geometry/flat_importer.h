#pragma once
// An OpenMesh importer that keeps what a renderer or a converter uses (positions, per-vertex
// normals, texture coordinates and colours, faces as index lists) in flat arrays, instead of
// building OpenMesh's half-edge mesh. Building that mesh was 90% of reading a large file, and
// nothing downstream walks its connectivity (mesh_analysis.h derives topology from the faces).
//
// It mirrors what OpenMesh's own importer (ImporterT) accepts, so files read the same: a face
// with fewer than 3 vertices, an index out of range or a vertex used twice is refused (and said
// on omerr()); a non-manifold face is kept, with the file's own vertices (ImporterT gives such a
// face copies of them, which only a half-edge mesh needs). OpenMesh's OM reader needs a mesh
// kernel to read into, which this has not: OM files go through OpenMesh's own mesh.

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include <cstdint>
#include <memory_resource>
#include <vector>

namespace penumbra::geometry {

/// What FlatImporter collects, in memory from `memory` (the helper's is a memory file its caller
/// reads: mesh_transfer.h). Vertex v's position is positions[3v .. 3v+2]; normals, texcoords
/// (uv) and colours (rgb in [0, 1]) are empty, or one per vertex once the reader set any.
struct FlatMesh {
  explicit FlatMesh(std::pmr::memory_resource* memory = std::pmr::get_default_resource())
      : positions(memory),
        normals(memory),
        texcoords(memory),
        colors(memory),
        face_normals(memory),
        face_sizes(memory),
        indices(memory) {}
  std::pmr::vector<float> positions, normals, texcoords, colors;
  /// Per face (xyz), or empty: the normals a file gives its faces (OM can), for a flat mesh.
  std::pmr::vector<float> face_normals;
  /// Each face's vertex count, face after face, once a face is not a triangle (until then
  /// empty: 4 bytes a face that need not be touched).
  std::pmr::vector<uint32_t> face_sizes;
  std::pmr::vector<uint32_t> indices;
  size_t faces = 0;
  bool triangles_only = true;  ///< every face so far is a triangle

  /// Records a face of `size` vertices (after its indices).
  void add_face_size(uint32_t size) {
    if (size != 3 && triangles_only) face_sizes.assign(faces, 3), triangles_only = false;
    if (!triangles_only) face_sizes.push_back(size);
    ++faces;
  }
};

class FlatImporter final : public OpenMesh::IO::BaseImporter {
 public:
  using VertexHandle = OpenMesh::VertexHandle;
  using FaceHandle = OpenMesh::FaceHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;
  using EdgeHandle = OpenMesh::EdgeHandle;
  using Vec2f = OpenMesh::Vec2f;
  using Vec3f = OpenMesh::Vec3f;
  using Vec3d = OpenMesh::Vec3d;
  using Vec3uc = OpenMesh::Vec3uc;
  using Vec4uc = OpenMesh::Vec4uc;
  using Vec4f = OpenMesh::Vec4f;
  using StatusInfo = OpenMesh::Attributes::StatusInfo;

  explicit FlatImporter(FlatMesh& mesh) : mesh_(mesh) {}

  VertexHandle add_vertex(const Vec3f& p) override;
  VertexHandle add_vertex(const Vec3d& p) override { return add_vertex(Vec3f(p)); }
  VertexHandle add_vertex() override { return add_vertex(Vec3f(0, 0, 0)); }
  FaceHandle add_face(const VHandles& vertices) override;

  void set_point(VertexHandle v, const Vec3f& p) override;
  void set_normal(VertexHandle v, const Vec3f& n) override;
  void set_normal(VertexHandle v, const Vec3d& n) override { set_normal(v, Vec3f(n)); }
  void set_color(VertexHandle v, const Vec3uc& c) override;
  void set_color(VertexHandle v, const Vec4uc& c) override {
    set_color(v, Vec3uc(c[0], c[1], c[2]));
  }
  void set_color(VertexHandle v, const Vec3f& c) override;
  void set_color(VertexHandle v, const Vec4f& c) override { set_color(v, Vec3f(c[0], c[1], c[2])); }
  void set_texcoord(VertexHandle v, const Vec2f& t) override;
  void set_texcoord(VertexHandle v, const Vec3f& t) override { set_texcoord(v, Vec2f(t[0], t[1])); }

  // What a renderer does not keep: topology, per-face and per-edge data, statuses, face
  // texcoords.
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_status(VertexHandle, const StatusInfo&) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const Vec2f&) override {}
  void set_texcoord(HalfedgeHandle, const Vec3f&) override {}
  void set_status(HalfedgeHandle, const StatusInfo&) override {}
  void set_color(EdgeHandle, const Vec3uc&) override {}
  void set_color(EdgeHandle, const Vec4uc&) override {}
  void set_color(EdgeHandle, const Vec3f&) override {}
  void set_color(EdgeHandle, const Vec4f&) override {}
  void set_status(EdgeHandle, const StatusInfo&) override {}
  void set_normal(FaceHandle f, const Vec3f& n) override;
  void set_normal(FaceHandle f, const Vec3d& n) override { set_normal(f, Vec3f(n)); }
  void set_color(FaceHandle, const Vec3uc&) override {}
  void set_color(FaceHandle, const Vec4uc&) override {}
  void set_color(FaceHandle, const Vec3f&) override {}
  void set_color(FaceHandle, const Vec4f&) override {}
  void set_status(FaceHandle, const StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

  void reserve(unsigned int vertices, unsigned int edges, unsigned int faces) override;
  size_t n_vertices() const override { return mesh_.positions.size() / 3; }
  size_t n_faces() const override { return mesh_.faces; }
  size_t n_edges() const override { return 0; }

 private:
  // A per-vertex array that appears when a reader first sets it (zeros for earlier vertices).
  void set_attribute(std::pmr::vector<float>& values, size_t width, VertexHandle v, const float* x);

  FlatMesh& mesh_;
};

}  // namespace penumbra::geometry
