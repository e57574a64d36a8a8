// JSON scene files (format: docs/SCENE_FORMAT.md). Every error names the file and the JSON
// pointer of the element that is wrong, e.g. "scene.json: /lights/1/edge_v: zero-area rect light".
// Unknown keys are errors too: a misspelt key silently ignored is a scene that renders wrong.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "../lights/environment.h"
#include "../lights/light_model.h"
#include "file_materials.h"
#include "json_document.h"
#include "json_node.h"
#include "penumbra/cancel.h"
#include "penumbra/error.h"
#include "penumbra/input_file.h"
#include "penumbra/mesh_io.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"
#include "transform.h"

namespace penumbra {
namespace {

using scene::json;
using Node = scene::JsonNode;

// A camera with "position" and "look_at", or one framed on the scene's bounds: "orbit"
// [azimuth, elevation], "fit" or "distance", and "frame" (the meshes to frame by name). A framed
// camera is placed once the meshes are read (frame_camera).
struct CameraNode {
  bool framed = false;
  std::vector<Keyframes::Key> keys;
  std::optional<Vec3> turntable_center;  // the default is the camera's look_at, once placed
  CameraFraming how;
  std::vector<std::pair<std::string, std::string>> frame;  // mesh name, its JSON pointer
};

CameraNode read_camera(const Node& node, Camera& cam, Turntable& turntable,
                       const FramingOptions& given) {
  node.expect_object({"position", "look_at", "up", "fov", "resolution", "orbit", "fit", "distance",
                      "frame", "turntable", "path"});
  CameraNode out;
  if (node.has("up")) {
    // A direction: only its way matters, so it is scaled first (3.4e38 squared is no float).
    const Vec3 up = node["up"].vec3();
    const float scale = max_abs_component(up);
    cam.up = scale > 0 ? normalize(up / scale) : up;
    if (!(scale > 0)) node["up"].fail("up is the zero vector");
  }
  if (node.has("fov")) cam.vertical_fov_degrees = float(node["fov"].number_in(0.1, 179));
  if (given.vertical_fov_degrees) cam.vertical_fov_degrees = *given.vertical_fov_degrees;
  if (node.has("resolution")) {
    Node res = node["resolution"];
    if (!res.raw().is_array() || res.size() != 2) res.fail("expected [width, height]");
    cam.width = int(res.at(0).integer_in(1, RenderLimits::kMaxResolution));
    cam.height = int(res.at(1).integer_in(1, RenderLimits::kMaxResolution));
  }
  if (node.has("turntable")) {
    const Node t = node["turntable"];
    t.expect_object({"frames", "axis", "center"});
    turntable.frames = int(t["frames"].integer_in(1, 1000000));
    turntable.axis = cam.up;
    if (t.has("axis")) {
      const Vec3 axis = t["axis"].vec3();
      const float scale = max_abs_component(axis);
      if (!(scale > 0)) t["axis"].fail("the axis is the zero vector");
      turntable.axis = normalize(axis / scale);
    }
    if (t.has("center")) out.turntable_center = t["center"].point();
  }
  if (node.has("path")) {
    if (node.has("turntable")) node["path"].fail("a camera has a path or a turntable, not both");
    const Node path = node["path"];
    path.expect_array();
    if (path.size() == 0) path.fail("expected keyframes");
    for (size_t i = 0; i < path.size(); ++i) {
      const Node k = path.at(i);
      k.expect_object({"frame", "position", "look_at", "up", "fov"});
      Keyframes::Key key;
      key.frame = int(k["frame"].integer_in(-1000000000, 1000000000));
      if (!out.keys.empty() && key.frame <= out.keys.back().frame)
        k["frame"].fail("keyframes must be in increasing frame order");
      key.position = k["position"].point();
      key.look_at = k["look_at"].point();
      if (length(key.look_at - key.position) <= 0) k["look_at"].fail("look_at equals position");
      key.up = k.has("up") ? normalize(k["up"].vec3()) : cam.up;
      key.vertical_fov_degrees =
          k.has("fov") ? float(k["fov"].number_in(0.1, 179)) : cam.vertical_fov_degrees;
      out.keys.push_back(key);
    }
  }
  const bool placed = node.has("position") || node.has("look_at");
  const bool framing =
      node.has("orbit") || node.has("fit") || node.has("distance") || node.has("frame");
  if (placed && framing)
    node.fail("give either position and look_at, or a framing (orbit, fit, distance, frame)");
  if (!placed || given.places_camera()) {
    out.framed = true;
    out.how.up = cam.up;
    out.how.vertical_fov_degrees = cam.vertical_fov_degrees;
    if (node.has("orbit")) {
      Node orbit = node["orbit"];
      if (!orbit.raw().is_array() || orbit.size() != 2)
        orbit.fail("expected [azimuth, elevation] in degrees");
      out.how.azimuth_degrees = float(orbit.at(0).number_in(-360, 360));
      out.how.elevation_degrees = float(orbit.at(1).number_in(-89, 89));
    }
    if (node.has("fit")) out.how.margin = float(node["fit"].number_in(0.01, 100));
    if (node.has("distance")) out.how.distance = float(node["distance"].number_in(1e-6, 1e18));
    if (node.has("frame")) {
      Node frame = node["frame"];
      frame.expect_array();
      if (frame.size() == 0) frame.fail("expected the names of the meshes to frame");
      for (size_t i = 0; i < frame.size(); ++i)
        out.frame.emplace_back(frame.at(i).string(), frame.at(i).pointer());
    }
    out.how = given.over(out.how);
    return out;
  }
  if (!node.has("look_at")) node.fail("missing required key 'look_at' (position needs it)");
  if (!node.has("position")) node.fail("missing required key 'position' (look_at needs it)");
  cam.position = node["position"].point();
  cam.look_at = node["look_at"].point();
  Vec3 forward = cam.look_at - cam.position;
  if (length(forward) <= 0) node["look_at"].fail("look_at equals position");
  if (length(cross(normalize(forward), normalize(cam.up))) < 1e-4f)
    node.has("up")
        ? node["up"].fail("up is parallel to the view direction")
        : node.fail("the default up (0,1,0) is parallel to the view direction; set 'up'");
  return out;
}

// Places a framed camera on the bounds of the meshes it names (all when it names none).
void frame_camera(const CameraNode& node, const Scene& scene, const std::string& file,
                  Camera& cam) {
  Bounds3 bounds;
  if (node.frame.empty()) bounds = scene.bounds();
  for (const auto& [name, pointer] : node.frame) {
    bool found = false;
    for (const SceneMesh& m : scene.meshes)
      if (m.name == name) bounds.extend(m.mesh.bounds()), found = true;
    if (!found) {
      std::vector<std::string> names;
      for (const SceneMesh& m : scene.meshes) names.push_back(m.name);
      throw InputError(file, pointer,
                       "no mesh is named '" + name + "' (meshes: " + join(names) + ")");
    }
  }
  if (bounds.empty() || !(bounds.radius() > 0))
    throw InputError(file, "/camera", "the framed meshes have no extent to frame");
  cam = Camera::framing(bounds, cam.width, cam.height, node.how);
}

}  // namespace

void read_sky_map(const std::string& path, Scene& scene) {
  scene.sky_map = read_scene_image(path);
  // Maps as they are shipped: lossy codecs (DWA, as Blender's studio lights use) ring to tiny
  // negative values beside dark texels. They are clamped and said; NaN and infinity stay errors
  // (the Environment's checks below).
  size_t negative = 0;
  float largest = 0;
  for (const char* c : {"R", "G", "B"})
    if (ImageChannel* channel = scene.sky_map.find(c))
      for (float& v : channel->values)
        if (v < 0 && std::isfinite(v)) ++negative, largest = std::max(largest, -v), v = 0;
  if (negative) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "%zu negative values clamped to 0 (the largest -%.3g; a lossy codec's ringing)",
                  negative, double(largest));
    scene.warnings.push_back(path + ": sky map: " + text);
  }
  // A latitude-longitude map spans 360 by 180 degrees: any other shape stretches the sky.
  if (scene.sky_map.width != 2 * scene.sky_map.height)
    scene.warnings.push_back(path + ": sky map: " + std::to_string(scene.sky_map.width) + "x" +
                             std::to_string(scene.sky_map.height) +
                             " is not 2:1, the shape of a latitude-longitude map (it is "
                             "stretched over the sphere)");
  try {
    lights::Environment(Vec3{1, 1, 1}, scene.sky_map);  // its checks
  } catch (const InputError& e) {
    throw InputError(path, "", e.what());
  }
  if (!scene.has_sky()) scene.sky = Vec3{1, 1, 1};
}

