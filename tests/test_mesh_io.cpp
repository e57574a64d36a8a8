// The geometry stage on real meshes: counts, normals, every format's round trip, bad files.

#include <catch2/catch.hpp>

#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <cstring>
#include <fstream>
#include <memory_resource>

#include "geometry/mesh_transfer.h"
#include "penumbra/error.h"
#include "penumbra/mesh_analysis.h"
#include "penumbra/mesh_io.h"
#include "penumbra/text.h"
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
  // The files' own counts: the dragon's PLY header declares 5205 vertices. (OpenMesh's half-edge
  // mesh makes it 8517: it gives each non-manifold face vertices of its own. The renderer reads
  // through flat arrays, which keep the file's.) The renderer leaves out the dragon's 502 faces
  // that repeat earlier ones (duplicate_faces.h); info and convert keep all 11,102.
  const Expect meshes[] = {{"meshes/bunny.obj", 1839, 3674, false},
                           {"meshes/teapot.obj", 3644, 6320, false},
                           {"meshes/dragon_vrip_res4.ply", 5205, 11102 - 502, false}};
  for (const Expect& e : meshes) {
    MeshFileReport report;
    TriangleMesh m = read_mesh(data_path(e.file), {}, &report);
    INFO(e.file);
    CHECK(m.vertex_count() == e.vertices);
    CHECK(m.triangle_count() == e.triangles);
    CHECK(report.normals_from_file == e.normals);
    // Where the time went: the helper's parse, and its start and arrays coming back.
    CHECK(report.times.parse > 0);
    CHECK(report.times.transfer > 0);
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
    CHECK_THAT(error_of(dir.file("nan.obj")),
               Catch::Contains("nan.obj: line 2: vertex coordinate is not a finite number"));
  }
  SECTION("OBJ face index out of range is not silently dropped") {
    write_text(dir.file("range.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 99\n");
    CHECK_THAT(error_of(dir.file("range.obj")),
               Catch::Contains("range.obj") && Catch::Contains("declares 2 faces") &&
                   Catch::Contains("face 2 (line 5) indexes vertex 99 of 3"));
  }
  SECTION("PLY face naming a missing vertex") {
    write_text(dir.file("range.ply"),
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
               "y\nproperty float z\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
               "0\n0 1 0\n3 0 1 99\n");
    CHECK_THAT(error_of(dir.file("range.ply")),
               Catch::Contains("range.ply") && Catch::Contains("face 1 indexes vertex 100 of 3"));
  }
  SECTION("a degenerate face (a vertex used twice) is skipped and said, not an error") {
    write_text(dir.file("twice.off"), "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 1\n");
    MeshFileReport report;
    const PolygonMesh mesh = read_polygon_mesh(dir.file("twice.off"), &report);
    CHECK(mesh.face_count() == 1);
    CHECK(report.skipped_faces == 1);
    REQUIRE(report.warnings.size() == 1);
    CHECK_THAT(report.warnings[0],
               Catch::Contains("twice.off") && Catch::Contains("face 2 uses vertex 2 twice"));
  }
  SECTION("a reader that crashes (OpenMesh's OM reader asserts) is an error, not a crash") {
    CHECK_THAT(error_of(PENUMBRA_TEST_DATA_DIR "/../tests/fuzz/regressions/mesh_om/"
                                               "openmesh-assert-vertex-dimensions.om"),
               Catch::Contains("reader crashed"));
  }
  SECTION("an ascii body with a token OpenMesh would hang on") {
    write_text(dir.file("hang.off"), "OFF\n4 1 0\n0 0 0\n1 1 0\n0 0 x\n0 1 0\n3 0 1 2\n");
    CHECK_THAT(error_of(dir.file("hang.off")), Catch::Contains("vertex 3: not a number: 'x'"));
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

TEST_CASE("every format pair converts a real mesh keeping counts and positions",
          "[mesh][convert]") {
  ScratchDir dir;
  const PolygonMesh bunny = read_polygon_mesh(data_path("meshes/bunny.obj"));
  const char* formats[] = {"obj", "ply", "off", "stl", "om"};
  for (const char* from : formats) {
    const std::string source = dir.file(std::string("source.") + from);
    write_mesh(bunny, source, {true, true});
    const PolygonMesh a = read_polygon_mesh(source);
    for (const char* to : formats) {
      for (bool binary : {false, true}) {
        if (!binary && !mesh_format_has_encodings(to)) continue;
        const std::string target =
            dir.file(std::string("from_") + from + (binary ? "_bin." : "_ascii.") + to);
        INFO(source << " -> " << target);
        write_mesh(a, target, {binary, true});
        MeshFileReport report;
        const PolygonMesh b = read_polygon_mesh(target, &report);
        CHECK(report.format == to);
        CHECK(b.face_count() == bunny.face_count());
        // The bunny has no coincident vertices, so even STL's triangle soup comes back whole.
        REQUIRE(b.vertex_count() == bunny.vertex_count());
        const bool soup = std::string(from) == "stl" || std::string(to) == "stl";
        const Bounds3 b0 = bunny.bounds(), b1 = b.bounds();
        CHECK(length(b1.lo - b0.lo) < 1e-5f);
        CHECK(length(b1.hi - b0.hi) < 1e-5f);
        if (!soup) {  // STL readers renumber vertices; the others keep the order
          float worst = 0;
          for (size_t i = 0; i < bunny.vertex_count(); ++i)
            worst = std::max(worst, length(b.positions[i] - bunny.positions[i]));
          CHECK(worst < 1e-4f);  // ascii writers print about 6 significant digits
          CHECK(
              std::equal(b.face_indices.begin(), b.face_indices.end(), bunny.face_indices.begin()));
        }
        CHECK(report.normals_from_file == (!soup && !bunny.normals.empty()));
      }
    }
  }
}

namespace {
// A 3x2 grid of quads and one pentagon: polygons that the writers must keep.
PolygonMesh polygon_mesh() {
  PolygonMesh m;
  for (int y = 0; y <= 2; ++y)
    for (int x = 0; x <= 3; ++x) m.positions.push_back({float(x), float(y), 0});
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      const uint32_t v = uint32_t(y * 4 + x), q[4] = {v, v + 1, v + 5, v + 4};
      m.add_face(q, 4);
    }
  m.positions.push_back({4, 0.5f, 0});
  m.positions.push_back({4.2f, 1.5f, 0});
  const uint32_t pentagon[5] = {3, 12, 13, 11, 7};
  m.add_face(pentagon, 5);
  return m;
}
}  // namespace

TEST_CASE("polygons survive conversion; STL triangulates them", "[mesh][convert]") {
  ScratchDir dir;
  const PolygonMesh m = polygon_mesh();
  for (const char* to : {"obj", "ply", "off", "om", "stl"}) {
    const std::string path = dir.file(std::string("poly.") + to);
    INFO(path);
    write_mesh(m, path);
    const PolygonMesh back = read_polygon_mesh(path);
    if (std::string(to) == "stl") {
      CHECK(back.is_triangles());
      CHECK(back.face_count() == 6 * 2 + 3);
    } else {
      CHECK(back.face_count() == m.face_count());
      CHECK(back.face_size(6) == 5);
      CHECK(back.face_indices == m.face_indices);
    }
    CHECK(triangulate(back).triangle_count() == 15);
  }
}

TEST_CASE("a non-manifold mesh converts without losing faces", "[mesh][convert]") {
  ScratchDir dir;
  // Three triangles on one edge (a fin), and a bow tie meeting at one vertex.
  const std::string path = dir.file("fin.obj");
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                         "v 2 0 0\nv 2 1 0\nv 3 0 0\nv 3 1 0\n"
                         "f 1 2 3\nf 2 1 4\nf 1 2 5\nf 2 6 7\nf 2 8 9\n";
  const PolygonMesh fin = read_polygon_mesh(path);
  REQUIRE(fin.face_count() == 5);
  for (const char* to : {"obj", "ply", "off", "om", "stl"}) {
    const std::string out = dir.file(std::string("fin_out.") + to);
    INFO(out);
    write_mesh(fin, out);
    CHECK(read_polygon_mesh(out).face_count() == 5);
  }
}

TEST_CASE("mesh analysis counts boundaries, non-manifold parts and degenerate faces",
          "[mesh][info]") {
  // A closed cube of quads.
  PolygonMesh cube;
  for (int i = 0; i < 8; ++i)
    cube.positions.push_back({float(i & 1), float((i >> 1) & 1), float(i >> 2)});
  const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) cube.add_face(f, 4);
  MeshAnalysis a = analyze_mesh(cube);
  CHECK(a.vertices == 8);
  CHECK(a.faces == 6);
  CHECK(a.triangles == 12);
  CHECK(a.max_face_size == 4);
  CHECK(a.edges == 12);
  CHECK(a.boundary_edges == 0);
  CHECK(a.non_manifold_edges == 0);
  CHECK(a.non_manifold_vertices == 0);
  CHECK(a.degenerate_faces == 0);
  CHECK(a.surface_area == Approx(6.0));

  SECTION("an open box has a boundary of four edges") {
    PolygonMesh open;
    open.positions = cube.positions;
    for (int f = 0; f < 5; ++f) open.add_face(faces[f], 4);
    a = analyze_mesh(open);
    CHECK(a.boundary_edges == 4);
    CHECK(a.non_manifold_vertices == 0);
  }
  SECTION("a fin and a bow tie are non-manifold; a repeated vertex is degenerate") {
    PolygonMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {2, 0, 0}, {2, 1, 0},
                   {3, 0, 0}, {3, 1, 0}, {5, 5, 5}, {6, 6, 6},  {7, 7, 7}, {9, 9, 9}};
    // The last face is a sliver of zero area; vertex 12 is used by none.
    const uint32_t t[6][3] = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {1, 5, 6}, {5, 7, 8}, {9, 10, 11}};
    for (const auto& f : t) m.add_face(f, 3);
    a = analyze_mesh(m);
    CHECK(a.non_manifold_edges == 1);     // edge 0-1 has three faces
    CHECK(a.non_manifold_vertices >= 3);  // 0 and 1 on the fin, 5 the bow tie's knot
    CHECK(a.degenerate_faces == 1);
    CHECK(a.unused_vertices == 1);
  }
}

