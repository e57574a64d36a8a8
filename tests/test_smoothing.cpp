// Shading normals as the files give them (smoothing.h): per-corner normals, smoothing groups,
// auto-smooth, flat; and renders of the shapes that used to come out wrong.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "penumbra/mesh_io.h"
#include "penumbra/metrics.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "penumbra/smoothing.h"
#include "test_util.h"

using namespace penumbra;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A cylinder of `segments` sides around y, radius 1, height 2: shared vertices, flat caps, a
// smooth side. `corner_normals`: written as OBJ with `f v//vn` (the side's normals radial, the
// caps' axial); else without normals, with `groups` (s 1 on the side, s 0 on the caps) or not.
std::string cylinder_obj(int segments, bool corner_normals, bool groups = false) {
  std::ostringstream o;
  for (int ring = 0; ring < 2; ++ring)
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * kPi * i / segments;
      o << "v " << std::cos(a) << " " << (ring ? 1 : -1) << " " << std::sin(a) << "\n";
    }
  if (corner_normals) {
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * kPi * i / segments;
      o << "vn " << std::cos(a) << " 0 " << std::sin(a) << "\n";
    }
    o << "vn 0 -1 0\nvn 0 1 0\n";
  }
  const auto corner = [&](int v, int n) {
    return " " + std::to_string(v + 1) + (corner_normals ? "//" + std::to_string(n + 1) : "");
  };
  if (groups) o << "s 1\n";
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    o << "f" << corner(i, i) << corner(i + segments, i) << corner(j + segments, j) << corner(j, j)
      << "\n";
  }
  if (groups) o << "s off\n";
  o << "f";
  for (int i = 0; i < segments; ++i) o << corner(i, segments);
  o << "\nf";
  for (int i = segments - 1; i >= 0; --i) o << corner(i + segments, segments + 1);
  o << "\n";
  return o.str();
}

// The same faces with every corner its own vertex carrying its normal: what a per-corner
// normal means, in a form that needs no splitting.
std::string split_vertex_obj(const std::string& obj) {
  std::vector<std::string> v, vn, out_v, out_f;
  std::istringstream in(obj);
  std::string line;
  size_t next = 0;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string key;
    l >> key;
    if (key == "v") v.push_back(line.substr(2));
    if (key == "vn") vn.push_back(line.substr(3));
    if (key != "f") continue;
    std::string face = "f", token;
    while (l >> token) {
      const size_t slash = token.find("//");
      out_v.push_back("v " + v[std::stoul(token.substr(0, slash)) - 1]);
      out_v.push_back("vn " + vn[std::stoul(token.substr(slash + 2)) - 1]);
      ++next;
      face += " " + std::to_string(next) + "//" + std::to_string(next);
    }
    out_f.push_back(face);
  }
  std::string text;
  for (const auto& s : out_v) text += s + "\n";
  for (const auto& s : out_f) text += s + "\n";
  return text;
}

std::string write(const test::ScratchDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.file(name);
  std::ofstream(path) << text;
  return path;
}

// Every triangle's corner normals against its facet normal: the smallest cosine.
float flatness(const TriangleMesh& m) {
  float worst = 1;
  for (const auto& t : m.triangles) {
    const Vec3 n = normalize(
        cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
    for (uint32_t v : t) worst = std::min(worst, dot(n, m.normals[v]));
  }
  return worst;
}

Image render_brute(const std::string& path, UpAxis up = UpAxis::y) {
  SceneLoadOptions options;
  options.up = up;
  options.sky = Vec3{0, 0, 0};
  const Scene scene = load_scene(path, options);
  return render(scene, test::brute_params(96, 72, 16)).image;
}

double relative_rms(const Image& a, const Image& b) {
  double err = 0, ref = 0;
  for (const char* c : {"R", "G", "B"}) {
    const auto &x = a.at(c).values, &y = b.at(c).values;
    for (size_t i = 0; i < x.size(); ++i) {
      err += double(x[i] - y[i]) * double(x[i] - y[i]);
      ref += double(y[i]) * double(y[i]);
    }
  }
  return std::sqrt(err / ref);
}

}  // namespace

