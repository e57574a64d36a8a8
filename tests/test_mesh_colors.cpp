// Colours a mesh file carries reach the picture: vertex colours (PLY, OFF, OM) tint the
// material's albedo, decoded from sRGB; convert keeps them.

#include <catch2/catch.hpp>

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