TEST_CASE("texture coordinates and colours survive every format that holds them", "[mesh][io]") {
  penumbra::test::ScratchDir dir;
  PolygonMesh quad;
  quad.positions = {{0, 0, 0}, {1.000001f, 0, 0}, {1, 1e-7f, 0}, {0, 1, 0.333333343f}};
  quad.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0.123456791f, 1}};
  quad.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  const uint32_t face[4] = {0, 1, 2, 3};
  quad.add_face(face, 4);
  for (const char* name : {"q.obj", "q.ply", "q-ascii.ply", "q.off", "q.om", "q.stl"}) {
    INFO(name);
    const std::string path = dir.file(name), format = file_extension(path);
    MeshWriteOptions options;
    options.binary = std::string(name) != "q-ascii.ply";
    MeshWriteReport written;
    write_mesh(quad, path, options, &written);
    const PolygonMesh back = read_polygon_mesh(path);
    // Coordinates round-trip exactly, ascii included (9 significant digits).
    if (format != "stl")
      for (size_t v = 0; v < 4; ++v) CHECK(back.positions[v] == quad.positions[v]);
    if (mesh_format_has_texcoords(format)) {
      REQUIRE(back.texcoords.size() == 4);
      for (size_t v = 0; v < 4; ++v) {
        CHECK(back.texcoords[v].u == quad.texcoords[v].u);
        CHECK(back.texcoords[v].v == quad.texcoords[v].v);
      }
    } else {
      CHECK(back.texcoords.empty());
    }
    if (mesh_format_has_colors(format)) {
      REQUIRE(back.colors.size() == 4);
      for (size_t v = 0; v < 4; ++v) CHECK(back.colors[v] == quad.colors[v]);
    }
    const size_t lost =
        size_t(!mesh_format_has_texcoords(format)) + size_t(!mesh_format_has_colors(format));
    CHECK(written.lost.size() == lost);
    CHECK(written.faces == (format == "stl" ? 2u : 1u));
    CHECK(written.vertices == (format == "stl" ? 6u : 4u));
  }
}