namespace {

// A light's fields as the light types read them (lights/light_model.h).
class JsonLightFields final : public lights::LightFields {
 public:
  explicit JsonLightFields(const Node& node) : node_(node) {}
  void allow_only(std::initializer_list<const char*> keys) const override {
    node_.expect_object(keys);
  }
  bool has(const char* key) const override { return node_.has(key); }
  Vec3 point(const char* key) const override { return node_[key].point(); }
  Vec3 colour(const char* key) const override { return node_[key].nonnegative_rgb(); }
  bool flag(const char* key) const override { return node_[key].boolean(); }
  std::vector<Vec3> points(const char* key) const override {
    Node list = node_[key];
    list.expect_array();
    std::vector<Vec3> out;
    for (size_t i = 0; i < list.size(); ++i) out.push_back(list.at(i).point());
    return out;
  }
  [[noreturn]] void fail(const char* key, const std::string& what) const override {
    node_.has(key) ? node_[key].fail(what) : node_.fail(what);
  }

 private:
  const Node& node_;
};

Light read_light(const Node& node) {
  const std::string type = node["type"].string();
  if (std::optional<Light> light = lights::read_light(type, JsonLightFields(node))) return *light;
  node["type"].fail("unknown light type '" + type +
                    "' (choices: " + join(lights::scene_light_types(), ", ") + ")");
}

scene::Transform read_transform(const Node& node) {
  node.expect_object({"scale", "rotate", "translate"});
  scene::Transform t;
  if (node.has("scale")) {
    Node s = node["scale"];
    t.scale = s.raw().is_array() ? s.vec3() : Vec3{1, 1, 1} * s.float_number();
    if (t.scale.x == 0 || t.scale.y == 0 || t.scale.z == 0) s.fail("scale must not be zero");
  }
  if (node.has("rotate")) t.rotate_degrees = node["rotate"].vec3();
  if (node.has("translate")) t.translate = node["translate"].point();
  return t;
}

TriangleMesh read_quad(const Node& node) {
  node.expect_object({"corner", "edge_u", "edge_v"});
  Vec3 corner = node["corner"].point(), eu = node["edge_u"].point(), ev = node["edge_v"].point();
  Vec3 n = cross(eu, ev);
  if (!(length(n) > 0))
    node["edge_v"].fail("zero-area quad (edge_u and edge_v are zero or parallel)");
  return make_quad_mesh(corner, eu, ev);
}

// The renderer's own keys are read here; every other key is a parameter of an integrator,
// kept with its place in the file and checked against the chosen integrator's table when a
// render starts (penumbra/parameters.h).
void read_integrator(const Node& node, const std::string& file, IntegratorSettings& s) {
  if (!node.raw().is_object()) node.fail("expected an object");
  if (node.has("type")) {
    s.type = node["type"].string();
    s.type_origin = file + ": " + node["type"].pointer();
  }
  if (node.has("seed")) s.seed = node["seed"].unsigned_integer();
  if (node.has("reflection_depth"))
    s.reflection_depth =
        int(node["reflection_depth"].integer_in(0, RenderLimits::kMaxReflectionDepth));
  for (const char* key : {"target_error", "budget"}) {
    if (!node.has(key)) continue;
    if (s.goal)
      node[key].fail("give target_error or budget, not both (" + s.goal->origin + " is given)");
    QualityGoal goal;
    goal.kind =
        std::string(key) == "budget" ? QualityGoal::Kind::budget : QualityGoal::Kind::target_error;
    goal.value = goal.kind == QualityGoal::Kind::budget
                     ? node[key].number_in(QualityGoal::kMinBudget, QualityGoal::kMaxBudget)
                     : node[key].number_in(QualityGoal::kMinError, QualityGoal::kMaxError);
    goal.origin = file + ": " + node[key].pointer();
    s.goal = goal;
  }
  for (auto it = node.raw().begin(); it != node.raw().end(); ++it) {
    const std::string& key = it.key();
    if (key == "type" || key == "seed" || key == "reflection_depth" || key == "target_error" ||
        key == "budget")
      continue;
    const Node value = node[key.c_str()];
    const json& v = value.raw();
    ParameterValue given;
    if (v.is_boolean())
      given = v.get<bool>();
    else if (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(INT64_MAX))
      given = double(v.get<uint64_t>());
    else if (v.is_number_integer())
      given = v.get<int64_t>();
    else if (v.is_number())
      given = value.number();
    else if (v.is_string())
      given = v.get<std::string>();
    else
      value.fail("expected a number, a string or true/false");
    s.set(key, given, file, value.pointer());
  }
}

// nlohmann keeps the last of two equal keys silently ("fov": 35, "fov": 170): a mistake in a
// scene file. A SAX pass over the text follows the containers it opens, to name the key's place.
// The sky: a radiance, or an object of a radiance and a map (relative to the scene's folder).
// It lights the scene, and is what rays that leave it see unless a background is given.
void read_sky(const Node& sky, const std::string& base_dir, Scene& scene) {
  if (sky.raw().is_object()) {
    sky.expect_object({"radiance", "map"});
    scene.sky = sky.has("radiance") ? sky["radiance"].nonnegative_rgb() : Vec3{1, 1, 1};
    if (sky.has("map")) {
      std::filesystem::path file = sky["map"].string();
      if (file.is_relative()) file = std::filesystem::path(base_dir) / file;
      scene.files.push_back(file.string());
      try {
        read_sky_map(file.string(), scene);
      } catch (const InputError& e) {
        sky["map"].fail(e.what());
      }
    }
  } else {
    scene.sky = sky.nonnegative_rgb();
  }
}

// The named materials ("default" replaces the default); returns the id of each name.
std::map<std::string, uint32_t> read_materials(const Node& mats, const std::string& base_dir,
                                               Scene& scene) {
  std::map<std::string, uint32_t> material_ids{{"default", 0}};
  if (!mats.raw().is_object()) mats.fail("expected an object of named materials");
  for (auto it = mats.raw().begin(); it != mats.raw().end(); ++it) {
    Node m(it.value(), mats.file(), mats.pointer() + "/" + it.key());
    m.expect_object(
        {"albedo", "mirror", "albedo_map", "roughness", "metallic", "specular", "emission"});
    Material mat;
    mat.name = it.key();
    if (m.has("albedo")) mat.albedo = m["albedo"].reflectance();
    if (m.has("mirror")) mat.mirror = m["mirror"].reflectance();
    if (m.has("roughness")) mat.roughness = float(m["roughness"].number_in(0, 1));
    if (m.has("metallic")) mat.metallic = float(m["metallic"].number_in(0, 1));
    if (m.has("specular")) mat.specular = float(m["specular"].number_in(0, 1));
    if (m.has("emission")) mat.emission = m["emission"].nonnegative_rgb();
    if (m.has("albedo_map")) {
      std::filesystem::path file = m["albedo_map"].string();
      if (file.is_relative()) file = std::filesystem::path(base_dir) / file;
      try {
        mat.albedo_map = scene::albedo_map(scene, file.string());
      } catch (const InputError& e) {
        m["albedo_map"].fail(e.what());
      }
    }
    if (max_component(mat.albedo + mat.mirror) > 1)
      m.fail("albedo + mirror exceeds 1: the material would create energy");
    if (it.key() == "default") {
      scene.materials[0] = mat;
    } else {
      material_ids[it.key()] = uint32_t(scene.materials.size());
      scene.materials.push_back(mat);
    }
  }
  return material_ids;
}

// One element of "meshes": a file (read with its smoothing options) or a quad, its name,
// transform and material.
void read_mesh_node(const Node& m, const std::string& base_dir, const SceneLoadOptions& options,
                    const std::map<std::string, uint32_t>& material_ids, Scene& scene,
                    LoadTimes& times) {
  m.expect_object({"file", "quad", "material", "transform", "name", "smooth_angle", "flat"});
  SceneMesh sm;
  if (m.has("file") == m.has("quad")) m.fail("a mesh needs exactly one of 'file' or 'quad'");
  if (m.has("file")) {
    std::filesystem::path file = m["file"].string();
    if (file.is_relative()) file = std::filesystem::path(base_dir) / file;
    sm.name = file.string();
    scene.files.push_back(sm.name);
    MeshReadOptions read_options;
    read_options.smoothing = options.smoothing;
    if (m.has("smooth_angle"))
      read_options.smoothing.smooth_angle_degrees = float(m["smooth_angle"].number_in(0, 180));
    if (m.has("flat")) read_options.smoothing.flat = m["flat"].boolean();
    try {
      MeshFileReport report;
      sm.mesh = read_mesh(sm.name, read_options, &report);
      for (const std::string& w : report.warnings) scene.warnings.push_back(w);
      times += report.times;
    } catch (const InputError& e) {
      m["file"].fail(e.what());
    }
  } else {
    if (m.has("smooth_angle") || m.has("flat"))
      m.fail("'smooth_angle' and 'flat' apply to a mesh read from a file");
    sm.mesh = read_quad(m["quad"]);
    sm.name = "quad";
  }
  if (m.has("name")) sm.name = m["name"].string();
  if (m.has("transform")) {
    scene::apply_transform(read_transform(m["transform"]), sm.mesh);
    for (size_t v = 0; v < sm.mesh.positions.size(); ++v)
      if (!is_valid_point(sm.mesh.positions[v]))
        m["transform"].fail("moves vertex " + std::to_string(v + 1) +
                            " beyond +-1e17, the range a scene may use");
  }
  if (m.has("material")) {
    std::string mat = m["material"].string();
    auto it = material_ids.find(mat);
    if (it == material_ids.end()) {
      std::vector<std::string> known;
      for (const auto& entry : material_ids) known.push_back(entry.first);
      m["material"].fail("unknown material '" + mat + "' (defined: " + join(known) + ")");
    }
    sm.material = it->second;
  }
  // The scene's material for the mesh wins over the file's own.
  scene::add_file_mesh(scene, std::move(sm), !m.has("material"));
}

}  // namespace

