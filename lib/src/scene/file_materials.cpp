#include "file_materials.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "penumbra/error.h"
#include "penumbra/scene_loader.h"
#include "penumbra/text.h"

namespace penumbra::scene {
namespace {

// The triangles of `mesh` whose material is `m`, with only the vertices they use.
TriangleMesh part_of(const TriangleMesh& mesh, uint32_t m) {
  TriangleMesh part;
  std::vector<uint32_t> remap(mesh.positions.size(), ~0u);
  const auto copy = [&](uint32_t v) {
    if (remap[v] == ~0u) {
      remap[v] = uint32_t(part.positions.size());
      part.positions.push_back(mesh.positions[v]);
      if (!mesh.normals.empty()) part.normals.push_back(mesh.normals[v]);
      if (!mesh.colors.empty()) part.colors.push_back(mesh.colors[v]);
      if (!mesh.texcoords.empty()) part.texcoords.push_back(mesh.texcoords[v]);
    }
    return remap[v];
  };
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    if (mesh.triangle_materials[t] == m) {
      const auto& tri = mesh.triangles[t];
      part.triangles.push_back({copy(tri[0]), copy(tri[1]), copy(tri[2])});
    }
  return part;
}

}  // namespace

namespace {

// The texture of that file (or embedded image's name) a material of `scene` already has.
std::shared_ptr<const Texture> texture_in_use(const Scene& scene, const std::string& file) {
  for (const Material& m : scene.materials)
    if (m.albedo_map && m.albedo_map->file == file) return m.albedo_map;
  return nullptr;
}

}  // namespace

std::shared_ptr<const Texture> albedo_map(Scene& scene, const std::string& path) {
  if (auto shared = texture_in_use(scene, path)) return shared;
  auto texture = std::make_shared<const Texture>(Texture::from_image(read_scene_image(path), path));
  scene.files.push_back(path);
  return texture;
}

namespace {

// An embedded image (`bytes`, named `name`): the colour stage's readers read files, so it goes
// to a private temporary file for the read.
std::shared_ptr<const Texture> embedded_albedo_map(Scene& scene, const std::string& name,
                                                   const std::vector<uint8_t>& bytes) {
  if (auto shared = texture_in_use(scene, name)) return shared;
  static std::atomic<unsigned> counter{0};
  const std::string tmp = (std::filesystem::temp_directory_path() /
                           ("penumbra-texture-" + std::to_string(::getpid()) + "-" +
                            std::to_string(counter++) + "." + file_extension(name)))
                              .string();
  struct Removed {
    std::string path;
    ~Removed() { std::remove(path.c_str()); }
  } removed{tmp};
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) throw InputError(name, "", "cannot write a temporary copy to read it");
  }
  try {
    return std::make_shared<const Texture>(Texture::from_image(read_scene_image(tmp), name));
  } catch (const InputError& e) {
    throw InputError(name, "", e.what());
  }
}

}  // namespace

void add_file_mesh(Scene& scene, SceneMesh mesh, bool use_file_materials) {
  TriangleMesh& m = mesh.mesh;
  const bool split = use_file_materials && !m.materials.empty() &&
                     m.triangle_materials.size() == m.triangles.size();
  if (!split) {
    m.materials.clear(), m.triangle_materials.clear();
    scene.meshes.push_back(std::move(mesh));
    return;
  }
  for (uint32_t i = 0; i < m.materials.size(); ++i) {
    if (std::find(m.triangle_materials.begin(), m.triangle_materials.end(), i) ==
        m.triangle_materials.end())
      continue;
    const MeshMaterial& file = m.materials[i];
    Material material;
    material.name = file.name;
    // Kd is the albedo; a material without one keeps the mesh's own.
    material.albedo = file.has_diffuse ? file.diffuse : scene.materials[mesh.material].albedo;
    material.mirror = file.has_diffuse ? Vec3{0, 0, 0} : scene.materials[mesh.material].mirror;
    const Material& own = scene.materials[mesh.material];
    material.roughness = file.has_specular ? file.roughness : own.roughness;
    material.metallic = file.has_specular ? file.metallic : own.metallic;
    material.specular = file.has_specular ? file.specular : own.specular;
    material.emission = file.emission;
    if (!file.diffuse_map.empty() && !m.texcoords.empty()) {
      try {
        material.albedo_map = file.diffuse_map_data ? embedded_albedo_map(scene, file.diffuse_map,
                                                                          *file.diffuse_map_data)
                                                    : albedo_map(scene, file.diffuse_map);
      } catch (const InputError& e) {
        scene.warnings.push_back(std::string(e.what()) + "; material '" + file.name +
                                 "' keeps its colour without the texture");
      }
    } else if (!file.diffuse_map.empty()) {
      scene.warnings.push_back(mesh.name + ": material '" + file.name +
                               "' has a texture but the mesh has no texture coordinates");
    }
    const uint32_t index = scene.add_material(material);
    scene.meshes.push_back({mesh.name + " (" + file.name + ")", part_of(m, i), index});
  }
}

}  // namespace penumbra::scene