TEST_CASE("the reader's memory file carries arrays whole, and a damaged one is refused",
          "[mesh][io]") {
  using namespace penumbra::geometry;
  const int fd = ::memfd_create("penumbra-test", MFD_CLOEXEC);
  REQUIRE(fd >= 0);
  std::string file;  // the memory file's bytes, once written
  {
    SharedArena arena(fd, 1 << 20);
    std::pmr::vector<float> inside(&arena);  // built in the file
    for (int i = 0; i < 3000; ++i) inside.push_back(float(i) * 0.5f);
    std::pmr::vector<uint32_t> outside;  // on the heap: appended
    for (uint32_t i = 0; i < 999; ++i) outside.push_back(i * 7);
    TransferHeader header(arena);
    const uint8_t flags[2] = {1, 0};
    header.bytes(flags, 2);
    header.text("what the reader said");
    header.array(inside);
    header.array(outside);
    header.array(std::pmr::vector<float>());
    REQUIRE(header.finish());
    struct stat st {};
    REQUIRE(::fstat(fd, &st) == 0);
    file.resize(size_t(st.st_size));
    REQUIRE(::pread(fd, file.data(), file.size(), 0) == ssize_t(file.size()));
  }
  ::close(fd);
  // Read from an aligned copy, as the caller reads its mapping.
  std::vector<std::max_align_t> storage(file.size() / sizeof(std::max_align_t) + 1);
  char* data = reinterpret_cast<char*>(storage.data());
  std::memcpy(data, file.data(), file.size());

  TransferReader in(data, file.size());
  REQUIRE(in.valid());
  uint8_t flags[2];
  std::string text;
  std::vector<Vec3> points;  // 3000 floats: 1000 points
  std::vector<uint32_t> indices;
  std::vector<float> empty{1.0f};
  REQUIRE(in.bytes(flags, 2));
  REQUIRE(in.text(text));
  REQUIRE(in.array(points));
  REQUIRE(in.array(indices));
  REQUIRE(in.array(empty));
  CHECK(flags[0] == 1);
  CHECK(text == "what the reader said");
  REQUIRE(points.size() == 1000);
  CHECK(points[999].z == 2999 * 0.5f);
  CHECK(points.capacity() > points.size());  // room for Embree's last load
  REQUIRE(indices.size() == 999);
  CHECK(indices[998] == 998 * 7);
  CHECK(empty.empty());
  CHECK_FALSE(in.bytes(flags, 1));  // nothing past the header

  // Damage: the header's offset past the end, an array's offset past the header, a cut file.
  {
    std::vector<char> bad(data, data + file.size());
    const uint64_t beyond = bad.size();
    std::memcpy(bad.data() + bad.size() - 8, &beyond, 8);
    CHECK_FALSE(TransferReader(bad.data(), bad.size()).valid());
  }
  {
    uint64_t header = 0;
    std::memcpy(&header, data + file.size() - 8, 8);
    const size_t first_array = size_t(header) + 2 + 8 + text.size();  // flags, text
    const uint64_t far = header + 64;
    std::memcpy(data + first_array, &far, 8);
    TransferReader damaged(data, file.size());
    REQUIRE(damaged.bytes(flags, 2));
    REQUIRE(damaged.text(text));
    CHECK_FALSE(damaged.array(points));
  }
  CHECK_FALSE(TransferReader(data, 5).valid());
}

