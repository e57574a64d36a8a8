#pragma once
// The geometry stage's output: an indexed triangle mesh with one normal per vertex.
// Mesh files are read into this by mesh_io.h; the scene places copies of it in the world.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "penumbra/math.h"

namespace penumbra {

/// A texture coordinate.
struct TexCoord {
  float u = 0, v = 0;
};

/// A material a mesh file names (an OBJ's `usemtl`, defined in its .mtl): what the renderer
/// uses of it.
struct MeshMaterial {
  std::string name;
  Vec3 diffuse{0.8f, 0.8f, 0.8f};  ///< Kd, linear reflectance
  bool has_diffuse = false;        ///< the file gave Kd
  float opacity = 1;               ///< d (1 - Tr)
  std::string diffuse_map;         ///< map_Kd or baseColorTexture: the image file's path
  /// An image embedded in the file (a .glb's PNG): its encoded bytes, `diffuse_map` naming it.
  std::shared_ptr<const std::vector<uint8_t>> diffuse_map_data;
  /// The specular lobe as the file has it (penumbra::Material's fields), when it has one: glTF's
  /// metallicFactor and roughnessFactor with F0 0.04; MTL's Ks, Ns, Pr and Pm
  /// (docs/SCENE_FORMAT.md, "Materials from mesh files").
  bool has_specular = false;
  float roughness = 0.5f, metallic = 0, specular = 0;
  /// Emitted radiance: MTL's Ke, glTF's emissiveFactor (zero: none).
  Vec3 emission{0, 0, 0};

  /// A material of that name with nothing from a file: the default grey, opaque.
  static MeshMaterial named(std::string name) {
    MeshMaterial m;
    m.name = std::move(name);
    return m;
  }
};

/// An indexed triangle mesh. `normals` is empty or has one unit normal per position; `colors`
/// is empty or has one linear RGB tint in [0, 1] per position, which multiplies the material's
/// albedo (a file's vertex colours, decoded from sRGB).
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<Vec3> colors;
  std::vector<TexCoord> texcoords;  ///< empty or one per position
  std::vector<std::array<uint32_t, 3>> triangles;
  /// The materials the file names, and each triangle's (an index into them): both empty, or
  /// one index per triangle.
  std::vector<MeshMaterial> materials;
  std::vector<uint32_t> triangle_materials;

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }
  Bounds3 bounds() const;
};

/// A polygon mesh as a file holds it (for conversion): faces of any size, in the file's order
/// and winding. Face f has indices face_indices[face_offsets[f] .. face_offsets[f+1]).
struct PolygonMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;        ///< empty or one per position
  std::vector<TexCoord> texcoords;  ///< empty or one per position
  std::vector<Vec3> colors;         ///< vertex colours in [0, 1]: empty or one per position
  /// What a file gives per face corner (OBJ's `v/vt/vn` indices): empty, or one per entry of
  /// face_indices. A corner's normal of zero length has none. smoothing.h's resolve_normals
  /// turns them into per-vertex data.
  std::vector<Vec3> corner_normals;
  std::vector<TexCoord> corner_texcoords;
  /// OBJ's smoothing group of each face (0: flat): empty or one per face.
  std::vector<uint32_t> smoothing_groups;
  /// The materials the file names and each face's (as TriangleMesh's, per face).
  std::vector<MeshMaterial> materials;
  std::vector<uint32_t> face_materials;
  std::vector<uint32_t> face_offsets{0};
  std::vector<uint32_t> face_indices;

  size_t vertex_count() const { return positions.size(); }
  size_t face_count() const { return face_offsets.size() - 1; }
  size_t face_size(size_t f) const { return face_offsets[f + 1] - face_offsets[f]; }
  const uint32_t* face(size_t f) const { return face_indices.data() + face_offsets[f]; }
  /// Appends a face (indices into positions).
  void add_face(const uint32_t* indices, size_t count);
  bool is_triangles() const;
  Bounds3 bounds() const;
};

/// Fan-triangulates every face, keeping its winding; normals are kept.
TriangleMesh triangulate(const PolygonMesh& mesh);
/// The same, moving the positions and normals out of `mesh` instead of copying them.
TriangleMesh triangulate(PolygonMesh&& mesh);
/// Fan-triangulates every face, keeping the polygon mesh's vertices and all their data
/// (normals, texture coordinates, colours).
PolygonMesh triangulated(const PolygonMesh& mesh);
/// The triangles as faces of a polygon mesh.
PolygonMesh to_polygon_mesh(const TriangleMesh& mesh);

/// A triangle mesh from flat arrays: `vertex_count` xyz triples, `triangle_count` index
/// triples, optionally `normals` (xyz per vertex; else they are computed). Throws InputError for
/// an index out of range or a non-finite value.
TriangleMesh make_triangle_mesh(const float* positions, size_t vertex_count,
                                const uint32_t* indices, size_t triangle_count,
                                const float* normals = nullptr);

/// A parallelogram corner + [0,1]*edge_u + [0,1]*edge_v as two triangles, facing
/// cross(edge_u, edge_v), with texture coordinates (u, v) along the two edges.
TriangleMesh make_quad_mesh(Vec3 corner, Vec3 edge_u, Vec3 edge_v);

/// Area-weighted smooth vertex normals (degenerate triangles contribute nothing).
std::vector<Vec3> compute_vertex_normals(const TriangleMesh& mesh);
/// The same into `out`, reusing its memory (which may be mesh.normals).
void compute_vertex_normals(const TriangleMesh& mesh, std::vector<Vec3>& out);

}  // namespace penumbra
