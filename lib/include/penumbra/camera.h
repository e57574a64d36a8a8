#pragma once
// A pinhole camera: position, look-at point, up vector, vertical field of view, resolution.

#include "penumbra/math.h"

namespace penumbra {

/// Pinhole perspective camera. Pixel (0,0) is the top-left corner of the image.
struct Camera {
  Vec3 position{0, 0, 5};
  Vec3 look_at{0, 0, 0};
  Vec3 up{0, 1, 0};
  float vertical_fov_degrees = 40.0f;
  int width = 512;
  int height = 512;

  /// A camera that frames `bounds` from the front (+z), a little right and above, y up.
  static Camera framing(const Bounds3& bounds, int width = 640, int height = 480,
                        float vertical_fov_degrees = 35);

  /// Unit direction of the ray through image position (px, py) in pixels (pixel centres at +0.5).
  Vec3 ray_direction(float px, float py) const;
};

}  // namespace penumbra
