#pragma once
// The scene-loader registry. A loader turns a file into a Scene; it is chosen by the file's
// extension. Penumbra registers JSON scenes (".json") and every mesh format (a bare mesh becomes
// a scene with an auto-framed camera, a ground plane and a default light). Programs may register
// their own loaders; every Penumbra entry point then uses them.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/image.h"
#include "penumbra/scene.h"
#include "penumbra/smoothing.h"

namespace penumbra {

/// The default light a bare-mesh scene gets.
enum class DefaultLight { rect, linear };
/// Where a bare-mesh scene's light stands: turned with the camera's azimuth (so an orbit to
/// any side keeps the key light above and to the camera's right), or fixed to the mesh.
enum class LightFrom { camera, fixed };

/// Options for loading a scene.
/// Which way is up in a mesh file: the bare-mesh rig turns that axis to +y (the ground goes
/// under the mesh along it). `z` follows Blender's convention, z up and -y towards the viewer
/// of a front view: the mesh is seen as if turned by (x, y, z) -> (x, z, -y).
enum class UpAxis { x, y, z, minus_x, minus_y, minus_z };

/// "x", "y", "z", "-x", "-y", "-z", or none.
std::optional<UpAxis> up_axis_named(const std::string& name);
/// The rotation that turns `up` to +y (exact: a permutation with signs), applied to a point or
/// a normal.
Vec3 turn_up_to_y(Vec3 v, UpAxis up);

/// Framing asked for by the caller (the command line), over the scene's own: any of the
/// placement fields frames the camera on the scene's bounds (a JSON scene's camera too, then
/// framed on its "frame" meshes, else all); the field of view applies to any camera.
struct FramingOptions {
  std::optional<float> azimuth_degrees, elevation_degrees;  ///< --orbit AZ,EL
  std::optional<float> vertical_fov_degrees;                ///< --fov
  std::optional<float> margin;                              ///< --fit
  std::optional<float> distance;                            ///< --distance
  bool places_camera() const { return azimuth_degrees || elevation_degrees || margin || distance; }
  /// `how` with the fields given here replaced.
  CameraFraming over(CameraFraming how) const;
};

struct SceneLoadOptions {
  DefaultLight default_light = DefaultLight::rect;  ///< bare meshes only
  LightFrom light_from = LightFrom::camera;         ///< bare meshes only
  UpAxis up = UpAxis::y;                            ///< bare meshes only
  FramingOptions framing;
  /// The sky's radiance over the scene's (zero turns it off); a bare mesh's default is dim.
  std::optional<Vec3> sky;
  /// A latitude-longitude image of the sky (read_scene_image), over the scene's; `sky` scales it.
  std::string sky_map;
  /// Bare meshes: the mesh's specular lobe, over what its own materials say (the ground stays
  /// Lambertian): penumbra::Material's fields.
  std::optional<float> roughness, metallic, specular;
  /// How meshes are smoothed (smoothing.h); a scene file's `smooth_angle` or `flat` on a mesh
  /// wins for that mesh.
  SmoothingOptions smoothing;
};

/// Reads the latitude-longitude sky map at `path` into `scene` (a sky of radiance 1 when it has
/// none). Throws InputError naming the file.
void read_sky_map(const std::string& path, Scene& scene);

/// The bare-mesh rig's sky: a tenth of the key light's irradiance under the mesh, so that the
/// umbra reads as a shape, not a hole.
inline constexpr float kBareMeshSky = 0.1f;

/// A loader: reads `path` into a Scene or throws InputError.
using SceneLoader = std::function<Scene(const std::string& path, const SceneLoadOptions&)>;

/// Registers `loader` for files ending in `.extension` (case-insensitive, no dot), replacing any
/// earlier loader for it. Thread-safe.
void register_scene_loader(const std::string& extension, SceneLoader loader);

/// Reads an image a scene file refers to (a sky map) into linear float channels R, G, B.
using ImageReader = std::function<Image(const std::string& path)>;
/// Registers `reader` for images ending in `.extension`; Penumbra::color registers OpenEXR's
/// (penumbra::color::register_image_readers(), which the command line calls). Thread-safe.
void register_image_reader(const std::string& extension, ImageReader reader);
/// Reads `path` with the reader registered for its extension. Throws InputError naming the
/// file when there is none.
Image read_scene_image(const std::string& path);

/// The extensions that have a loader, sorted.
std::vector<std::string> scene_loader_extensions();

/// Loads a scene with the loader registered for its extension. Throws InputError.
Scene load_scene(const std::string& path, const SceneLoadOptions& options = {});

/// The largest JSON scene file read: scenes hold names and numbers, and their meshes live in
/// files of their own.
constexpr uint64_t kMaxSceneFileBytes = 64ull << 20;

/// Loads a JSON scene file (docs/SCENE_FORMAT.md). Throws InputError naming the JSON path of
/// the bad element; a scene file must be a regular file of at most kMaxSceneFileBytes.
Scene load_json_scene(const std::string& path, const SceneLoadOptions& options = {});

/// Parses a JSON scene from text; relative mesh paths resolve against `base_dir`.
/// `name` is used in error messages.
Scene parse_json_scene(const std::string& text, const std::string& name,
                       const std::string& base_dir, const SceneLoadOptions& options = {});

/// Wraps a mesh into a scene: the mesh turned so that options.up is +y, a camera framing its
/// bounds, a ground plane under it and a default light that casts a visible soft shadow on the
/// ground.
Scene make_bare_mesh_scene(TriangleMesh mesh, const std::string& name,
                           const SceneLoadOptions& options = {});

}  // namespace penumbra
