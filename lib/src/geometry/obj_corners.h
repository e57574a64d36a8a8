#pragma once
// What an OBJ file says per face corner and per face that OpenMesh's OBJ reader does not pass
// on: its importer interface has one normal and one texture coordinate per vertex, so a cube's
// `f 1//1 2//1 ...` corners collapse into whichever face named a vertex last, and `s` lines are
// skipped. This reads them in a second pass, face by face in OpenMesh's order, and lays them
// onto the mesh OpenMesh read when both agree on every face.

#include <string>
#include <vector>

#include "penumbra/mesh.h"

namespace penumbra::geometry {

/// An OBJ file's corners, one entry per corner of every face OpenMesh keeps (a face with at
/// least 3 distinct vertices; a vertex named twice keeps its first corner, as OpenMesh does).
struct ObjCorners {
  std::vector<uint32_t> face_offsets{0};
  std::vector<uint32_t> vertices;   ///< 0-based vertex of each corner
  std::vector<Vec3> normals;        ///< the vn it names, or zero for none
  std::vector<TexCoord> texcoords;  ///< the vt it names (valid where has_texcoord)
  std::vector<uint8_t> has_texcoord;
  std::vector<uint32_t> smoothing_groups;  ///< per face: the `s` in force (0: off)
  /// Per face: the `usemtl` in force, an index into material_names (in order of first use);
  /// faces before any usemtl have none (~0u).
  std::vector<uint32_t> face_materials;
  std::vector<std::string> material_names;
  std::vector<std::string> material_libraries;  ///< `mtllib` files, as the OBJ names them
  bool any_normals = false, any_texcoords = false, any_smoothing = false;
};

/// Reads `path`'s corners. Never throws for content (read_mesh has checked it already). The
/// counts OpenMesh read (corners, faces, vertices) size the arrays once.
ObjCorners read_obj_corners(const std::string& path, size_t corners = 0, size_t faces = 0,
                            size_t vertices = 0);

/// Lays `corners` onto `mesh` (read from the same file by OpenMesh): corner normals, corner
/// texture coordinates where every corner has one, smoothing groups where the file has them,
/// the faces' materials (their definitions from the .mtl files, read here: `obj_path` locates
/// them; what cannot be used goes to `warnings`). Returns false, touching nothing, when the
/// faces differ (then OpenMesh's per-vertex data stay).
bool apply_obj_corners(const ObjCorners& corners, const std::string& obj_path, PolygonMesh& mesh,
                       std::vector<std::string>& warnings);

}  // namespace penumbra::geometry
