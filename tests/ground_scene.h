#pragma once
// The test scenes with exact answers: a grey ground plane seen straight down from y = 0.5
// (image x is world x, image y is world z), lit by one light, with optional occluders.

#include <vector>

#include "penumbra/scene.h"

namespace penumbra::test {

constexpr float kGroundAlbedo = 0.5f;

inline Scene ground_scene(const Light& light, std::vector<TriangleMesh> occluders, float fov,
                          int width, int height) {
  Scene s;
  s.materials = {Material{"grey", {kGroundAlbedo, kGroundAlbedo, kGroundAlbedo}, {0, 0, 0}, {}}};
  s.meshes.push_back({"ground", make_quad_mesh({-10, 0, -10}, {0, 0, 20}, {20, 0, 0}), 0});
  for (TriangleMesh& m : occluders) s.meshes.push_back({"occluder", std::move(m), 0});
  s.lights.push_back(light);
  s.camera.position = {0, 0.5f, 0};
  s.camera.look_at = {0, 0, 0};
  s.camera.up = {0, 0, -1};
  s.camera.vertical_fov_degrees = fov;
  s.camera.width = width;
  s.camera.height = height;
  return s;
}

/// The ground point a pixel centre sees.
inline Vec3 ground_point(const Camera& cam, int x, int y) {
  Vec3 d = cam.ray_direction(x + 0.5f, y + 0.5f);
  return cam.position + d * (-cam.position.y / d.y);
}

/// The half-plane x < 0 at height 1.
inline TriangleMesh half_plane_occluder() {
  return make_quad_mesh({-10, 1, -10}, {0, 0, 20}, {10, 0, 0});
}

}  // namespace penumbra::test
