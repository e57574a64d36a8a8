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

namespace {

bool in_unit(Vec3 c) {
  return is_finite(c) && c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x <= 1 && c.y <= 1 && c.z <= 1;
}

void check_emission(const Material& material) {
  const Vec3 e = material.emission;
  if (!is_finite(e) || e.x < 0 || e.y < 0 || e.z < 0 || max_component(e) > 1e30f)
    throw InputError("material '" + material.name + "': emission must be finite and in [0, 1e30]");
}

void check_material(const Material& material) {
  if (!in_unit(material.albedo) || !in_unit(material.mirror) ||
      max_component(material.albedo + material.mirror) > 1)
    throw InputError("material '" + material.name +
                     "': albedo and mirror must be in [0, 1] and sum to at most 1");
  for (auto [name, value] : {std::pair{"roughness", material.roughness},
                             {"metallic", material.metallic},
                             {"specular", material.specular}})
    if (!(value >= 0 && value <= 1))
      throw InputError("material '" + material.name + "': " + name + " must be in [0, 1]");
  check_emission(material);
}

void check_light(const Light& light) {
  if (std::string defect = light_defect(light); !defect.empty())
    throw InputError(std::string(light_type_name(light)) + " light: " + defect);
}

void check_scene_mesh(const TriangleMesh& mesh, uint32_t material, size_t materials,
                      const std::string& name) {
  if (material >= materials)
    throw InputError(name, "", "material index " + std::to_string(material) + " out of range");
  if (mesh.triangles.empty()) throw InputError(name, "", "mesh has no triangles");
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    if (!is_valid_point(mesh.positions[i]))
      throw InputError(name, "vertex " + std::to_string(i),
                       "position not finite or beyond +-1e17 (the range a scene may use)");
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t])
      if (v >= mesh.positions.size())
        throw InputError(name, "triangle " + std::to_string(t),
                         "index " + std::to_string(v) + " out of range");
  const auto one_to_one = [&](size_t count, const char* what) {
    if (count != 0 && count != mesh.positions.size())
      throw InputError(name, "",
                       std::string(what) + " do not match the vertices one to one (" +
                           std::to_string(count) + " for " + std::to_string(mesh.positions.size()) +
                           " vertices)");
  };
  one_to_one(mesh.colors.size(), "vertex colours");
  one_to_one(mesh.texcoords.size(), "texture coordinates");
  for (size_t i = 0; i < mesh.colors.size(); ++i)
    if (!in_unit(mesh.colors[i]))
      throw InputError(name, "vertex " + std::to_string(i), "colour outside [0, 1]");
  if (!mesh.triangle_materials.empty()) {
    if (mesh.triangle_materials.size() != mesh.triangles.size())
      throw InputError(name, "", "the triangles' materials do not match the triangles one to one");
    for (size_t t = 0; t < mesh.triangle_materials.size(); ++t)
      if (mesh.triangle_materials[t] >= mesh.materials.size())
        throw InputError(
            name, "triangle " + std::to_string(t),
            "material " + std::to_string(mesh.triangle_materials[t]) + " out of range");
  }
}

}  // namespace

uint32_t Scene::add_material(const Material& material) {
  check_material(material);
  materials.push_back(material);
  return uint32_t(materials.size() - 1);
}

SceneMesh& Scene::add_mesh(TriangleMesh mesh, uint32_t material, const std::string& name) {
  check_scene_mesh(mesh, material, materials.size(), name);
  if (mesh.normals.size() != mesh.positions.size()) mesh.normals = compute_vertex_normals(mesh);
  meshes.push_back({name, std::move(mesh), material});
  return meshes.back();
}

void Scene::add_light(const Light& light) {
  check_light(light);
  lights.push_back(light);
}

size_t Scene::add_emissive_lights() {
  size_t added = 0;
  for (const SceneMesh& m : meshes) {
    if (m.material >= materials.size() || !materials[m.material].emits()) continue;
    const Vec3 radiance = materials[m.material].emission;
    for (const auto& t : m.mesh.triangles) {
      PolygonLight light{{m.mesh.positions[t[0]], m.mesh.positions[t[1]], m.mesh.positions[t[2]]},
                         radiance};
      if (!light_defect(light).empty()) continue;  // a sliver: it would give nothing
      lights.push_back(std::move(light));
      ++added;
    }
  }
  return added;
}

void Scene::check() const {
  if (materials.empty()) throw InputError("the scene has no material");
  for (const Material& m : materials) check_material(m);
  for (const SceneMesh& m : meshes) {
    check_scene_mesh(m.mesh, m.material, materials.size(), m.name);
    if (m.mesh.normals.size() != m.mesh.positions.size())
      throw InputError(m.name, "",
                       "normals do not match the vertices one to one (" +
                           std::to_string(m.mesh.normals.size()) + " for " +
                           std::to_string(m.mesh.positions.size()) +
                           " vertices; empty them to have them computed)");
  }
  for (const Light& l : lights) check_light(l);
}

}  // namespace penumbra
