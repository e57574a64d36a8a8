// Fuzz target: image input of `penumbra color` (PENUMBRA_FUZZ_EXTENSION ".exr" or ".png"),
// through read_exr / read_png. Any input must give an image with consistent channels, or an
// InputError.

#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_input_file.h"
#include "penumbra/color/image_io.h"
#include "penumbra/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string extension = PENUMBRA_FUZZ_EXTENSION;
  const std::string path = penumbra::fuzz::write_scratch_file(data, size, extension.c_str());
  try {
    const penumbra::Image image =
        extension == ".exr" ? penumbra::color::read_exr(path) : penumbra::color::read_png(path);
    for (const auto& c : image.channels)
      if (c.values.size() != image.pixel_count()) std::abort();
  } catch (const penumbra::InputError&) {
  }
  return 0;
}
