#pragma once
// The scene: what the loaders produce and the renderer consumes. Meshes are already placed in
// world space (their transforms applied), so later stages never see transforms.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/camera.h"
#include "penumbra/image.h"
#include "penumbra/integrator_settings.h"
#include "penumbra/light.h"
#include "penumbra/load_times.h"
#include "penumbra/mesh.h"
#include "penumbra/texture.h"

namespace penumbra {

/// A surface: a diffuse base, an optional GGX specular lobe (glTF's metallic-roughness model)
/// and an optional perfect mirror (RGB reflectances in [0, 1]; docs/SCENE_FORMAT.md,
/// "Materials").
///  - diffuse: albedo * (1 - metallic), Lambert's;
///  - specular: GGX of perceptual roughness `roughness` (alpha = roughness^2; below 0.05 it is
///    rendered as 0.05: a sharper reflection is the mirror's), Fresnel by Schlick from F0 =
///    specular (dielectrics: 0.04 is glass-like, index 1.5) mixed towards the albedo by
///    metallic; energy-compensated (multiple scattering, shading/glossy_lobe.h);
///  - the mirror: a perfect specular reflection traced to reflection_depth.
/// With specular and metallic both 0 (the defaults) the surface is Lambertian.
struct Material {
  std::string name = "default";
  Vec3 albedo{0.8f, 0.8f, 0.8f};
  Vec3 mirror{0, 0, 0};
  bool glossy() const { return metallic > 0 || specular > 0; }
  /// The lobe's F0 per channel, and the diffuse reflectance, for a base colour `base` (the
  /// albedo times its texture and vertex colour).
  Vec3 f0(Vec3 base) const {
    return Vec3{specular, specular, specular} * (1 - metallic) + base * metallic;
  }
  Vec3 diffuse(Vec3 base) const { return base * (1 - metallic); }
  /// A texture the albedo is multiplied by, over the mesh's texture coordinates (none: the
  /// albedo alone); shared by the materials that name one file.
  std::shared_ptr<const Texture> albedo_map;
  float roughness = 0.5f;
  float metallic = 0;
  float specular = 0;
  /// Radiance the surface emits from the side its triangles wind counter-clockwise around
  /// (W/(m^2 sr), RGB, >= 0; zero: none). Each of its meshes' triangles becomes a triangle light
  /// (Scene::add_emissive_lights), and camera and mirror rays see it.
  Vec3 emission{0, 0, 0};
  bool emits() const { return max_component(emission) > 0; }
};

/// A mesh in world space with its material (an index into Scene::materials).
struct SceneMesh {
  std::string name;  ///< the file it came from, or a generated name ("ground")
  TriangleMesh mesh;
  uint32_t material = 0;
};

/// Everything the renderer needs.
struct Scene {
  Camera camera;
  /// How the camera moves over a sequence of frames (render --frames): keyframes or a
  /// turntable (a scene has at most one); none by default.
  Keyframes keyframes;
  Turntable turntable;
  bool has_camera_path() const { return !keyframes.keys.empty() || turntable.frames > 0; }
  /// The camera at `frame` of its path (the camera itself when there is none).
  Camera camera_at(int frame) const { return turntable.at(keyframes.at(camera, frame), frame); }
  std::vector<Material> materials{Material{}};
  std::vector<SceneMesh> meshes;
  std::vector<Light> lights;
  IntegratorSettings integrator;
  Vec3 background{0, 0, 0};  ///< what camera and mirror rays that leave the scene see
  /// The sky's radiance lighting the scene from every direction nothing blocks (zero: no sky):
  /// uniform, or `sky_map` times it.
  Vec3 sky{0, 0, 0};
  /// A latitude-longitude map of the sky's radiance (R, G, B; empty: uniform). Its top row
  /// looks up (+y), its centre column along -z, its columns increasing towards +x.
  Image sky_map;
  /// Rays that leave the scene see the sky (its map), not `background`: loaders set it when a
  /// sky is given without a background.
  bool background_is_sky = false;
  bool has_sky() const { return max_component(sky) > 0; }
  std::string source;                 ///< the file the scene was loaded from
  std::vector<std::string> files;     ///< every file it was read from: the scene file, its meshes
  std::vector<std::string> warnings;  ///< what loading left out (degenerate faces), to be said
  LoadTimes load_times;               ///< where loading it took its time (loaders fill it in)
  /// The display exposure in stops the scene asks for (the PNG's; the EXR stays as rendered):
  /// the bare-mesh rig's keeps its brightest surfaces from clipping.
  double exposure = 0;

  size_t triangle_count() const;
  Bounds3 bounds() const;

  /// Adds a material; returns its index for add_mesh. Throws InputError for reflectances
  /// outside [0, 1].
  uint32_t add_material(const Material& material);
  /// Adds a mesh, already in world space, with material index `material`. Computes smooth
  /// normals when it has none. Throws InputError (naming `name`) for an index out of range, a
  /// non-finite position or an unknown material.
  SceneMesh& add_mesh(TriangleMesh mesh, uint32_t material = 0, const std::string& name = "mesh");
  /// Adds a light. Throws InputError for a degenerate or non-emitting light.
  void add_light(const Light& light);
  /// Adds a triangle light for each triangle of each mesh whose material emits (zero-area
  /// triangles aside), with the material's emission as its radiance; returns how many. The
  /// loaders call it once their meshes are in; a scene built in code calls it after its meshes.
  size_t add_emissive_lights();
  /// Checks a scene edited in place (its fields set directly, as the Python module does) as
  /// add_material, add_mesh and add_light check what they add, and that every mesh has one
  /// normal per vertex. Throws InputError naming the mesh, material or light.
  void check() const;
};

}  // namespace penumbra
