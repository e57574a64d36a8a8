// The geometry stage on real meshes: counts, normals, every format's round trip, bad files.

#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>

#include "penumbra/error.h"
#include "penumbra/mesh_io.h"
#include "test_util.h"

using namespace penumbra;
using penumbra::test::data_path;
using penumbra::test::ScratchDir;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string error_of(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("real meshes load with the counts OpenMesh reads", "[mesh]") {
  struct Expect {
    const char* file;
    size_t vertices, triangles;
    bool normals;
  };
  // From ../shared/data/meshes/README.md (counts as OpenMesh 9.0 reads them).
  const Expect meshes[] = {{"meshes/bunny.obj", 1839, 3674, false},
                           {"meshes/teapot.obj", 3644, 6320, false},
                           {"meshes/dragon_vrip_res4.ply", 8517, 11102, false}};
  for (const Expect& e : meshes) {
    MeshFileReport report;
    TriangleMesh m = read_mesh(data_path(e.file), {}, &report);
    INFO(e.file);
    CHECK(m.vertex_count() == e.vertices);
    CHECK(m.triangle_count() == e.triangles);
    CHECK(report.normals_from_file == e.normals);
    REQUIRE(m.normals.size() == m.vertex_count());
    for (Vec3 n : m.normals) REQUIRE(length(n) == Approx(1).margin(1e-4));
    for (const auto& t : m.triangles)
      for (uint32_t v : t) REQUIRE(v < m.vertex_count());
  }
}

TEST_CASE("computed normals point outward on a closed mesh", "[mesh]") {
  // A tetrahedron wound counter-clockwise seen from outside.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  auto normals = compute_vertex_normals(m);
  Vec3 centre{0.25f, 0.25f, 0.25f};
  for (size_t i = 0; i < 4; ++i) CHECK(dot(normals[i], m.positions[i] - centre) > 0);
}

TEST_CASE("every format round-trips a real mesh", "[mesh]") {
  ScratchDir dir;
  const TriangleMesh original = read_mesh(data_path("meshes/teapot.obj"));
  const Bounds3 b0 = original.bounds();
  struct Format {
    const char* name;
    bool binary;
    bool keeps_order;    // STL stores triangle soup: vertices come back merged, reordered
    bool keeps_normals;  // STL stores only face normals
  };
  const Format formats[] = {{"obj", false, true, true}, {"ply", false, true, true},
                            {"ply", true, true, true},  {"off", false, true, true},
                            {"om", true, true, true},   {"stl", false, false, false},
                            {"stl", true, false, false}};
  for (const Format& f : formats) {
    const std::string path =
        dir.file(std::string("copy_") + (f.binary ? "bin." : "ascii.") + f.name);
    INFO(path);
    write_mesh(original, path, {f.binary, true});
    MeshFileReport report;
    TriangleMesh back = read_mesh(path, {}, &report);
    CHECK(back.triangle_count() == original.triangle_count());
    if (f.keeps_order)
      CHECK(back.vertex_count() == original.vertex_count());
    else  // the teapot has coincident vertices along its seams; STL readers merge them
      CHECK(back.vertex_count() <= original.vertex_count());
    const Bounds3 b1 = back.bounds();
    CHECK(length(b1.lo - b0.lo) < 1e-4f);
    CHECK(length(b1.hi - b0.hi) < 1e-4f);
    if (f.keeps_order && back.vertex_count() == original.vertex_count()) {
      float worst = 0;
      for (size_t i = 0; i < original.vertex_count(); ++i)
        worst = std::max(worst, length(back.positions[i] - original.positions[i]));
      CHECK(worst < 1e-4f);
    }
    CHECK(report.normals_from_file == f.keeps_normals);
    if (f.keeps_normals && back.vertex_count() == original.vertex_count()) {
      float worst = 0;
      for (size_t i = 0; i < original.vertex_count(); ++i)
        worst = std::max(worst, length(back.normals[i] - original.normals[i]));
      CHECK(worst < 1e-3f);
    }
  }
}

TEST_CASE("bad mesh files give an error that names the file", "[mesh][errors]") {
  ScratchDir dir;
  SECTION("missing") {
    CHECK_THAT(error_of(dir.file("nope.obj")),
               Catch::Contains("nope.obj") && Catch::Contains("no such file"));
  }
  SECTION("unknown extension") {
    write_text(dir.file("a.xyz"), "1 2 3\n");
    CHECK_THAT(error_of(dir.file("a.xyz")),
               Catch::Contains("a.xyz") && Catch::Contains("unknown mesh format"));
  }
  SECTION("empty file") {
    write_text(dir.file("empty.off"), "");
    CHECK_THAT(error_of(dir.file("empty.off")),
               Catch::Contains("empty.off") && Catch::Contains("empty"));
  }
  SECTION("vertices but no faces") {
    write_text(dir.file("nofaces.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    CHECK_THAT(error_of(dir.file("nofaces.obj")),
               Catch::Contains("nofaces.obj") && Catch::Contains("no faces"));
  }
  SECTION("non-finite coordinate") {
    write_text(dir.file("nan.obj"), "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    CHECK_THAT(error_of(dir.file("nan.obj")), Catch::Contains("nan.obj"));
  }
  SECTION("OBJ face index out of range is not silently dropped") {
    write_text(dir.file("range.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 99\n");
    CHECK_THAT(error_of(dir.file("range.obj")),
               Catch::Contains("range.obj") && Catch::Contains("declares 2 faces"));
  }
  SECTION("PLY face naming a missing vertex") {
    write_text(dir.file("range.ply"),
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
               "y\nproperty float z\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
               "0\n0 1 0\n3 0 1 99\n");
    CHECK_THAT(error_of(dir.file("range.ply")), Catch::Contains("range.ply"));
  }
  SECTION("PLY header declaring far more than the file holds fails before allocating") {
    write_text(
        dir.file("huge.ply"),
        "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
        "vertex_indices\n"
        "end_header\n");
    CHECK_THAT(error_of(dir.file("huge.ply")),
               Catch::Contains("huge.ply") && Catch::Contains("more than the file"));
  }
  SECTION("OFF header declaring billions of vertices") {
    write_text(dir.file("huge.off"), "OFF\n3000000000 1 0\n0 0 0\n");
    CHECK_THAT(error_of(dir.file("huge.off")),
               Catch::Contains("huge.off") && Catch::Contains("more than the file"));
  }
  SECTION("binary STL whose count does not match its size") {
    std::string stl(84, '\0');
    uint32_t n = 4000000000u;
    std::memcpy(&stl[80], &n, 4);
    stl += std::string(50, '\0');
    write_text(dir.file("bad.stl"), stl);
    CHECK_THAT(error_of(dir.file("bad.stl")),
               Catch::Contains("bad.stl") && Catch::Contains("4000000000"));
  }
}

TEST_CASE("a failed mesh write leaves an existing file untouched", "[mesh][errors]") {
  ScratchDir dir;
  const std::string path = dir.file("keep.obj");
  write_text(path, "original");
  TriangleMesh bad;
  bad.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  bad.triangles = {{0, 1, 7}};
  CHECK_THROWS_AS(write_mesh(bad, path), Error);
  std::ifstream in(path);
  std::string contents((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(contents == "original");
  size_t files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  CHECK(files == 1);  // no temporary left behind
}
