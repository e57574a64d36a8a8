#pragma once
// The scene: what the loaders produce and the renderer consumes. Meshes are already placed in
// world space (their transforms applied), so later stages never see transforms.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/camera.h"
#include "penumbra/light.h"
#include "penumbra/mesh.h"

namespace penumbra {

/// A diffuse surface with an optional perfect-mirror component (RGB reflectances in [0,1]).
struct Material {
  std::string name = "default";
  Vec3 albedo{0.8f, 0.8f, 0.8f};
  Vec3 mirror{0, 0, 0};
};

/// A mesh in world space with its material (an index into Scene::materials).
struct SceneMesh {
  std::string name;  ///< the file it came from, or a generated name ("ground")
  TriangleMesh mesh;
  uint32_t material = 0;
};

/// Which estimator the renderer uses.
enum class IntegratorType { brute };

/// Integrator settings a scene file may carry; command-line options override them.
struct IntegratorSettings {
  std::optional<IntegratorType> type;
  std::optional<int> samples_per_pixel;  ///< light samples per point (brute force)
  std::optional<uint64_t> seed;
  std::optional<int> reflection_depth;
};

/// Everything the renderer needs.
struct Scene {
  Camera camera;
  std::vector<Material> materials{Material{}};
  std::vector<SceneMesh> meshes;
  std::vector<Light> lights;
  IntegratorSettings integrator;
  Vec3 background{0, 0, 0};
  std::string source;  ///< the file the scene was loaded from

  size_t triangle_count() const;
  Bounds3 bounds() const;
};

const char* integrator_name(IntegratorType type);
/// Parses "brute"; throws InputError naming the choices otherwise.
IntegratorType parse_integrator(const std::string& name);

}  // namespace penumbra