Scene parse_json_scene(const std::string& text, const std::string& name,
                       const std::string& base_dir, const SceneLoadOptions& options) {
  Stopwatch total;
  LoadTimes times;
  const json doc = scene::parse_json_document(text, name, times);
  Node root(doc, name, "");
  root.expect_object(
      {"camera", "materials", "meshes", "lights", "integrator", "background", "sky", "comment"});

  Scene scene;
  scene.source = name;
  const CameraNode camera =
      read_camera(root["camera"], scene.camera, scene.turntable, options.framing);
  if (root.has("sky")) read_sky(root["sky"], base_dir, scene);
  if (options.sky) scene.sky = *options.sky;
  if (!options.sky_map.empty()) read_sky_map(options.sky_map, scene);
  scene.background = scene.sky;
  scene.background_is_sky = scene.has_sky() && !root.has("background");
  if (root.has("background")) scene.background = root["background"].nonnegative_rgb();

  const std::map<std::string, uint32_t> material_ids =
      root.has("materials") ? read_materials(root["materials"], base_dir, scene)
                            : std::map<std::string, uint32_t>{{"default", 0}};

  Node meshes = root["meshes"];
  meshes.expect_array();
  if (meshes.size() == 0) meshes.fail("a scene needs at least one mesh");
  for (size_t i = 0; i < meshes.size(); ++i)
    read_mesh_node(meshes.at(i), base_dir, options, material_ids, scene, times);

  // Emissive meshes' triangles are lights (after the file's own: their order is the scene's).
  // A sky or an emissive mesh alone lights a scene too.
  bool emissive = false;
  for (const SceneMesh& m : scene.meshes)
    emissive |= scene.materials[m.material].emits() && !m.mesh.triangles.empty();
  if (root.has("lights") || !(scene.has_sky() || emissive)) {
    Node lights = root["lights"];
    lights.expect_array();
    if (lights.size() == 0 && !(scene.has_sky() || emissive))
      lights.fail("a scene needs at least one light, an emissive material or a sky");
    for (size_t i = 0; i < lights.size(); ++i) {
      if (i % 1024 == 1023 && cancel_requested()) throw CancelledError();
      scene.lights.push_back(read_light(lights.at(i)));
    }
  }
  scene.add_emissive_lights();

  if (camera.framed) frame_camera(camera, scene, name, scene.camera);
  scene.turntable.center = camera.turntable_center.value_or(scene.camera.look_at);
  scene.keyframes.keys = camera.keys;
  if (root.has("integrator")) read_integrator(root["integrator"], name, scene.integrator);
  // The rest of the loader's time went into making the scene of what was read.
  times.prepare += std::max(
      0.0, total.seconds() - (times.parse + times.checks + times.transfer + times.prepare));
  scene.load_times = times;
  return scene;
}

Scene load_json_scene(const std::string& path, const SceneLoadOptions& options) {
  const std::string text = read_input_file(path, kMaxSceneFileBytes, "a scene file");
  std::string base = std::filesystem::path(path).parent_path().string();
  return parse_json_scene(text, path, base.empty() ? "." : base, options);
}

}  // namespace penumbra
