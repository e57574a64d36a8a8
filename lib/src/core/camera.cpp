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

Camera Camera::framing(const Bounds3& bounds, int width, int height, float vertical_fov_degrees) {
  const Vec3 c = bounds.center();
  const float r = bounds.radius();
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.vertical_fov_degrees = vertical_fov_degrees;
  cam.look_at = {c.x, c.y - 0.15f * r, c.z};
  const float distance = r / std::sin(float(kPi / 180.0) * vertical_fov_degrees / 2) * 1.35f;
  cam.position = c + normalize(Vec3{0.35f, 0.45f, 1.0f}) * distance;
  cam.up = {0, 1, 0};
  return cam;
}

}  // namespace penumbra
