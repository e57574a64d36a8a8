#include "transform.h"

#include <utility>

namespace penumbra::scene {
namespace {

Vec3 rotate(Vec3 p, Vec3 degrees) {
  const float k = float(kPi / 180.0);
  float cx = std::cos(degrees.x * k), sx = std::sin(degrees.x * k);
  float cy = std::cos(degrees.y * k), sy = std::sin(degrees.y * k);
  float cz = std::cos(degrees.z * k), sz = std::sin(degrees.z * k);
  p = {p.x, cx * p.y - sx * p.z, sx * p.y + cx * p.z};
  p = {cy * p.x + sy * p.z, p.y, -sy * p.x + cy * p.z};
  p = {cz * p.x - sz * p.y, sz * p.x + cz * p.y, p.z};
  return p;
}

}  // namespace

void apply_transform(const Transform& t, TriangleMesh& mesh) {
  for (Vec3& p : mesh.positions) p = rotate(p * t.scale, t.rotate_degrees) + t.translate;
  Vec3 inv_scale{1 / t.scale.x, 1 / t.scale.y, 1 / t.scale.z};
  for (Vec3& n : mesh.normals) n = normalize(rotate(n * inv_scale, t.rotate_degrees));
  if (t.scale.x * t.scale.y * t.scale.z < 0)
    for (auto& tri : mesh.triangles) std::swap(tri[1], tri[2]);
}

}  // namespace penumbra::scene
