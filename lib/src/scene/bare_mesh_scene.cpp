// A bare mesh file is a scene too: frame it, put it on a ground plane, light it so a soft
// shadow falls where the camera sees it.

#include <cmath>

#include "file_materials.h"
#include "penumbra/error.h"
#include "penumbra/irradiance.h"
#include "penumbra/scene_loader.h"
#include "penumbra/text.h"

namespace penumbra {

std::optional<UpAxis> up_axis_named(const std::string& name) {
  static const std::pair<const char*, UpAxis> names[] = {
      {"x", UpAxis::x},        {"y", UpAxis::y},        {"z", UpAxis::z},
      {"-x", UpAxis::minus_x}, {"-y", UpAxis::minus_y}, {"-z", UpAxis::minus_z}};
  const std::string lower = to_lower(name);  // "Z" as Blender's menus write it
  for (const auto& [text, axis] : names)
    if (lower == text) return axis;
  return std::nullopt;
}

Vec3 turn_up_to_y(Vec3 v, UpAxis up) {
  // Rotations (determinant +1), so windings and normals stay as they were.
  switch (up) {
    case UpAxis::x:
      return {-v.y, v.x, v.z};  // about z by +90 degrees
    case UpAxis::minus_x:
      return {v.y, -v.x, v.z};  // about z by -90 degrees
    case UpAxis::z:
      return {v.x, v.z, -v.y};  // Blender's: about x by -90 degrees
    case UpAxis::minus_z:
      return {v.x, -v.z, v.y};  // about x by +90 degrees
    case UpAxis::minus_y:
      return {v.x, -v.y, -v.z};  // about x by 180 degrees
    default:
      return v;
  }
}

CameraFraming FramingOptions::over(CameraFraming how) const {
  if (azimuth_degrees) how.azimuth_degrees = *azimuth_degrees;
  if (elevation_degrees) how.elevation_degrees = *elevation_degrees;
  if (vertical_fov_degrees) how.vertical_fov_degrees = *vertical_fov_degrees;
  if (margin) how.margin = *margin;
  if (distance) how.distance = *distance;
  return how;
}

namespace {

// A disk of `radius` about `centre` in the plane y = centre.y, facing +y: a fan of triangles.
TriangleMesh make_ground_disk(Vec3 centre, float radius) {
  constexpr int kSegments = 96;
  TriangleMesh disk;
  disk.positions.push_back(centre);
  for (int k = 0; k < kSegments; ++k) {
    const double a = 2 * kPi * k / kSegments;
    disk.positions.push_back(
        {centre.x + radius * float(std::sin(a)), centre.y, centre.z + radius * float(std::cos(a))});
  }
  disk.normals.assign(disk.positions.size(), Vec3{0, 1, 0});
  for (uint32_t k = 0; k < kSegments; ++k)  // counter-clockwise seen from above: facing +y
    disk.triangles.push_back({0, 1 + k, 1 + (k + 1) % kSegments});
  return disk;
}

}  // namespace

Scene make_bare_mesh_scene(TriangleMesh mesh, const std::string& name,
                           const SceneLoadOptions& options) {
  if (options.up != UpAxis::y) {
    for (Vec3& p : mesh.positions) p = turn_up_to_y(p, options.up);
    for (Vec3& n : mesh.normals) n = turn_up_to_y(n, options.up);
  }
  Bounds3 b = mesh.bounds();
  if (b.empty() || !(b.radius() > 0)) throw InputError(name, "", "mesh has no extent to frame");
  const Vec3 c = b.center();
  const float r = b.radius();

  Scene scene;
  scene.source = name;
  scene.materials = {Material{"mesh", {0.8f, 0.8f, 0.8f}, {0, 0, 0}, {}},
                     Material{"ground", {0.7f, 0.7f, 0.7f}, {0, 0, 0}, {}}};

  // Ground: a disk under the mesh, facing +y (meshes are taken as y-up), so wide that its rim
  // is a horizon in every orbit, never an edge or a corner (a square 10 radii wide showed its
  // far edge in most views, and its corners swept round in a turntable). 100 radii: the ray
  // origins' offsets, which grow with the scene's extent past a hundredth of it, stay as they
  // were for the mesh. It lies a ten-thousandth of the radius below the mesh's lowest point,
  // more than a ray origin's offset there, so a flat mesh lying on it (a plan, a decal) does
  // not fight it for the pixels.
  scene.meshes.push_back({"ground", make_ground_disk({c.x, b.lo.y - 1e-4f * r, c.z}, 100 * r), 1});
  scene::add_file_mesh(scene, {name, std::move(mesh), 0}, true);
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    if (m == 1) continue;  // the ground's
    Material& material = scene.materials[m];
    if (options.roughness) material.roughness = *options.roughness;
    if (options.metallic) material.metallic = *options.metallic;
    if (options.specular) material.specular = *options.specular;
  }
  scene.add_emissive_lights();  // a lamp modelled in the file (MTL Ke, glTF emissiveFactor)

