#pragma once
// Affine placement of a mesh in the world: scale, then rotate (Euler angles about x, then y,
// then z, in degrees), then translate.

#include "penumbra/mesh.h"

namespace penumbra::scene {

struct Transform {
  Vec3 scale{1, 1, 1};
  Vec3 rotate_degrees{0, 0, 0};
  Vec3 translate{0, 0, 0};
};

/// Applies `t` to the positions and normals of `mesh` in place. Normals use the inverse
/// transpose, so non-uniform scales keep them perpendicular to the surface. A negative
/// determinant (a mirroring scale) flips the triangle winding so faces keep their side.
void apply_transform(const Transform& t, TriangleMesh& mesh);

}  // namespace penumbra::scene
