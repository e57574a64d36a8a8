// The images scenes refer to (sky maps, textures), read into scene-linear RGB for the library
// (penumbra::register_image_reader).

#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/scene_loader.h"

namespace penumbra::color {

void register_image_readers() {
  register_image_reader("exr", [](const std::string& path) { return read_exr(path); });
  register_image_reader("png", [](const std::string& path) {
    Image image = read_png(path);
    // The file's colour space by the config's rules (sRGB texture for a PNG without one), to
    // the scene-linear space the renderer works in.
    OutputTransformParams params;
    params.input_space = color_space_for_file("", path);
    params.output_space = "scene_linear";
    OutputTransform(params).apply(image);
    return image;
  });
}

}  // namespace penumbra::color
