// Emissive materials: each triangle of an emitting mesh a triangle light, seen by the camera.

#include <catch2/catch.hpp>

#include <fstream>
#include <tuple>

#include "ground_scene.h"
#include "penumbra/error.h"
#include "penumbra/metrics.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

// The ground scene lit by an emissive square (two triangles facing down) instead of a light.
Scene lamp_scene(Vec3 emission) {
  RectLight none{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}};
  Scene s = test::ground_scene(none, {}, 90, 32, 32);
  s.lights.clear();
  Material lamp;
  lamp.name = "lamp";
  lamp.albedo = {0, 0, 0};
  lamp.emission = emission;
  s.materials.push_back(lamp);
  // corner + s u + t v with cross(u, v) = -y: wound to face the ground, as the rect light.
  s.meshes.push_back({"lamp", make_quad_mesh({-0.5f, 2, -0.5f}, {1, 0, 0}, {0, 0, 1}), 1});
  return s;
}

double sum_r(const Image& image) {
  double sum = 0;
  for (float v : image.at("R").values) sum += v;
  return sum;
}

}  // namespace

TEST_CASE("an emissive square lights the ground as the rect light of its shape", "[emissive]") {
  Scene lamp = lamp_scene({3, 3, 3});
  REQUIRE(lamp.add_emissive_lights() == 2);
  REQUIRE(lamp.lights.size() == 2);
  RectLight rect{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {3, 3, 3}};
  const Scene light = test::ground_scene(rect, {}, 90, 32, 32);
  // Ratio: the closed form times a visible fraction of 1 (nothing blocks): the two triangles'
  // form factors add up to the square's.
  RenderParams p = test::brute_params(32, 32, 16);
  p.settings.type = "ratio";
  const Image a = render(lamp, p).image, b = render(light, p).image;
  const auto &ra = a.at("R").values, &rb = b.at("R").values;
  double worst = 0;
  for (size_t i = 0; i < ra.size(); ++i) worst = std::max(worst, double(std::fabs(ra[i] - rb[i])));
  INFO("largest difference " << worst << " of " << *std::max_element(rb.begin(), rb.end()));
  CHECK(worst < 1e-4 * *std::max_element(rb.begin(), rb.end()));
  CHECK(sum_r(a) > 0);
  // Adaptive, with its patches over two triangles instead of one square: within 1%.
  RenderParams adaptive;
  adaptive.width = adaptive.height = 32;
  adaptive.pixel_samples = 1;
  CHECK(sum_r(render(lamp, adaptive).image) == Approx(sum_r(b)).epsilon(0.01));
}

TEST_CASE("the camera sees an emitter's front, not its back", "[emissive]") {
  Scene s = lamp_scene({2, 1, 0.5f});
  s.add_emissive_lights();
  // From below, looking up at its emitting side, then from above at its back.
  s.camera.position = {0, 1, 0};
  s.camera.look_at = {0, 2, 0};
  s.camera.up = {0, 0, 1};
  s.camera.vertical_fov_degrees = 20;
  const Image front = render(s, test::brute_params(8, 8, 4)).image;
  CHECK(front.at("R").values[27] == Approx(2));
  CHECK(front.at("G").values[27] == Approx(1));
  s.camera.position = {0, 3, 0};
  const Image back = render(s, test::brute_params(8, 8, 4)).image;
  CHECK(back.at("R").values[27] == 0);
}

TEST_CASE("scene files and material libraries make emitters", "[emissive][scene]") {
  test::ScratchDir dir;
  // A scene whose only light is an emissive quad.
  const std::string lamp = R"({"camera": {"position": [0, 1, 3], "look_at": [0, 0, 0]},
    "materials": {"lamp": {"albedo": [0, 0, 0], "emission": [5, 5, 5]}},
    "meshes": [{"quad": {"corner": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]}},
               {"quad": {"corner": [0, 2, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]},
                "material": "lamp"}]})";
  std::ofstream(dir.file("lamp.json")) << lamp;
  const Scene s = load_scene(dir.file("lamp.json"));
  CHECK(s.lights.size() == 2);
  // A negative emission is refused, naming the file and the key.
  std::string bad = lamp;
  bad.replace(bad.find("[5, 5, 5]"), 9, "[5, -1, 5]");
  std::ofstream(dir.file("bad.json")) << bad;
  try {
    load_scene(dir.file("bad.json"));
    FAIL("a negative emission was taken");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("bad.json") != std::string::npos);
    CHECK(std::string(e.what()).find("emission") != std::string::npos);
  }
  // An OBJ whose material library gives a Ke: its faces are lights of a bare mesh's scene too.
  std::ofstream(dir.file("lamp.mtl")) << "newmtl glow\nKd 0 0 0\nKe 4 4 4\n";
  std::ofstream(dir.file("lamp.obj")) << "mtllib lamp.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                         "usemtl glow\nf 1 2 3 4\n";
  const Scene obj = load_scene(dir.file("lamp.obj"));
  size_t triangles = 0;
  for (const Light& l : obj.lights) triangles += std::holds_alternative<PolygonLight>(l);
  CHECK(triangles == 2);
}