TEST_CASE("per-corner normals render as their split-vertex equivalents", "[mesh][smoothing]") {
  // Read one normal per vertex, a cube's corner took the last face's normal (a half-dark top,
  // black sides) and a cylinder's rim took a cap's (a black band along the side).
  test::ScratchDir dir;
  std::ifstream cube_file(test::data_path("meshes/cube_blender.obj"));
  const std::string cube((std::istreambuf_iterator<char>(cube_file)), {});
  // (The Blender cube's corners name v/vt/vn: keep v and vn for the split version.)
  std::string cube_vn;
  {
    std::istringstream in(cube);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("f ", 0) == 0) {
        std::istringstream l(line.substr(2));
        std::string token, face = "f";
        while (l >> token)
          face +=
              " " + token.substr(0, token.find('/')) + "//" + token.substr(token.rfind('/') + 1);
        line = face;
      }
      cube_vn += line + "\n";
    }
  }
  const struct {
    const char* name;
    std::string obj;
    UpAxis up;
  } shapes[] = {{"cube", cube, UpAxis::z}, {"cylinder", cylinder_obj(32, true), UpAxis::y}};
  for (const auto& shape : shapes) {
    INFO(shape.name);
    const std::string shared = write(dir, std::string(shape.name) + ".obj", shape.obj);
    const std::string split =
        write(dir, std::string(shape.name) + "_split.obj",
              split_vertex_obj(shape.name == std::string("cube") ? cube_vn : shape.obj));
    MeshFileReport report;
    const TriangleMesh m = read_mesh(shared, {}, &report);
    CHECK(report.normals == NormalSource::file_corners);
    CHECK(report.split_vertices > 0);
    const double rel = relative_rms(render_brute(shared, shape.up), render_brute(split, shape.up));
    CHECK(rel < 0.01);
  }
  // The cube's faces are flat: every corner carries its own face's normal.
  CHECK(flatness(read_mesh(write(dir, "c.obj", cube))) > 0.9999f);
  CHECK(read_mesh(write(dir, "c2.obj", cube)).vertex_count() == 24);
}

TEST_CASE("auto-smooth keeps a CAD box flat and a cylinder's side round", "[mesh][smoothing]") {
  test::ScratchDir dir;
  // An ascii STL box as CAD tools write it: OpenMesh merges its corners into 8 vertices.
  std::ostringstream stl;
  stl << "solid box\n";
  const Vec3 p[8] = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0},
                     {0, 0, 1}, {2, 0, 1}, {2, 1, 1}, {0, 1, 1}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  for (const auto& q : quads)
    for (int t = 0; t < 2; ++t) {
      stl << "facet normal 0 0 0\nouter loop\n";
      for (int k : {q[0], q[1 + t], q[2 + t]})
        stl << "vertex " << p[k].x << " " << p[k].y << " " << p[k].z << "\n";
      stl << "endloop\nendfacet\n";
    }
  stl << "endsolid box\n";
  const std::string box = write(dir, "box.stl", stl.str());
  MeshFileReport report;
  const TriangleMesh flat_box = read_mesh(box, {}, &report);
  CHECK(report.normals == NormalSource::auto_smooth);
  CHECK(report.sharp_edges == 12);
  CHECK(flat_box.vertex_count() == 24);
  CHECK(flatness(flat_box) > 0.9999f);
  // --smooth-angle 180 is the old smooth-everywhere: the box's faces bend.
  MeshReadOptions smooth;
  smooth.smoothing.smooth_angle_degrees = 180;
  const TriangleMesh round_box = read_mesh(box, smooth);
  CHECK(round_box.vertex_count() == 8);
  CHECK(flatness(round_box) < 0.6f);

  // A 32-sided cylinder without normals: caps flat, side smooth (its faces meet at 11.25
  // degrees, the caps at 90).
  const TriangleMesh cylinder =
      read_mesh(write(dir, "cyl.obj", cylinder_obj(32, false)), {}, &report);
  CHECK(report.sharp_edges == 64);
  CHECK(cylinder.vertex_count() == 128);  // each rim vertex: one for the side, one for its cap
  int radial = 0;
  for (size_t v = 0; v < cylinder.vertex_count(); ++v) {
    const Vec3 p = cylinder.positions[v], n = cylinder.normals[v];
    if (std::fabs(n.y) < 1e-5f && dot(n, normalize(Vec3{p.x, 0, p.z})) > 0.9999f) ++radial;
  }
  CHECK(radial == 64);
  // --flat: every face its own normals.
  MeshReadOptions flat;
  flat.smoothing.flat = true;
  CHECK(flatness(read_mesh(write(dir, "cyl2.obj", cylinder_obj(32, true)), flat)) > 0.9999f);
}

