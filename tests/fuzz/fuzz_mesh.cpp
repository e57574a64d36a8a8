// Fuzz target: one mesh reader (PENUMBRA_FUZZ_EXTENSION: ".obj", ".ply", ".off", ".stl", ".om",
// ".gltf" or ".glb"), through read_mesh as `penumbra render/info/convert` use it. Any input
// must give a mesh whose indices are in range, or an InputError.

#include <cstdint>
#include <cstdlib>

#include "fuzz_input_file.h"
#include "penumbra/error.h"
#include "penumbra/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = penumbra::fuzz::write_scratch_file(data, size, PENUMBRA_FUZZ_EXTENSION);
  try {
    const penumbra::TriangleMesh mesh = penumbra::read_mesh(path);
    for (const auto& t : mesh.triangles)
      for (uint32_t v : t)
        if (v >= mesh.positions.size()) std::abort();  // the reader must never allow this
    if (mesh.normals.size() != mesh.positions.size()) std::abort();
  } catch (const penumbra::InputError&) {
  }
  return 0;
}