TEST_CASE("a visible rect light is seen by the camera at its radiance, from the front only",
          "[emissive]") {
  RectLight rect{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {3, 2, 1}};
  Scene s = test::ground_scene(rect, {}, 90, 8, 8);
  s.camera.position = {0, 1, 0};  // below it, looking up at its emitting side
  s.camera.look_at = {0, 2, 0};
  s.camera.up = {0, 0, 1};
  s.camera.vertical_fov_degrees = 20;
  const RenderParams p = test::brute_params(8, 8, 4);
  CHECK(render(s, p).image.at("R").values[27] == 0);  // invisible by default
  std::get<RectLight>(s.lights[0]).visible = true;
  const Image seen = render(s, p).image;
  CHECK(seen.at("R").values[27] == Approx(3));
  CHECK(seen.at("B").values[27] == Approx(1));
  CHECK(seen.at("A").values[27] == 1);
  s.camera.position = {0, 3, 0};  // above: its back, and the lit ground through it
  const float through = render(s, p).image.at("R").values[27];
  std::get<RectLight>(s.lights[0]).visible = false;
  CHECK(through == render(s, p).image.at("R").values[27]);
  CHECK(through > 0);
  // A scene file says so per light, and refuses what is not true or false.
  test::ScratchDir dir;
  const std::string scene = R"({"camera": {"position": [0, 1, 3], "look_at": [0, 0, 0]},
    "meshes": [{"quad": {"corner": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]}}],
    "lights": [{"type": "rect", "corner": [0, 2, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1],
                "visible": VALUE}]})";
  auto with = [&](const std::string& value) {
    std::string text = scene;
    text.replace(text.find("VALUE"), 5, value);
    std::ofstream(dir.file("v.json")) << text;
    return dir.file("v.json");
  };
  CHECK(std::get<RectLight>(load_scene(with("true")).lights[0]).visible);
  CHECK_THROWS_WITH(load_scene(with("3")), Catch::Contains("visible"));
}

TEST_CASE("a lamp modelled as an emissive cube lights a room as brute force does", "[emissive]") {
  // Six emitting faces (outward), a wall beside, a small board under the lamp casting a soft
  // shadow on the ground: 12 triangle lights, each face hiding the others' backs.
  RectLight unused{{-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, {1, 1, 1}};
  std::vector<TriangleMesh> board;
  board.push_back(make_quad_mesh({-0.1f, 0.3f, -0.1f}, {0.2f, 0, 0}, {0, 0, 0.2f}));
  Scene s = test::ground_scene(unused, std::move(board), 100, 40, 40);
  s.lights.clear();
  s.meshes.push_back({"wall", make_quad_mesh({0.6f, 0, -2}, {0, 0, 4}, {0, 2, 0}), 0});
  Material glow;
  glow.name = "glow";
  glow.albedo = {0, 0, 0};
  glow.emission = {6, 6, 6};
  s.materials.push_back(glow);
  const float h = 0.1f, lo = 0.9f;
  const Vec3 x{2 * h, 0, 0}, y{0, 2 * h, 0}, z{0, 0, 2 * h};
  for (auto [corner, u, v] : {std::tuple{Vec3{-h, lo, -h}, x, z},
                              {Vec3{-h, lo + 2 * h, -h}, z, x},
                              {Vec3{h, lo, -h}, y, z},
                              {Vec3{-h, lo, -h}, z, y},
                              {Vec3{-h, lo, h}, x, y},
                              {Vec3{-h, lo, -h}, y, x}})
    s.meshes.push_back({"lamp", make_quad_mesh(corner, u, v), 1});
  REQUIRE(s.add_emissive_lights() == 12);
  s.camera.position = {-0.3f, 0.8f, 0.9f};  // from the side, below the lamp: the shadow shows
  s.camera.look_at = {0, 0, 0};
  s.camera.up = {0, 1, 0};
  s.camera.vertical_fov_degrees = 60;
  const RenderResult reference = render(s, test::brute_params(40, 40, 2048));
  const std::vector<float>& fraction = reference.image.at("visibility.fraction").values;
  RenderParams adaptive;
  adaptive.width = adaptive.height = 40;
  adaptive.pixel_samples = 1;
  const ImageMetrics a = compare_images(render(s, adaptive).image, reference.image, &fraction);
  const ImageMetrics b =
      compare_images(render(s, test::brute_params(40, 40, 64)).image, reference.image, &fraction);
  INFO("penumbra relative RMSE: adaptive " << a.penumbra_relative_rmse.value_or(-1) << ", brute-64 "
                                           << b.penumbra_relative_rmse.value_or(-1) << " over "
                                           << a.penumbra_pixels << " pixels");
  REQUIRE((a.penumbra_relative_rmse && b.penumbra_relative_rmse));
  CHECK(a.penumbra_pixels > 40);
  CHECK(*a.penumbra_relative_rmse < 0.05);
}
