#include "penumbra/scene.h"

#include "penumbra/error.h"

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

const char* integrator_name(IntegratorType type) {
  switch (type) {
    case IntegratorType::brute:
      return "brute";
  }
  return "unknown";
}

IntegratorType parse_integrator(const std::string& name) {
  if (name == "brute") return IntegratorType::brute;
  throw InputError("unknown integrator '" + name + "' (choices: brute)");
}

}  // namespace penumbra
