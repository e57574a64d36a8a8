#pragma once
// A mesh file's own materials in the scene: a mesh whose faces name materials (an OBJ's
// usemtl) becomes one scene mesh per material, each with a scene material made from the
// file's (its Kd as the albedo).

#include "penumbra/scene.h"

namespace penumbra::scene {

/// Adds `mesh` to `scene`: as it is, or, when its triangles carry the file's materials and
/// `use_file_materials`, split by them (each part named "NAME (MATERIAL)"). The parts keep the
/// mesh's vertices each uses, in order.
void add_file_mesh(Scene& scene, SceneMesh mesh, bool use_file_materials);

}  // namespace penumbra::scene
