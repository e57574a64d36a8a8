#pragma once
// The classes that hold a mesh's arrays in Python: a Mesh itself, or a scene's mesh (SceneMesh,
// whose `mesh` it is). def_mesh_arrays gives both the same array properties.

#include "bindings.h"
#include "penumbra/scene.h"

namespace penumbra::python {

template <class Owner>
struct MeshAccess;
template <>
struct MeshAccess<TriangleMesh> {
  static TriangleMesh& mesh(py::handle self) { return self.cast<TriangleMesh&>(); }
};
template <>
struct MeshAccess<SceneMesh> {
  static TriangleMesh& mesh(py::handle self) { return self.cast<SceneMesh&>().mesh; }
};

/// positions, normals, colors, texcoords, indices (views), vertex_count, triangle_count,
/// bounds, compute_normals().
template <class Owner>
void def_mesh_arrays(py::class_<Owner>& c);

/// Every array of `mesh` given up (retire(), array_views.h): it is about to be replaced.
void retire_arrays(TriangleMesh& mesh);

}  // namespace penumbra::python
