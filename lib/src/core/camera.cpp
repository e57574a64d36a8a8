#include "penumbra/camera.h"

namespace penumbra {

Vec3 Camera::ray_direction(float px, float py) const {
  Vec3 forward = normalize(look_at - position);
  Vec3 right = normalize(cross(forward, up));
  Vec3 true_up = cross(right, forward);
  float tan_half = std::tan(float(vertical_fov_degrees * kPi / 360.0));
  float aspect = float(width) / float(height);
  float sx = (2.0f * px / float(width) - 1.0f) * tan_half * aspect;
  float sy = (1.0f - 2.0f * py / float(height)) * tan_half;
  return normalize(forward + right * sx + true_up * sy);
}

}  // namespace penumbra
