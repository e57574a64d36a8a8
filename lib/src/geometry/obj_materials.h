#pragma once
// An OBJ's materials from its .mtl files: what a diffuse renderer uses of them (Kd, d, map_Kd),
// and a word about the rest.

#include <string>
#include <vector>

#include "penumbra/mesh.h"

namespace penumbra::geometry {

/// The materials `names` as the .mtl files `libraries` (paths from the OBJ's folder) define
/// them, in the order of `names` (a name defined twice: its first definition). A library that
/// cannot be read, a name no library defines, a Kd outside [0, 1], and what is not rendered
/// (Ks, Ns, map_Kd, d below 1, ...) go to `warnings`, one sentence each, naming the file.
std::vector<MeshMaterial> obj_materials(const std::string& obj_path,
                                        const std::vector<std::string>& libraries,
                                        const std::vector<std::string>& names,
                                        std::vector<std::string>& warnings);

}  // namespace penumbra::geometry
