#pragma once
// A colour texture a material multiplies its albedo by (an OBJ's map_Kd, a glTF's
// baseColorTexture, a scene file's albedo_map): linear RGB texels, looked up bilinearly with
// repeat wrapping. Texture coordinates follow OBJ's convention: (0, 0) is the image's
// bottom-left corner, v grows upwards.

#include <string>
#include <vector>

#include "penumbra/image.h"
#include "penumbra/math.h"
#include "penumbra/mesh.h"

namespace penumbra {

struct Texture {
  std::string file;  ///< where it was read from, for messages
  int width = 0, height = 0;
  std::vector<Vec3> texels;  ///< rows from the top, as images store them

  /// The image's R, G, B (linear, as read_scene_image gives them), each texel clamped to
  /// [0, 1] (an albedo). Throws InputError naming `file` without R, G, B or pixels.
  static Texture from_image(const Image& image, const std::string& file);

  /// The bilinear blend of the four texels around `t`, the texture repeating in u and v.
  Vec3 lookup(TexCoord t) const;
};

}  // namespace penumbra