TEST_CASE("the ascii PLY check reads tokens across its chunks", "[mesh][io]") {
  // 20000 vertices (about 400 KB: many 64 KB chunks), then a face whose last token is not a
  // number: the check must see every token whole, wherever a chunk ends.
  penumbra::test::ScratchDir dir;
  for (const char* last : {"2", "2x"}) {
    INFO(last);
    const std::string path = dir.file("long.ply");
    {
      std::ofstream out(path);
      out << "ply\nformat ascii 1.0\nelement vertex 20000\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n";
      for (int v = 0; v < 20000; ++v) out << v * 0.001 << " " << -v * 0.0025 << " 1.2345678\n";
      out << "3 0 1 " << last << "\n";
    }
    const std::string error = error_of(path);
    if (std::string(last) == "2x")
      CHECK_THAT(error, Catch::Contains("face 1") && Catch::Contains("not a number: '2x'"));
    else
      CHECK(error.empty());
  }
}

TEST_CASE("an OBJ whose check fails while the reader runs leaves no process behind", "[mesh][io]") {
  // The OBJ check runs beside the reader process: when it fails, the reader is killed and
  // reaped before the error reaches the caller.
  penumbra::test::ScratchDir dir;
  const std::string path = dir.file("far.obj");
  {
    std::ofstream out(path);
    for (int v = 0; v < 50000; ++v) out << "v " << v << " 0 1\n";
    out << "v 1e39 0 0\nf 1 2 3\n";
  }
  CHECK_THAT(error_of(path), Catch::Contains("far.obj: line 50001") && Catch::Contains("beyond"));
  int status = 0;
  CHECK(::waitpid(-1, &status, WNOHANG) == -1);  // no child, running or finished
  CHECK(errno == ECHILD);
}
