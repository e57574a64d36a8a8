#pragma once
// What a mesh file says it holds, read from its header (PLY, OFF, binary STL) or by counting its
// element lines (OBJ, ascii STL), before OpenMesh reads it. OpenMesh's readers allocate whatever a
// header declares and silently drop faces they cannot use (docs/DESIGN.md §5), so the geometry
// stage checks the declaration against the file size first and the faces read against it
// afterwards.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace penumbra::geometry {

struct DeclaredCounts {
  std::optional<uint64_t> vertices;  ///< unknown for STL (OpenMesh merges vertices)
  std::optional<uint64_t> faces;     ///< unknown for OM
  bool binary = false;
  /// The first face that indexes a missing vertex (ascii formats), e.g. "face 2 (line 5)
  /// indexes vertex 99 of 3": what to name when OpenMesh drops faces.
  std::string suspect_face;
  /// Faces that use a vertex twice (ascii formats): degenerate, and dropped by OpenMesh; the
  /// first of them named as suspect_face is.
  uint64_t degenerate_faces = 0;
  std::string first_degenerate_face;
  /// An OBJ that gives what OpenMesh's reader drops (vn, vt or s lines): obj_corners.h reads it.
  bool obj_corner_data = false;
  /// What the file holds that a mesh read from it will not ("materials (mtllib, usemtl)").
  std::vector<std::string> not_read;
};

/// The size in bytes of a PLY scalar type ("uchar", "float32", ...); 0 for an unknown name.
size_t ply_type_size(const std::string& type);

/// Reads the declaration of the mesh file `path` of format `format` ("obj", "ply", ...).
/// Throws InputError when the header is malformed or declares more than the file can hold.
DeclaredCounts read_declared_counts(const std::string& path, const std::string& format);

}  // namespace penumbra::geometry