TEST_CASE("OBJ smoothing groups decide where a mesh without normals is smooth",
          "[mesh][smoothing]") {
  test::ScratchDir dir;
  MeshFileReport report;
  // A 6-sided prism: its side faces meet at 60 degrees, which auto-smooth would keep sharp; the
  // file's `s 1` makes them smooth, `s off` keeps the caps flat.
  const TriangleMesh m =
      read_mesh(write(dir, "prism.obj", cylinder_obj(6, false, true)), {}, &report);
  CHECK(report.normals == NormalSource::smoothing_groups);
  CHECK(m.vertex_count() == 24);  // 12 side vertices, 6 for each cap
  int radial = 0;
  for (size_t v = 0; v < m.vertex_count(); ++v)
    if (dot(m.normals[v], normalize(Vec3{m.positions[v].x, 0, m.positions[v].z})) > 0.9999f)
      ++radial;
  CHECK(radial == 12);
  // Without the groups the same prism is faceted.
  const TriangleMesh faceted = read_mesh(write(dir, "prism2.obj", cylinder_obj(6, false)));
  CHECK(flatness(faceted) > 0.9999f);
}

TEST_CASE("scanned and organic meshes stay smooth: their normals are the old ones",
          "[mesh][smoothing]") {
  // Their edges bend near 30 degrees everywhere (more than 2% of them), so auto-smooth smooths
  // every edge, and the normals are the area-weighted vertex normals the renderer always used:
  // the benchmark images do not change.
  for (const char* name :
       {"meshes/bunny.obj", "meshes/dragon_vrip_res4.ply", "meshes/teapot.obj"}) {
    INFO(name);
    MeshFileReport report;
    const TriangleMesh m = read_mesh(test::data_path(name), {}, &report);
    CHECK(report.split_vertices == 0);
    const std::vector<Vec3> old = compute_vertex_normals(m);
    float worst = 1;
    for (size_t v = 0; v < m.vertex_count(); ++v)
      worst = std::min(worst, dot(old[v], m.normals[v]));
    INFO("worst cosine " << worst);
    CHECK(worst > 0.99999f);
  }
  // Given an angle, the same mesh is creased where it bends more.
  MeshReadOptions creased;
  creased.smoothing.smooth_angle_degrees = 30;
  MeshFileReport report;
  read_mesh(test::data_path("meshes/bunny.obj"), creased, &report);
  CHECK(report.sharp_edges > 0);
  CHECK(report.split_vertices > 0);
}

TEST_CASE("a face listed twice is left out, so that its vertices' normals do not cancel",
          "[mesh][smoothing]") {
  // A tent of two triangles, the first listed again with the opposite winding (a fold of zero
  // thickness, as the small dragons have 502 and 1,489 of).
  test::ScratchDir dir;
  const std::string path = write(dir, "fold.obj",
                                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.2\n"
                                 "f 1 2 3\nf 2 4 3\nf 1 3 2\n");
  MeshFileReport report;
  const TriangleMesh m = read_mesh(path, {}, &report);
  CHECK(report.duplicate_faces == 1);
  CHECK(m.triangle_count() == 2);
  REQUIRE(!report.warnings.empty());
  CHECK(report.warnings.back().find("1 faces repeat an earlier face's vertices") !=
        std::string::npos);
  // Vertex 1 belongs to the first triangle only: its normal is that triangle's (+z), not the
  // arbitrary unit vector of a cancelled sum.
  CHECK(m.normals[0].z > 0.99f);
  // info and convert keep the file's faces.
  CHECK(read_polygon_mesh(path).face_count() == 3);
}

TEST_CASE("normals a file gives its faces (OM) shade those faces flat", "[mesh][smoothing]") {
  // A cylinder whose only normals are per face: its side is faceted, as the file says (auto-
  // smooth would have rounded it), and its 64 rim vertices are split.
  MeshFileReport report;
  const TriangleMesh m = read_mesh(test::data_path("meshes/cylinder_face_normals.om"), {}, &report);
  CHECK(report.normals == NormalSource::file_corners);
  CHECK(flatness(m) > 0.9999f);
  CHECK(m.vertex_count() == 64 + 2 * 64);  // each rim vertex: two side faces and a cap
  const PolygonMesh poly = read_polygon_mesh(test::data_path("meshes/cylinder_face_normals.om"));
  CHECK(poly.corner_normals.size() == poly.face_indices.size());
}
