#pragma once
// The registry of mesh readers programs add (mesh_io.h: register_mesh_reader).

#include <string>

#include "penumbra/mesh_io.h"

namespace penumbra::geometry {

/// The reader registered for `extension` (lower case, no dot), or an empty function.
MeshReader registered_mesh_reader(const std::string& extension);

/// Every position finite and within +-1e17; throws InputError naming `path` and the vertex.
void check_vertices(const std::vector<Vec3>& positions, const std::string& path);
/// Face `f` (0-based) has at least 3 vertices, each below `vertex_count`; throws InputError.
void check_face(size_t f, const uint32_t* indices, size_t count, size_t vertex_count,
                const std::string& path);

/// What the built-in readers check, for meshes from any reader: vertices and faces present,
/// finite positions, indices in range, faces of at least 3 vertices, normals one per vertex.
/// Throws InputError naming `path` and the element.
void check_polygon_mesh(const PolygonMesh& mesh, const std::string& path);

}  // namespace penumbra::geometry
