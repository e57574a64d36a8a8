// Colours a mesh file carries reach the picture: vertex colours (PLY, OFF, OM) tint the
// material's albedo, decoded from sRGB; convert keeps them.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "penumbra/mesh_io.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

// A square facing +z with every vertex of colour `rgb` (8-bit), as an ascii PLY.
std::string coloured_square(const test::ScratchDir& dir, const std::string& name, int r, int g,
                            int b) {
  const std::string path = dir.file(name);
  std::ofstream o(path);
  o << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
       "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (auto [x, y] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
    o << x << " " << y << " 0 " << r << " " << g << " " << b << "\n";
  o << "4 0 1 2 3\n";
  return path;
}

// The square seen head-on under a rect light, rendered by brute force with a fixed seed.
Image render_square(const test::ScratchDir& dir, const std::string& mesh) {
  const std::string scene = dir.file(mesh + ".json");
  std::ofstream(scene) << R"({
    "camera": {"position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 30, "resolution": [32, 32]},
    "materials": {"white": {"albedo": [1, 1, 1]}},
    "meshes": [{"file": ")"
                       << mesh << R"(", "material": "white"}],
    "lights": [{"type": "rect", "corner": [-1, -1, 3], "edge_u": [0, 2, 0], "edge_v": [2, 0, 0],
                "radiance": [5, 5, 5]}],
    "integrator": {"type": "brute", "light_samples": 4, "seed": 1}})";
  RenderParams p;
  p.pixel_samples = 1;
  return render(load_scene(scene), p).image;
}

}  // namespace

TEST_CASE("vertex colours tint the albedo, decoded from sRGB", "[mesh][color]") {
  test::ScratchDir dir;
  coloured_square(dir, "white.ply", 255, 255, 255);
  coloured_square(dir, "tinted.ply", 188, 64, 0);
  const Image white = render_square(dir, "white.ply");
  const Image tinted = render_square(dir, "tinted.ply");
  // Same geometry, light and samples: each channel's ratio is the decoded colour, everywhere.
  const double expected[3] = {srgb_decode(188 / 255.0), srgb_decode(64 / 255.0), 0};
  const char* channels[3] = {"R", "G", "B"};
  int lit = 0;
  for (int c = 0; c < 3; ++c) {
    const auto &w = white.at(channels[c]).values, &t = tinted.at(channels[c]).values;
    for (size_t i = 0; i < w.size(); ++i) {
      if (!(w[i] > 1e-3f)) continue;
      lit += c == 0;
      CHECK(std::fabs(t[i] / w[i] - expected[c]) < 1e-4);
    }
  }
  CHECK(lit > 300);           // the square fills a good part of the 32x32 image
  CHECK(expected[0] > 0.49);  // 188 is mid-grey's sRGB code, not half of 255
  CHECK(expected[0] < 0.51);
}

TEST_CASE("vertex colours survive conversion and a round trip into the renderer's mesh",
          "[mesh][color]") {
  test::ScratchDir dir;
  const std::string ply = coloured_square(dir, "sq.ply", 188, 64, 0);
  for (const char* ext : {"ply", "off", "om"}) {
    INFO(ext);
    const std::string out = dir.file(std::string("sq.") + ext);
    if (std::string(ext) != "ply") write_mesh(read_polygon_mesh(ply), out);
    const TriangleMesh m = read_mesh(out);
    REQUIRE(m.colors.size() == m.vertex_count());
    for (Vec3 c : m.colors) {
      CHECK(std::fabs(c.x - srgb_decode(188 / 255.0)) < 1e-4);
      CHECK(std::fabs(c.y - srgb_decode(64 / 255.0)) < 1e-4);
      CHECK(c.z == 0);
    }
  }
}

TEST_CASE("an OBJ's materials give its faces their Kd, and what is not rendered is said",
          "[mesh][color]") {
  test::ScratchDir dir;
  // Two squares side by side, one per material; a third material is textured and shiny.
  std::ofstream(dir.file("two.mtl")) << "newmtl red\nKd 0.9 0.1 0.05\nKs 0.5 0.5 0.5\nNs 200\n"
                                        "newmtl green\nKd 0.1 0.7 0.2\nmap_Kd -s 1 1 1 wood.png\n";
  std::ofstream(dir.file("two.obj"))
      << "mtllib two.mtl\nv -1 -1 0\nv 0 -1 0\nv 0 1 0\nv -1 1 0\nv 1 -1 0\nv 1 1 0\n"
         "usemtl red\nf 1 2 3 4\nusemtl green\nf 2 5 6 3\n";
  MeshFileReport report;
  const TriangleMesh m = read_mesh(dir.file("two.obj"), {}, &report);
  REQUIRE(m.materials.size() == 2);
  CHECK(m.materials[0].name == "red");
  CHECK(m.materials[1].diffuse_map == "wood.png");
  REQUIRE(m.triangle_materials.size() == 4);
  CHECK(m.triangle_materials[0] == 0);
  CHECK(m.triangle_materials[3] == 1);
  std::string warnings;
  for (const std::string& w : report.warnings) warnings += w + "\n";
  INFO(warnings);
  CHECK(warnings.find("not rendered (Penumbra's materials are diffuse): Ks, Ns") !=
        std::string::npos);
  CHECK(warnings.find("map_Kd") != std::string::npos);

  // Rendered as a bare mesh, each half shows its Kd: the ratio of red to green channels of a
  // pixel is the ratio of the Kd's, where both squares get the same light.
  SceneLoadOptions options;
  options.up = UpAxis::z;       // the squares face +z: up is z, and the camera looks down on them
  options.sky = Vec3{0, 0, 0};  // the rig's light alone: its colour is (1, 0.96, 0.9)
  const Scene scene = load_scene(dir.file("two.obj"), options);
  int parts = 0;
  for (const SceneMesh& sm : scene.meshes) {
    if (sm.name.find("(red)") != std::string::npos) {
      ++parts;
      CHECK(scene.materials[sm.material].albedo.x == Approx(0.9f));
    }
    if (sm.name.find("(green)") != std::string::npos) {
      ++parts;
      CHECK(scene.materials[sm.material].albedo.y == Approx(0.7f));
    }
  }
  CHECK(parts == 2);
  CHECK(std::find(scene.warnings.begin(), scene.warnings.end(), report.warnings.front()) !=
        scene.warnings.end());
  const Image img = render(scene, test::brute_params(64, 48, 4)).image;
  const auto &R = img.at("R").values, &G = img.at("G").values;
  int red = 0, green = 0;
  for (size_t i = 0; i < R.size(); ++i) {
    if (!(R[i] + G[i] > 1e-3f)) continue;
    const float ratio = R[i] / (G[i] + 1e-9f);
    // Red Kd: R/G = 9 (times the light's 1/0.96); green: 1/7 (the same); the grey ground: 1.
    red += std::fabs(ratio - 9.0f / 0.96f) < 0.01f;
    green += std::fabs(ratio - 1.0f / 7.0f / 0.96f) < 0.001f;
  }
  INFO(red << " red pixels, " << green << " green");
  CHECK(red > 60);  // each square covers about 90 of the 64x48 pixels
  CHECK(green > 60);
}
