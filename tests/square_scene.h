#pragma once
// A scene of one unit square at y = 1 over x, z in [0, 1]: rays from y = 0 to y = 2 are blocked
// exactly where they cross it. For the backend's and the ray batch's tests.

#include "penumbra/scene.h"

namespace penumbra::test {

inline Scene square_scene() {
  Scene s;
  TriangleMesh q;
  q.positions = {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}};
  q.triangles = {{0, 2, 1}, {0, 3, 2}};
  q.normals = compute_vertex_normals(q);
  s.meshes.push_back({"square", q, 0});
  return s;
}

}  // namespace penumbra::test
