// Fuzz target: the JSON scene loader (parse_json_scene, as `penumbra render scene.json` uses it).
// Any input must give a Scene or an InputError: no crash, no hang, no other exception.

#include <cstdint>
#include <string>

#include "penumbra/error.h"
#include "penumbra/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // Relative mesh paths resolve against the data directory, so seeds that name the bundled
    // meshes load them.
    penumbra::Scene scene =
        penumbra::parse_json_scene(text, "fuzz.json", PENUMBRA_FUZZ_DATA_DIR "/scenes");
    (void)scene.triangle_count();
  } catch (const penumbra::InputError&) {
  }
  return 0;
}
