#include "penumbra/scene.h"

namespace penumbra {

size_t Scene::triangle_count() const {
  size_t n = 0;
  for (const SceneMesh& m : meshes) n += m.mesh.triangle_count();
  return n;
}

Bounds3 Scene::bounds() const {
  Bounds3 b;
  for (const SceneMesh& m : meshes) b.extend(m.mesh.bounds());
  return b;
}

}  // namespace penumbra
