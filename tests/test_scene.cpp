// Scene files: the bundled default scene, every class of bad input, bare meshes, the registry.

#include <catch2/catch.hpp>

#include <fstream>

#include "penumbra/error.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;
using penumbra::test::data_path;

namespace {

const char* kValid = R"({
  "camera": {"position": [0, 2, 6], "look_at": [0, 0, 0], "fov": 40, "resolution": [64, 48]},
  "materials": {"white": {"albedo": [0.8, 0.8, 0.8]}},
  "meshes": [{"quad": {"corner": [-5, 0, -5], "edge_u": [0, 0, 10], "edge_v": [10, 0, 0]}, "material": "white"}],
  "lights": [{"type": "rect", "corner": [-0.5, 3, -0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "radiance": [5, 5, 5]}]
})";

std::string error_of(const std::string& text) {
  try {
    // Integrator parameters are checked as a render starts checks them.
    check_settings(parse_json_scene(text, "bad.json", PENUMBRA_TEST_DATA_DIR).integrator);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// kValid with `from` replaced by `to`.
std::string edit(const std::string& from, const std::string& to) {
  std::string s = kValid;
  size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

// A scene text and what its error must say.
struct Bad {
  std::string text, expect;
};
void check_errors(const std::vector<Bad>& cases) {
  for (const Bad& b : cases) {
    INFO(b.text);
    CHECK_THAT(error_of(b.text), Catch::Contains(b.expect));
  }
}

}  // namespace

TEST_CASE("the bundled default scene loads", "[scene]") {
  Scene s = load_scene(data_path("scenes/default.json"));
  CHECK(s.meshes.size() == 3);
  CHECK(s.triangle_count() == 2 + 3674 + 6320);
  CHECK(s.lights.size() == 1);
  CHECK(std::holds_alternative<RectLight>(s.lights[0]));
  CHECK(s.camera.width == 800);
  CHECK(s.camera.height == 600);
  CHECK(s.materials.size() == 4);  // default + 3 named
  REQUIRE(s.integrator.type);
  CHECK(*s.integrator.type == "adaptive");
}

TEST_CASE("a valid scene parses with transforms applied", "[scene]") {
  Scene s = parse_json_scene(
      edit(R"("material": "white"})",
           R"("material": "white", "transform": {"scale": 2, "translate": [1, 0, 0]}})"),
      "ok.json", ".");
  Bounds3 b = s.bounds();
  CHECK(b.lo.x == Approx(-9));
  CHECK(b.hi.x == Approx(11));
  CHECK(s.meshes[0].material == 1);
}

TEST_CASE("scene errors name the file and the JSON element", "[scene][errors]") {
  check_errors({
      {"{ \"camera\": ", "bad.json: line 1"},
      {"[1, 2]", "bad.json: /: expected an object"},
      {edit(R"("fov": 40)", R"("fov": 40, "fvo": 3)"),
       "/camera/fvo: unknown key 'fvo' (did you mean 'fov'?)"},
      {edit(R"("type": "rect")", R"("type": "sphere")"),
       "/lights/0/type: unknown light type 'sphere'"},
      {edit(R"("edge_v": [0, 0, 1])", R"("edge_v": [2, 0, 0])"),
       "/lights/0/edge_v: zero-area rect light"},
      {edit(R"("radiance": [5, 5, 5])", R"("radiance": [5, -1, 5])"),
       "/lights/0/radiance: colour components must be >= 0"},
      {edit(R"("resolution": [64, 48])", R"("resolution": [0, 48])"),
       "/camera/resolution/0: value 0 out of range"},
      {edit(R"("resolution": [64, 48])", R"("resolution": [64, 1000000])"),
       "/camera/resolution/1: value 1000000 out of range"},
      {edit(R"("position": [0, 2, 6])", R"("position": [0, 2])"),
       "/camera/position: expected an array of 3 numbers"},
      {edit(R"("position": [0, 2, 6])", R"("position": [0, "x", 6])"),
       "/camera/position/1: expected a number"},
      {edit(R"("position": [0, 2, 6])", R"("position": [0, 0, 0])"),
       "/camera/look_at: look_at equals position"},
      {edit(R"("material": "white")", R"("material": "gold")"),
       "/meshes/0/material: unknown material 'gold'"},
      {edit(R"({"quad")", R"({"file": "meshes/missing.obj", "quad")"),
       "/meshes/0: a mesh needs exactly one of"},
      {edit(R"("quad": {"corner": [-5, 0, -5], "edge_u": [0, 0, 10], "edge_v": [10, 0, 0]})",
            R"("file": "meshes/missing.obj")"),
       "/meshes/0/file:"},
      {edit(R"("albedo": [0.8, 0.8, 0.8])", R"("albedo": [1.8, 0.8, 0.8])"),
       "/materials/white/albedo: reflectance"},
      {edit(R"("lights": [)", R"("integrator": {"type": "magic"}, "lights": [)"),
       "/integrator/type: unknown integrator 'magic'"},
      {edit(R"("lights": [)", R"("integrator": {"spp": 0}, "lights": [)"),
       "/integrator/spp: value 0 out of range"},
  });
  // A linear light of zero length.
  std::string linear = edit(
      R"({"type": "rect", "corner": [-0.5, 3, -0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "radiance": [5, 5, 5]})",
      R"({"type": "linear", "a": [0, 3, 0], "b": [0, 3, 0]})");
  CHECK_THAT(error_of(linear), Catch::Contains("/lights/0/b: zero-length linear light"));
  // The missing mesh's own error is kept in the message.
  CHECK_THAT(error_of(edit(
                 R"("quad": {"corner": [-5, 0, -5], "edge_u": [0, 0, 10], "edge_v": [10, 0, 0]})",
                 R"("file": "meshes/missing.obj")")),
             Catch::Contains("missing.obj: no such file"));
}

// Numbers that are finite doubles but not floats, or that put geometry where products of
// coordinates overflow, used to reach Embree as infinities (an assertion, or a black image).
TEST_CASE("every number is checked after conversion to float, with the pointer of its key",
          "[scene][errors]") {
  check_errors({
      {edit(R"("position": [0, 2, 6])", R"("position": [1e39, 2, 6])"),
       "/camera/position/0: value 1e+39 does not fit in a 32-bit float"},
      {edit(R"("look_at": [0, 0, 0])", R"("look_at": [0, 1e39, 0])"),
       "/camera/look_at/1: value 1e+39 does not fit"},
      {edit(R"("corner": [-5, 0, -5])", R"("corner": [1e39, 0, -5])"),
       "/meshes/0/quad/corner/0: value 1e+39 does not fit"},
      {edit(R"("corner": [-5, 0, -5])", R"("corner": [-5, 0, 1e20])"),
       "/meshes/0/quad/corner/2: coordinate 1e+20 is beyond +-1e17"},
      {edit(R"("material": "white")", R"("material": "white", "transform": {"scale": 1e300})"),
       "/meshes/0/transform/scale: value 1e+300 does not fit"},
      {edit(R"("material": "white")", R"("material": "white", "transform": {"scale": 1e30})"),
       "/meshes/0/transform: moves vertex 1 beyond +-1e17"},
      {edit(R"("material": "white")",
            R"("material": "white", "transform": {"translate": [0, 2e18, 0]})"),
       "/meshes/0/transform/translate/1: coordinate 2e+18 is beyond"},
      {edit(R"("lights": [)", R"("background": [1e39, 0, 0], "lights": [)"),
       "/background/0: value 1e+39 does not fit"},
      {edit(R"("radiance": [5, 5, 5])", R"("radiance": [1e39, 5, 5])"),
       "/lights/0/radiance/0: value 1e+39 does not fit"},
      {edit(R"("corner": [-0.5, 3, -0.5])", R"("corner": [-0.5, 3e19, -0.5])"),
       "/lights/0/corner/1: coordinate 3e+19 is beyond"},
      {edit(R"("fov": 40)", R"("fov": 40, "fov": 170)"), "/camera/fov: duplicate key 'fov'"},
      {edit(R"("albedo": [0.8, 0.8, 0.8])", R"("albedo": [0.8, 0.8, 0.8], "albedo": [1, 1, 1])"),
       "/materials/white/albedo: duplicate key"},
      {edit(R"("edge_v": [0, 0, 1],)", R"("edge_v": [0, 0, 1], "edge_v": [0, 0, 1],)"),
       "/lights/0/edge_v: duplicate key"},
      {edit(R"("lights": [)", R"("integrator": {"seed": -1}, "lights": [)"),
       "/integrator/seed: value -1 out of range [0, 18446744073709551615]"},
  });
  // The largest seed is a seed, not -1.
  const Scene s = parse_json_scene(
      edit(R"("lights": [)", R"("integrator": {"seed": 18446744073709551615}, "lights": [)"),
      "seed.json", ".");
  CHECK(s.integrator.seed == UINT64_MAX);
}

TEST_CASE("triangle and polygon lights parse, and their defects name the element", "[scene]") {
  const std::string rect =
      R"({"type": "rect", "corner": [-0.5, 3, -0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "radiance": [5, 5, 5]})";
  const std::string triangle =
      R"({"type": "triangle", "vertices": [[-0.5, 3, -0.5], [0.5, 3, 0], [-0.5, 3, 0.5]], "radiance": [2, 2, 2]})";
  Scene s = parse_json_scene(edit(rect, triangle), "t.json", PENUMBRA_TEST_DATA_DIR);
  REQUIRE(std::holds_alternative<PolygonLight>(s.lights[0]));
  CHECK(std::string(light_type_name(s.lights[0])) == "triangle");
  CHECK(std::get<PolygonLight>(s.lights[0]).radiance.x == 2.0f);
  const std::string square =
      R"({"type": "polygon", "vertices": [[-0.5, 3, -0.5], [0.5, 3, -0.5], [0.5, 3, 0.5], [-0.5, 3, 0.5]]})";
  s = parse_json_scene(edit(rect, square), "p.json", PENUMBRA_TEST_DATA_DIR);
  CHECK(std::string(light_type_name(s.lights[0])) == "polygon");

  CHECK_THAT(error_of(edit(rect, R"({"type": "triangle", "vertices": [[0, 3, 0], [1, 3, 0]]})")),
             Catch::Contains("/lights/0/vertices: a triangle light needs exactly 3 vertices"));
  CHECK_THAT(
      error_of(edit(
          rect,
          R"({"type": "polygon", "vertices": [[0, 3, 0], [2, 3, 0], [1, 3, 0.2], [1, 3, 2]]})")),
      Catch::Contains("/lights/0/vertices: polygon light is not convex"));
  CHECK_THAT(
      error_of(edit(
          rect,
          R"({"type": "polygon", "vertices": [[0, 3, 0], [1, 3, 0], [1, 3, 1], [0, 3.5, 1]]})")),
      Catch::Contains("/lights/0/vertices: polygon light is not planar"));
  CHECK_THAT(error_of(edit(
                 rect, R"({"type": "triangle", "vertices": [[0, 3, 0], [1, 3, 0], [2, 3, 0]]})")),
             Catch::Contains("zero-area polygon light"));
}

TEST_CASE("load_scene reports missing files and unknown extensions", "[scene][errors]") {
  CHECK_THROWS_WITH(load_scene("/nonexistent/scene.json"),
                    Catch::Contains("/nonexistent/scene.json") && Catch::Contains("no such file"));
  CHECK_THROWS_WITH(load_scene("scene.unknownext"),
                    Catch::Contains("no scene loader for '.unknownext'"));
}

TEST_CASE("a bare mesh is a scene with a ground, a camera that sees it and a default light",
          "[scene]") {
  Scene s = load_scene(data_path("meshes/bunny.obj"));
  REQUIRE(s.meshes.size() == 2);
  CHECK(s.meshes[0].name == "ground");
  REQUIRE(s.lights.size() == 1);
  CHECK(std::holds_alternative<RectLight>(s.lights[0]));
  Bounds3 mesh = s.meshes[1].mesh.bounds();
  // The ground is just below the mesh (a ten-thousandth of its radius: a flat mesh lying on it
  // does not fight it for pixels), wide enough to end at a horizon, and the light above it.
  const Bounds3 ground = s.meshes[0].mesh.bounds();
  CHECK(ground.hi.y < mesh.lo.y);
  CHECK(ground.hi.y > mesh.lo.y - 1e-3f * mesh.radius());
  CHECK(ground.lo.y == ground.hi.y);
  CHECK(ground.hi.x - ground.lo.x > 100 * mesh.radius());
  CHECK(std::get<RectLight>(s.lights[0]).corner.y > mesh.hi.y);
  // The camera looks at the mesh from outside it.
  Vec3 to_centre = normalize(mesh.center() - s.camera.position);
  CHECK(dot(to_centre, normalize(s.camera.look_at - s.camera.position)) > 0.99f);
  CHECK(length(mesh.center() - s.camera.position) > mesh.radius());

  SceneLoadOptions linear;
  linear.default_light = DefaultLight::linear;
  Scene l = load_scene(data_path("meshes/bunny.obj"), linear);
  REQUIRE(std::holds_alternative<LinearLight>(l.lights[0]));
}

TEST_CASE("the bare-mesh rig's light turns with the camera, and its ground ends at a horizon",
          "[scene]") {
  // The light keeps its place relative to the camera: above and to its right, whatever the
  // orbit (the armadillo faces -z: an orbit of 150 degrees shows its front, which must be lit).
  auto azimuth_of = [](Vec3 v, Vec3 c) { return std::atan2(v.x - c.x, v.z - c.z); };
  auto light_centre = [](const Scene& s) {
    const RectLight& l = std::get<RectLight>(s.lights[0]);
    return l.corner + (l.edge_u + l.edge_v) * 0.5f;
  };
  const Scene front = load_scene(data_path("meshes/bunny.obj"));
  const Vec3 c = front.meshes[1].mesh.bounds().center();
  const float default_gap =
      azimuth_of(light_centre(front), c) - azimuth_of(front.camera.position, c);
  for (float azimuth : {150.0f, 60.0f, -120.0f}) {
    SceneLoadOptions o;
    o.framing.azimuth_degrees = azimuth;
    const Scene turned = load_scene(data_path("meshes/bunny.obj"), o);
    float gap = azimuth_of(light_centre(turned), c) - azimuth_of(turned.camera.position, c);
    gap = std::remainder(gap - default_gap, 2 * float(kPi));
    INFO("orbit " << azimuth << ": the light's azimuth from the camera's moved by " << gap);
    CHECK(std::fabs(gap) < 1e-3f);
    CHECK(light_centre(turned).y == Approx(light_centre(front).y));
    // Fixed: where the default orbit puts it, whatever the camera.
    o.light_from = LightFrom::fixed;
    const Scene fixed = load_scene(data_path("meshes/bunny.obj"), o);
    CHECK(length(light_centre(fixed) - light_centre(front)) < 1e-4f * c.y + 1e-6f);
  }
  // The ground's rim is a horizon: from every orbit it is seen within 2.5 degrees of the
  // horizontal (1 from the default elevation of 20), where a view shows sky beyond it or does
  // not reach; the square of 10 radii had its edge 10-20 degrees below, in most views.
  for (float azimuth : {0.0f, 90.0f, 180.0f, 270.0f})
    for (float elevation : {5.0f, 20.0f, 60.0f}) {
      SceneLoadOptions o;
      o.framing.azimuth_degrees = azimuth, o.framing.elevation_degrees = elevation;
      const Scene s = load_scene(data_path("meshes/bunny.obj"), o);
      float steepest = 0;
      for (const Vec3& p : s.meshes[0].mesh.positions) {
        const Vec3 d = p - s.camera.position;
        const float horizontal = std::sqrt(d.x * d.x + d.z * d.z);
        if (horizontal > 50 * s.meshes[1].mesh.bounds().radius())  // a rim vertex
          steepest = std::max(steepest, std::atan2(-d.y, horizontal));
      }
      INFO("orbit " << azimuth << "," << elevation);
      CHECK(steepest * 180 / float(kPi) < 2.5f);
    }
  // 16:9, so that one side alone gives the other as a screen has it.
  CHECK(front.camera.width * 9 == front.camera.height * 16);
}

TEST_CASE("programs can register their own scene loaders", "[scene]") {
  register_scene_loader(".testfmt", [](const std::string& path, const SceneLoadOptions& o) {
    TriangleMesh tri;
    tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    tri.triangles = {{0, 1, 2}};
    tri.normals = compute_vertex_normals(tri);
    return make_bare_mesh_scene(tri, path, o);
  });
  auto exts = scene_loader_extensions();
  CHECK(std::find(exts.begin(), exts.end(), "testfmt") != exts.end());
  Scene s = load_scene("anything.TESTFMT");
  REQUIRE(s.meshes.size() == 2);  // the rig's ground, then the file's triangle
  CHECK(s.meshes[0].name == "ground");
  CHECK(s.meshes[1].mesh.triangle_count() == 1);
}

TEST_CASE("a bare mesh's up axis is turned to y by an exact rotation (--up)", "[scene]") {
  // Each axis goes to +y, and the turn is a rotation (right-handed frames stay right-handed).
  const std::pair<UpAxis, Vec3> axes[] = {
      {UpAxis::x, {1, 0, 0}},        {UpAxis::y, {0, 1, 0}},        {UpAxis::z, {0, 0, 1}},
      {UpAxis::minus_x, {-1, 0, 0}}, {UpAxis::minus_y, {0, -1, 0}}, {UpAxis::minus_z, {0, 0, -1}}};
  for (const auto& [axis, direction] : axes) {
    CHECK(turn_up_to_y(direction, axis) == Vec3{0, 1, 0});
    const Vec3 x = turn_up_to_y({1, 0, 0}, axis), y = turn_up_to_y({0, 1, 0}, axis);
    CHECK(cross(x, y) == turn_up_to_y({0, 0, 1}, axis));
  }
  CHECK(up_axis_named("-z") == UpAxis::minus_z);
  CHECK(up_axis_named("Z") == UpAxis::z);  // as Blender writes it
  CHECK(up_axis_named("-Y") == UpAxis::minus_y);
  CHECK_FALSE(up_axis_named("up"));
  // Blender's convention: a z-up mesh with --up z is the y-up mesh, vertex for vertex, so it
  // renders the same picture.
  const Scene y_up = load_scene(PENUMBRA_TEST_DATA_DIR "/meshes/bunny.obj");
  TriangleMesh z_up = y_up.meshes.back().mesh;
  for (Vec3& p : z_up.positions) p = {p.x, -p.z, p.y};  // what Blender's exporter writes
  for (Vec3& n : z_up.normals) n = {n.x, -n.z, n.y};
  SceneLoadOptions options;
  options.up = UpAxis::z;
  const Scene turned = make_bare_mesh_scene(z_up, "bunny-z", options);
  CHECK(turned.meshes.back().mesh.positions == y_up.meshes.back().mesh.positions);
  RenderParams p;
  p.width = 40, p.height = 30;
  CHECK(render(turned, p).image.at("R").values == render(y_up, p).image.at("R").values);
}

namespace {

// Where a world point lands in the image, in pixels (the inverse of Camera::ray_direction).
std::pair<float, float> project(const Camera& cam, Vec3 p) {
  const Vec3 forward = normalize(cam.look_at - cam.position);
  const Vec3 right = normalize(cross(forward, cam.up));
  const Vec3 up = cross(right, forward);
  const Vec3 d = p - cam.position;
  const float tan_half = std::tan(float(kPi / 360) * cam.vertical_fov_degrees);
  const float aspect = float(cam.width) / float(cam.height);
  const float sx = dot(d, right) / dot(d, forward) / (tan_half * aspect);
  const float sy = dot(d, up) / dot(d, forward) / tan_half;
  return {(sx + 1) * 0.5f * float(cam.width), (1 - sy) * 0.5f * float(cam.height)};
}

}  // namespace

TEST_CASE("a framing camera orbits the bounds and fits them in the image", "[scene][camera]") {
  const Bounds3 b{{-1, 0, -0.5f}, {3, 1, 0.5f}};
  for (float az : {-30.0f, 0.0f, 90.0f, 180.0f})
    for (float el : {-20.0f, 20.0f, 60.0f})
      for (auto [w, h] : {std::pair{64, 48}, std::pair{48, 64}})
        for (float fov : {20.0f, 35.0f, 70.0f}) {
          INFO(az << " " << el << " " << w << "x" << h << " fov " << fov);
          CameraFraming how;
          how.azimuth_degrees = az, how.elevation_degrees = el, how.vertical_fov_degrees = fov;
          const Camera cam = Camera::framing(b, w, h, how);
          // The camera's direction from the centre is the orbit's: azimuth from +z towards +x.
          const Vec3 d = normalize(cam.position - b.center());
          const float rad = float(kPi / 180);
          CHECK(d.y == Approx(std::sin(el * rad)).margin(1e-5));
          CHECK(d.x == Approx(std::cos(el * rad) * std::sin(az * rad)).margin(1e-5));
          CHECK(d.z == Approx(std::cos(el * rad) * std::cos(az * rad)).margin(1e-5));
          CHECK(cam.vertical_fov_degrees == fov);
          // Every corner of the bounds is inside the image.
          for (int c = 0; c < 8; ++c) {
            const auto [px, py] = project(
                cam, {c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z});
            CHECK(px >= 0);
            CHECK(px <= float(w));
            CHECK(py >= 0);
            CHECK(py <= float(h));
          }
          // The bounding sphere just fits the narrower side: a point on it at the centre's
          // depth, off along that side, lands on the image's edge.
          how.margin = 2;
          CHECK(length(Camera::framing(b, w, h, how).position - b.center()) ==
                Approx(2 * length(cam.position - b.center())));
        }
  // z up: the front is -y (Blender's front view), and up stays z.
  CameraFraming z_up;
  z_up.up = {0, 0, 1}, z_up.azimuth_degrees = 0, z_up.elevation_degrees = 0;
  const Camera cam = Camera::framing(b, 64, 48, z_up);
  CHECK(normalize(cam.position - b.center()).y == Approx(-1));
  CHECK(cam.up.z == Approx(1));
  // A distance replaces the margin.
  z_up.distance = 7;
  CHECK(length(Camera::framing(b, 64, 48, z_up).position - b.center()) == Approx(7));
}

TEST_CASE("a JSON camera without a position frames the named meshes from its orbit",
          "[scene][camera]") {
  const std::string framed =
      edit(R"("position": [0, 2, 6], "look_at": [0, 0, 0], "fov": 40,)",
           R"("orbit": [90, 10], "fit": 1.5, "frame": ["floor"], "fov": 40,)");
  std::string text = framed;
  text.replace(text.find(R"("material": "white")"), 19, R"("material": "white", "name": "floor")");
  const Scene scene = parse_json_scene(text, "framed.json", PENUMBRA_TEST_DATA_DIR);
  CameraFraming how;
  how.azimuth_degrees = 90, how.elevation_degrees = 10, how.margin = 1.5f,
  how.vertical_fov_degrees = 40;
  const Camera expected = Camera::framing(scene.meshes[0].mesh.bounds(), 64, 48, how);
  CHECK(scene.camera.position.x == Approx(expected.position.x));
  CHECK(scene.camera.position.y == Approx(expected.position.y));
  CHECK(scene.camera.position.z == Approx(expected.position.z).margin(1e-4));
  CHECK(scene.camera.width == 64);

  // The command line's orbit and field of view over the file's, even where it places the camera.
  SceneLoadOptions options;
  options.framing.azimuth_degrees = -90;
  options.framing.vertical_fov_degrees = 25;
  const Scene turned = parse_json_scene(kValid, "valid.json", PENUMBRA_TEST_DATA_DIR, options);
  CHECK(turned.camera.position.x < -1);
  CHECK(turned.camera.vertical_fov_degrees == 25);

  std::string unknown = text;
  unknown.replace(unknown.find(R"(["floor"])"), 9, R"(["nothing"])");
  CHECK_THAT(
      error_of(unknown),
      Catch::Contains("bad.json: /camera/frame/0: no mesh is named 'nothing' (meshes: floor)"));
  CHECK_THAT(
      error_of(edit(R"("position": [0, 2, 6],)", R"("position": [0, 2, 6], "orbit": [0, 0],)")),
      Catch::Contains("/camera: give either position and look_at, or a framing"));
  CHECK_THAT(error_of(edit(R"("position": [0, 2, 6], )", "")),
             Catch::Contains("/camera: missing required key 'position' (look_at needs it)"));
  CHECK_THAT(
      error_of(edit(R"("position": [0, 2, 6], "look_at": [0, 0, 0],)", R"("orbit": [0, 95],)")),
      Catch::Contains("/camera/orbit/1"));
}

TEST_CASE("a turntable turns the camera about its axis, and JSON cameras give one",
          "[scene][camera]") {
  Camera cam;
  cam.position = {0, 1, 5}, cam.look_at = {0, 1, 0}, cam.up = {0, 1, 0};
  const Turntable t{4, {0, 1, 0}, {0, 1, 0}};
  const Camera quarter = t.at(cam, 1), half = t.at(cam, 2), again = t.at(cam, 4);
  CHECK(quarter.position.x == Approx(5));  // counter-clockwise seen from +y: +z to +x
  CHECK(quarter.position.z == Approx(0).margin(1e-5));
  CHECK(half.position.z == Approx(-5));
  CHECK(again.position.z == Approx(5));
  CHECK(half.look_at.y == Approx(1));
  CHECK(Turntable{}.at(cam, 3).position.z == 5);  // none: the camera as it is

  const Scene s = parse_json_scene(
      edit(R"("fov": 40,)", R"("fov": 40, "turntable": {"frames": 8},)"), "t.json", ".");
  CHECK(s.turntable.frames == 8);
  CHECK(s.turntable.center.y == Approx(0));  // the camera's look_at
  CHECK_THAT(error_of(edit(R"("fov": 40,)", R"("fov": 40, "turntable": {"frames": 0},)")),
             Catch::Contains("/camera/turntable/frames"));
}

TEST_CASE("keyframes interpolate the camera and hold past their ends", "[scene][camera]") {
  Keyframes k;
  k.keys = {{0, {0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 40}, {10, {10, 0, 0}, {0, 2, 0}, {0, 1, 0}, 20}};
  Camera cam;
  cam.width = 33;
  const Camera mid = k.at(cam, 5), before = k.at(cam, -3), after = k.at(cam, 12);
  CHECK(mid.position.x == Approx(5));
  CHECK(mid.position.z == Approx(5));
  CHECK(mid.look_at.y == Approx(1));
  CHECK(mid.vertical_fov_degrees == Approx(30));
  CHECK(mid.width == 33);
  CHECK(before.position.z == Approx(10));
  CHECK(after.position.x == Approx(10));

  const Scene s = parse_json_scene(
      edit(R"("fov": 40,)",
           R"("fov": 40, "path": [{"frame": 0, "position": [0, 2, 6], "look_at": [0, 0, 0]},
                                              {"frame": 8, "position": [6, 2, 0], "look_at": [0, 0, 0], "fov": 20}],)"),
      "p.json", ".");
  REQUIRE(s.keyframes.keys.size() == 2);
  CHECK(s.has_camera_path());
  CHECK(s.camera_at(4).vertical_fov_degrees == Approx(30));
  CHECK_THAT(error_of(edit(
                 R"("fov": 40,)",
                 R"("fov": 40, "path": [{"frame": 3, "position": [0, 2, 6], "look_at": [0, 0, 0]},
                                              {"frame": 1, "position": [6, 2, 0], "look_at": [0, 0, 0]}],)")),
             Catch::Contains("/camera/path/1/frame: keyframes must be in increasing frame order"));
  CHECK_THAT(
      error_of(edit(R"("fov": 40,)", R"("fov": 40, "turntable": {"frames": 4}, "path": [],)")),
      Catch::Contains("a path or a turntable, not both"));
}
