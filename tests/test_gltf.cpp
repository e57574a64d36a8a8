// glTF 2.0 input: a file Blender wrote renders with its camera and materials, converts to the
// other formats keeping its counts, and a malformed or hostile file is refused, naming it.

#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <fstream>

#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/mesh_io.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;

namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A one-triangle glTF whose buffer is `uri` (its bytes written unless `write_buffer` is false),
// with `accessor_count` positions claimed.
std::string triangle_gltf(const test::ScratchDir& dir, const std::string& uri, int accessor_count,
                          bool write_buffer = true) {
  if (write_buffer) {
    std::ofstream bin(dir.file(uri), std::ios::binary);
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    bin.write(reinterpret_cast<const char*>(p), sizeof p);
  }
  const std::string path = dir.file("t.gltf");
  std::ofstream(path) << R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "buffers": [{"uri": ")"
                      << uri << R"(", "byteLength": 36}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": )"
                      << accessor_count << R"(, "type": "VEC3"}]})";
  return path;
}

}  // namespace

TEST_CASE("a glTF Blender wrote renders with its camera and materials, and converts",
          "[mesh][gltf]") {
  for (const char* name : {"meshes/blender_scene.gltf", "meshes/blender_scene.glb"}) {
    INFO(name);
    MeshFileReport report;
    const PolygonMesh poly = read_polygon_mesh(test::data_path(name), &report);
    CHECK(poly.vertex_count() == 175);
    CHECK(poly.face_count() == 236);
    REQUIRE(poly.materials.size() == 2);
    CHECK(poly.materials[1].name == "Red");
    CHECK(poly.materials[1].diffuse.x > 0.7f);
    CHECK(report.normals == NormalSource::file_vertices);
    REQUIRE(report.camera);
    // Blender's default camera: at (7.36, 4.96, 6.93) in glTF's y-up frame, looking at the
    // origin region, 1920x1080.
    CHECK(report.camera->position.x == Approx(7.3589).margin(1e-3));
    CHECK(report.camera->position.y == Approx(4.9583).margin(1e-3));
    CHECK(report.camera->position.z == Approx(6.9258).margin(1e-3));
    CHECK(double(report.camera->width) / report.camera->height == Approx(16.0 / 9).epsilon(0.01));
    bool lights_said = false;
    for (const std::string& w : report.warnings)
      lights_said |= w.find("KHR_lights_punctual") != std::string::npos;
    CHECK(lights_said);
  }

  // Rendered as a bare mesh: the file's camera frames it (16:9) and the sphere is red.
  SceneLoadOptions options;
  options.sky = Vec3{0, 0, 0};
  const Scene scene = load_scene(test::data_path("meshes/blender_scene.gltf"), options);
  CHECK(scene.camera.position.x == Approx(7.3589).margin(1e-3));
  CHECK(std::find(scene.files.begin(), scene.files.end(),
                  test::data_path("meshes/blender_scene.bin")) != scene.files.end());
  const Image img = render(scene, test::brute_params(96, 54, 4)).image;
  CHECK(img.height == 54);
  const auto &R = img.at("R").values, &G = img.at("G").values;
  int red = 0;
  for (size_t i = 0; i < R.size(); ++i)
    red += R[i] > 0.01f && R[i] > 10 * G[i];  // Kd 0.8, 0.05: R/G = 16 under a warm light
  CHECK(red > 100);

  // Converted to OBJ and PLY and read back: the same counts.
  test::ScratchDir dir;
  for (const char* ext : {"obj", "ply"}) {
    INFO(ext);
    const std::string out = dir.file(std::string("scene.") + ext);
    write_mesh(read_polygon_mesh(test::data_path("meshes/blender_scene.glb")), out);
    const PolygonMesh back = read_polygon_mesh(out);
    CHECK(back.vertex_count() == 175);
    CHECK(back.face_count() == 236);
  }
}

TEST_CASE("a malformed or hostile glTF is refused, naming the file and the element",
          "[mesh][gltf][errors]") {
  test::ScratchDir dir;
  // Well-formed, as a baseline.
  CHECK(read_polygon_mesh(triangle_gltf(dir, "ok.bin", 3)).face_count() == 1);
  // An accessor claiming more elements than its buffer holds.
  std::string m = message_of([&] { read_polygon_mesh(triangle_gltf(dir, "ok.bin", 1000)); });
  CHECK(m.find("t.gltf") != std::string::npos);
  CHECK(m.find("accessor 0") != std::string::npos);
  // A missing buffer.
  m = message_of([&] { read_polygon_mesh(triangle_gltf(dir, "missing.bin", 3, false)); });
  CHECK(m.find("t.gltf") != std::string::npos);
  CHECK(m.find("missing.bin") != std::string::npos);
  // A buffer that is a FIFO nobody writes: refused at once, not waited on.
  REQUIRE(mkfifo(dir.file("fifo.bin").c_str(), 0600) == 0);
  m = message_of([&] { read_polygon_mesh(triangle_gltf(dir, "fifo.bin", 3, false)); });
  CHECK(m.find("fifo.bin") != std::string::npos);
  // Not JSON at all.
  std::ofstream(dir.file("junk.gltf")) << "{ not json";
  m = message_of([&] { read_polygon_mesh(dir.file("junk.gltf")); });
  CHECK(m.find("junk.gltf") != std::string::npos);
  // glTF is read, not written.
  CHECK_THROWS(write_mesh(read_polygon_mesh(triangle_gltf(dir, "ok.bin", 3)), dir.file("x.gltf")));
}

TEST_CASE("a textured glTF from Blender shows its texture, embedded in a .glb or beside a .gltf",
          "[mesh][gltf][color]") {
  color::register_image_readers();
  test::ScratchDir dir;
  for (const char* file : {"blender_textured.glb", "blender_textured.gltf"}) {
    INFO(file);
    // Seen from above under a light above: the plane fills the middle of the image.
    const std::string scene = dir.file("textured.json");
    std::ofstream(scene) << R"({
      "camera": {"position": [0, 4, 0.01], "look_at": [0, 0.5, 0], "fov": 40,
                 "resolution": [64, 64]},
      "meshes": [{"file": ")"
                         << test::data_path(std::string("meshes/") + file) << R"("}],
      "lights": [{"type": "rect", "corner": [-1, 4, -1], "edge_u": [2, 0, 0],
                  "edge_v": [0, 0, 2], "radiance": [5, 5, 5]}],
      "integrator": {"type": "brute", "light_samples": 4, "seed": 1}})";
    const Scene loaded = load_scene(scene);
    for (const std::string& w : loaded.warnings) CHECK(w.find("texture") == std::string::npos);
    const Image img = render(loaded, test::brute_params(64, 64, 4)).image;
    const auto &R = img.at("R").values, &G = img.at("G").values, &B = img.at("B").values;
    // The image's left and right quarters of the plane: red and green (x runs along +x). The
    // material is glTF's dielectric (F0 0.04, roughness 0.5): its highlight is grey, and what
    // is above blue is the texture's.
    int red = 0, green = 0;
    for (int y = 24; y < 40; ++y)
      for (int x : {14, 16, 47, 49}) {
        const size_t i = size_t(y * 64 + x);
        const float r = R[i] - B[i], g = G[i] - B[i];
        red += r > 0.01f && r > 20 * std::fabs(g);
        green += g > 0.01f && g > 20 * std::fabs(r);
      }
    CHECK(red == 32);
    CHECK(green == 32);
  }
}
