#pragma once
// A pinhole camera: position, look-at point, up vector, vertical field of view, resolution.

#include <vector>

#include "penumbra/math.h"

namespace penumbra {

/// How a camera frames a scene's bounds: from where, how wide, how close.
struct CameraFraming {
  /// Degrees around the up axis from the front (+z when y is up; -y when z is up, Blender's
  /// front view), positive towards the viewer's right (+x). The default, -30 above 20, is a
  /// three-quarter view from the front-left and above: both the front and a side show and the
  /// ground recedes; the bare-mesh rig's light, above, right and front, casts the shadow to
  /// the back-left, beside the mesh rather than behind it.
  float azimuth_degrees = -30;
  float elevation_degrees = 20;  ///< above the horizon, in (-90, 90)
  float vertical_fov_degrees = 35;
  /// The bounds' sphere, its radius times this, just fits the narrower side of the image.
  float margin = 1.0f;
  float distance = 0;  ///< from the bounds' centre; 0: as `margin` makes it
  Vec3 up{0, 1, 0};
};

/// Pinhole perspective camera. Pixel (0,0) is the top-left corner of the image.
struct Camera {
  Vec3 position{0, 0, 5};
  Vec3 look_at{0, 0, 0};
  Vec3 up{0, 1, 0};
  float vertical_fov_degrees = 40.0f;
  int width = 512;
  int height = 512;

  /// A camera that looks at the centre of `bounds` as `how` says.
  static Camera framing(const Bounds3& bounds, int width = 640, int height = 480,
                        const CameraFraming& how = {});

  /// Unit direction of the ray through image position (px, py) in pixels (pixel centres at +0.5).
  Vec3 ray_direction(float px, float py) const;
};

/// A camera path through keyframes: between two keys, position, look-at point, up and field
/// of view are interpolated linearly (up renormalised); before the first key and after the
/// last the camera holds. Empty: the camera as it is.
struct Keyframes {
  struct Key {
    int frame = 0;
    Vec3 position, look_at, up{0, 1, 0};
    float vertical_fov_degrees = 40;
  };
  std::vector<Key> keys;  ///< by frame, increasing
  /// `camera` (its resolution) at `frame`.
  Camera at(const Camera& camera, int frame) const;
};

/// A camera that turns around an axis over a sequence of frames: frame f is the camera turned by
/// 360 f / frames degrees about `axis` through `center` (right-handed: counter-clockwise seen
/// from the axis' tip).
struct Turntable {
  int frames = 0;  ///< a full turn's frames; 0: no turntable, every frame the same camera
  Vec3 axis{0, 1, 0};
  Vec3 center;
  /// `camera` at `frame` (any integer: the turn repeats).
  Camera at(const Camera& camera, int frame) const;
};

}  // namespace penumbra
