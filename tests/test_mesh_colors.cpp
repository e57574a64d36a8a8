// Colours a mesh file carries reach the picture: vertex colours (PLY, OFF, OM) tint the
// material's albedo, decoded from sRGB; convert keeps them.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "penumbra/color/image_io.h"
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
  std::ofstream(dir.file("two.mtl"))
      << "newmtl red\nKd 0.9 0.1 0.05\nKs 0.5 0.5 0.5\nNs 200\nTf 1 1 1\n"
         "newmtl green\nKd 0.1 0.7 0.2\nmap_Kd -s 1 1 1 wood.png\n";
  std::ofstream(dir.file("two.obj"))
      << "mtllib two.mtl\nv -1 -1 0\nv 0 -1 0\nv 0 1 0\nv -1 1 0\nv 1 -1 0\nv 1 1 0\n"
         "usemtl red\nf 1 2 3 4\nusemtl green\nf 2 5 6 3\n";
  MeshFileReport report;
  const TriangleMesh m = read_mesh(dir.file("two.obj"), {}, &report);
  REQUIRE(m.materials.size() == 2);
  CHECK(m.materials[0].name == "red");
  CHECK(m.materials[1].diffuse_map == dir.file("wood.png"));  // from the .mtl's folder
  REQUIRE(m.triangle_materials.size() == 4);
  CHECK(m.triangle_materials[0] == 0);
  CHECK(m.triangle_materials[3] == 1);
  std::string warnings;
  for (const std::string& w : report.warnings) warnings += w + "\n";
  INFO(warnings);
  CHECK(warnings.find("not rendered (Penumbra's materials are diffuse, glossy and mirror): Tf") !=
        std::string::npos);
  // Ks and Ns are the lobe, as Blender writes them: F0 = 0.08 Ks, roughness 1 - sqrt(Ns) / 30.
  CHECK(m.materials[0].has_specular);
  CHECK(m.materials[0].specular == Approx(0.04));
  CHECK(m.materials[0].roughness == Approx(1 - std::sqrt(200.0) / 30));
  CHECK_FALSE(m.materials[1].has_specular);

  // Rendered as a bare mesh, each half shows its Kd: the ratio of red to green channels of a
  // pixel is the ratio of the Kd's, where both squares get the same light.
  SceneLoadOptions options;
  options.up = UpAxis::z;       // the squares face +z: up is z, and the camera looks down on them
  options.sky = Vec3{0, 0, 0};  // the rig's light alone: its colour is (1, 0.96, 0.9)
  Scene scene = load_scene(dir.file("two.obj"), options);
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
  // The green material's texture cannot be used: the squares have no texture coordinates.
  bool said = false;
  for (const std::string& w : scene.warnings)
    said |= w.find("has a texture but the mesh has no texture coordinates") != std::string::npos;
  CHECK(said);
  CHECK(std::find(scene.warnings.begin(), scene.warnings.end(), report.warnings.front()) !=
        scene.warnings.end());
  // The colours alone: the red one's white highlight aside.
  for (Material& material : scene.materials) material.specular = 0;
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

TEST_CASE("a texture multiplies the albedo: map_Kd, a glTF's baseColorTexture, albedo_map",
          "[mesh][color]") {
  color::register_image_readers();
  test::ScratchDir dir;
  // An 8x1 PNG, red on the left half, green on the right (sRGB 255 and 0: linear 1 and 0).
  std::vector<uint8_t> rgba;
  for (int x = 0; x < 8; ++x)
    rgba.insert(rgba.end(), {uint8_t(x < 4 ? 255 : 0), uint8_t(x < 4 ? 0 : 255), 0, 255});
  color::write_png(dir.file("rg.png"), 8, 1, rgba);
  // The same square three ways: an OBJ whose .mtl names the PNG, a glTF whose material's base
  // colour texture is it, and a JSON scene's quad whose material's albedo_map is it.
  std::ofstream(dir.file("sq.mtl")) << "newmtl tex\nKd 0.8 0.8 0.8\nmap_Kd rg.png\n";
  std::ofstream(dir.file("sq.obj")) << "mtllib sq.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                       "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl tex\n"
                                       "f 1/1 2/2 3/3 4/4\n";
  {
    // glTF: positions and texture coordinates (glTF's v runs down the image) in one buffer.
    const float data[20] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0, 0, 1, 1, 1, 1, 0, 0, 0};
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    std::ofstream bin(dir.file("sq.bin"), std::ios::binary);
    bin.write(reinterpret_cast<const char*>(data), sizeof data);
    bin.write(reinterpret_cast<const char*>(idx), sizeof idx);
    std::ofstream(dir.file("sq.gltf"))
        << R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
      "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2,
                                  "material": 0}]}],
      "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1],
                                              "baseColorTexture": {"index": 0}}}],
      "textures": [{"source": 0}], "images": [{"uri": "rg.png"}],
      "buffers": [{"uri": "sq.bin", "byteLength": 92}],
      "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                      {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                    {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}]})";
  }
  for (const char* mesh : {"sq.obj", "sq.gltf", "quad"}) {
    INFO(mesh);
    const std::string scene = dir.file("tex.json");
    const std::string geometry =
        std::string(mesh) == "quad"
            ? R"("quad": {"corner": [-1, -1, 0], "edge_u": [2, 0, 0], "edge_v": [0, 2, 0]},
                 "material": "tex")"
            : R"("file": ")" + std::string(mesh) + R"(")";
    std::ofstream(scene) << R"({
      "camera": {"position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 30, "resolution": [32, 32]},
      "materials": {"tex": {"albedo": [0.8, 0.8, 0.8], "albedo_map": "rg.png"}},
      "meshes": [{)" << geometry
                         << R"(}],
      "lights": [{"type": "rect", "corner": [-1, -1, 3], "edge_u": [0, 2, 0], "edge_v": [2, 0, 0],
                  "radiance": [5, 5, 5]}],
      "integrator": {"type": "brute", "light_samples": 4, "seed": 1}})";
    const Image img = render(load_scene(scene), test::brute_params(32, 32, 4)).image;
    const auto &R = img.at("R").values, &G = img.at("G").values;
    // Columns well inside each half: red on the left, green on the right.
    int red = 0, green = 0, lit = 0;
    for (int y = 10; y < 22; ++y)
      for (int x : {11, 12, 19, 20}) {
        const size_t i = size_t(y * 32 + x);
        lit += R[i] + G[i] > 1e-3f;
        if (x < 16) red += R[i] > 20 * G[i];
        if (x > 16) green += G[i] > 20 * R[i];
      }
    CHECK(lit == 48);
    CHECK(red == 24);
    CHECK(green == 24);
  }
}
