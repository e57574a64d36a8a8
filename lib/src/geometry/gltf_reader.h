#pragma once
// glTF 2.0 input (.gltf with its buffers, or .glb) through tinygltf: the default scene's meshes
// with their node transforms applied, as one polygon mesh with the primitives' materials.
// Files are opened only as regular inputs within the memory the machine has (a buffer's URI
// cannot name a device or a FIFO); accessors are bounds-checked here, not trusted.

#include <optional>
#include <string>
#include <vector>

#include "penumbra/camera.h"
#include "penumbra/mesh.h"

namespace penumbra::geometry {

/// A glTF camera node, placed in the world.
struct GltfCamera {
  Vec3 position, look_at, up;
  float vertical_fov_degrees = 40;
  float aspect_ratio = 0;  ///< width / height, 0 when the file gives none
};

/// What read_gltf reads.
struct GltfContents {
  /// Triangles of every TRIANGLES / TRIANGLE_STRIP / TRIANGLE_FAN primitive in world space;
  /// normals one per vertex (glTF's vertices are already per corner) when every primitive has
  /// them; texture coordinates and colours (sRGB-encoded, as the other formats hold them)
  /// likewise; each face's material.
  PolygonMesh mesh;
  std::optional<GltfCamera> camera;   ///< the first camera node of the scene, if any
  std::vector<std::string> warnings;  ///< what is not used (lights, points, lines, ...)
  std::vector<std::string> files;     ///< the buffers and images it refers to
};

/// Reads `path` (.gltf or .glb). Throws InputError naming the file and the element.
GltfContents read_gltf(const std::string& path);

}  // namespace penumbra::geometry
