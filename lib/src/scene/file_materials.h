#pragma once
// A mesh file's own materials in the scene: a mesh whose faces name materials (an OBJ's
// usemtl) becomes one scene mesh per material, each with a scene material made from the
// file's (its Kd as the albedo).

#include "penumbra/scene.h"

namespace penumbra::scene {

/// Adds `mesh` to `scene`: as it is, or, when its triangles carry the file's materials and
/// `use_file_materials`, split by them (each part named "NAME (MATERIAL)"). The parts keep the
/// mesh's vertices each uses, in order. A material's texture (map_Kd, baseColorTexture) is
/// read with albedo_map(); one that cannot be read is a warning, the material keeps its colour.
void add_file_mesh(Scene& scene, SceneMesh mesh, bool use_file_materials);

/// The texture at `path` for an albedo (read_scene_image, then Texture::from_image), shared
/// with any material of `scene` that already uses that file; the file joins scene.files.
/// Throws InputError naming it.
std::shared_ptr<const Texture> albedo_map(Scene& scene, const std::string& path);

}  // namespace penumbra::scene
