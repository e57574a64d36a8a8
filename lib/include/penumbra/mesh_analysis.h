#pragma once
// What `penumbra info` reports about a mesh: its size, extent and the defects that matter to a
// renderer or a converter (open boundaries, non-manifold edges and vertices, degenerate faces).

#include <cstddef>

#include "penumbra/mesh.h"

namespace penumbra {

/// Topology and geometry facts of a polygon mesh.
struct MeshAnalysis {
  size_t vertices = 0;
  size_t faces = 0;
  size_t triangles = 0;      ///< after fan triangulation
  size_t max_face_size = 0;  ///< 3 for a triangle mesh
  Bounds3 bounds;
  bool has_normals = false;
  size_t edges = 0;                  ///< distinct undirected edges
  size_t boundary_edges = 0;         ///< edges used by one face
  size_t non_manifold_edges = 0;     ///< edges used by more than two faces
  size_t non_manifold_vertices = 0;  ///< vertices whose faces form more than one fan, or none
  size_t unused_vertices = 0;        ///< vertices no face uses
  size_t degenerate_faces = 0;       ///< a repeated vertex or zero area
  double surface_area = 0;
};

/// Analyses `mesh`: O(faces log faces).
MeshAnalysis analyze_mesh(const PolygonMesh& mesh);

}  // namespace penumbra
