// Fuzz target: the JSON scene loader (parse_json_scene, as `penumbra render scene.json` uses it),
// and a tiny render of what it accepts: any number a scene may hold must reach Embree as a
// finite ray (a float overflow once aborted in Embree's ray.valid() assertion). Any input must
// give an image or an InputError: no crash, no hang, no other exception, and no image with a
// NaN or an infinity (render refuses one: seeds with many lights and sky maps near the radiance
// limit reach that check).

#include <cstdint>
#include <string>

#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const bool readers = (penumbra::color::register_image_readers(), true);  // sky maps
  (void)readers;
  try {
    // Relative mesh paths resolve against the data directory, so seeds that name the bundled
    // meshes load them.
    penumbra::Scene scene =
        penumbra::parse_json_scene(text, "fuzz.json", PENUMBRA_FUZZ_DATA_DIR "/scenes");
    penumbra::RenderParams params;
    params.width = 4, params.height = 3, params.threads = 1;
    params.settings.type = "brute";
    params.settings.set("light_samples", int64_t(1));
    (void)penumbra::render(scene, params);
  } catch (const penumbra::InputError&) {
  }
  return 0;
}