  // Camera: a three-quarter view from the front-left and above (CameraFraming's defaults),
  // unless the caller says otherwise; 16:9, so that --width 1920 alone is 1920x1080.
  const CameraFraming framing = options.framing.over({});
  scene.camera = Camera::framing(b, 800, 450, framing);

  // Light: above, in front and to the right, so the shadow falls left and back, on
  // ground the default camera (front-left) sees beside the mesh, and the mesh's lit and shaded
  // sides both face the camera. Its size makes a penumbra about as wide as the mesh is thin.
  // With the light from the camera, the whole rig turns about the up axis with the camera's
  // azimuth from the default one: an orbit to the armadillo's front (150) lights its front.
  const float size = 0.9f * r;
  const float turn =
      options.light_from == LightFrom::camera
          ? float(kPi / 180) * (framing.azimuth_degrees - CameraFraming{}.azimuth_degrees)
          : 0.0f;
  const auto turned = [&](Vec3 offset) {  // about +y, as the camera's azimuth turns
    return Vec3{offset.x * std::cos(turn) + offset.z * std::sin(turn), offset.y,
                offset.z * std::cos(turn) - offset.x * std::sin(turn)};
  };
  const Vec3 centre = Vec3{c.x, 0, c.z} + turned({0.9f * r, b.hi.y + 2.2f * r, 1.1f * r});
  const Vec3 ground_point{c.x, b.lo.y, c.z};
  const Vec3 up{0, 1, 0};
  const Vec3 top{c.x, b.hi.y, c.z};
  float peak_irradiance = 0;
  if (options.default_light == DefaultLight::rect) {
    // cross(edge_u, edge_v) = (1,0,0) x (0,0,1) = -y: it shines down.
    const Vec3 u = turned({size, 0, 0}), v = turned({0, 0, size});
    RectLight light{centre - (u + v) * 0.5f, u, v, {1, 1, 1}};
    // Radiance that makes the unoccluded irradiance under the mesh pi, so the white ground
    // shows its albedo there.
    float e = luminance(rect_irradiance(light, ground_point, up));
    light.radiance = Vec3{1.0f, 0.96f, 0.9f} * float(kPi / e);
    scene.lights.push_back(light);
    peak_irradiance = luminance(rect_irradiance(light, top, normalize(centre - top)));
  } else {
    // A tube of about the rect's diagonal, along x, scaled to the same irradiance.
    const float len = 1.4f * size;
    const Vec3 half_length = turned({len / 2, 0, 0});
    LinearLight light{centre - half_length, centre + half_length, {1, 1, 1}};
    float e = luminance(linear_irradiance(light, ground_point, up));
    light.intensity = Vec3{1.0f, 0.96f, 0.9f} * float(kPi / e);
    scene.lights.push_back(light);
    peak_irradiance = luminance(linear_irradiance(light, top, normalize(centre - top)));
  }
  // A dim sky: the umbra shows the ground and the mesh's underside. It is the background too.
  scene.sky = options.sky.value_or(Vec3{kBareMeshSky, kBareMeshSky, kBareMeshSky});
  if (!options.sky_map.empty()) {
    read_sky_map(options.sky_map, scene);
    scene.files.push_back(options.sky_map);
  }
  scene.background = scene.sky;
  scene.background_is_sky = scene.has_sky();
  // Exposure: the brightest the mesh gets is about a surface at its top facing the light (and
  // the open sky); the display is exposed (in quarter stops) so that it stays below 1.0
  // instead of clipping.
  peak_irradiance += float(kPi) * luminance(scene.sky);
  const double peak_radiance = 0.8 * double(peak_irradiance) / kPi;  // the mesh's albedo
  if (peak_radiance > 1) scene.exposure = -std::ceil(4 * std::log2(peak_radiance)) / 4;
  return scene;
}

}  // namespace penumbra
