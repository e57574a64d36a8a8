#include "penumbra/camera.h"

#include <algorithm>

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

Camera Camera::framing(const Bounds3& bounds, int width, int height, const CameraFraming& how) {
  const Vec3 up = normalize(how.up);
  // The front: +z made perpendicular to up, or -y where up is (nearly) z.
  Vec3 front = Vec3{0, 0, 1} - up * up.z;
  if (length(front) < 0.3f) front = Vec3{0, -1, 0} - up * -up.y;
  front = normalize(front);
  const Vec3 right = cross(up, front);
  const float az = float(kPi / 180) * how.azimuth_degrees;
  const float el = float(kPi / 180) * how.elevation_degrees;
  const Vec3 towards_camera = front * (std::cos(el) * std::cos(az)) +
                              right * (std::cos(el) * std::sin(az)) + up * std::sin(el);

  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.vertical_fov_degrees = how.vertical_fov_degrees;
  cam.up = up;
  cam.look_at = bounds.center();
  // The narrower of the two fields of view holds the bounding sphere.
  const float half_v = float(kPi / 360) * how.vertical_fov_degrees;
  const float half_h = std::atan(std::tan(half_v) * float(width) / float(height));
  const float distance = how.distance > 0
                             ? how.distance
                             : bounds.radius() * how.margin / std::sin(std::min(half_v, half_h));
  cam.position = cam.look_at + towards_camera * distance;
  return cam;
}

Camera Keyframes::at(const Camera& camera, int frame) const {
  if (keys.empty()) return camera;
  size_t next = 0;
  while (next < keys.size() && keys[next].frame <= frame) ++next;
  const Key& a = keys[next == 0 ? 0 : next - 1];
  const Key& b = keys[next == keys.size() ? keys.size() - 1 : next];
  const float t = b.frame == a.frame
                      ? 0.0f
                      : std::clamp(float(frame - a.frame) / float(b.frame - a.frame), 0.0f, 1.0f);
  auto mix = [t](Vec3 x, Vec3 y) { return x * (1 - t) + y * t; };
  Camera out = camera;
  out.position = mix(a.position, b.position);
  out.look_at = mix(a.look_at, b.look_at);
  const Vec3 up = mix(a.up, b.up);
  out.up = length(up) > 0 ? normalize(up) : a.up;
  out.vertical_fov_degrees = a.vertical_fov_degrees * (1 - t) + b.vertical_fov_degrees * t;
  return out;
}

Camera Turntable::at(const Camera& camera, int frame) const {
  if (frames <= 0) return camera;
  const double angle = 2 * kPi * double(frame % frames) / double(frames);
  const Vec3 k = normalize(axis);
  const float c = float(std::cos(angle)), s = float(std::sin(angle));
  // Rodrigues' rotation about k.
  auto turn = [&](Vec3 v) { return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c)); };
  Camera out = camera;
  out.position = center + turn(camera.position - center);
  out.look_at = center + turn(camera.look_at - center);
  out.up = turn(camera.up);
  return out;
}

}  // namespace penumbra
