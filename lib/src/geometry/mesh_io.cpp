// Mesh file IO through OpenMesh. This is the only file that includes OpenMesh.
//
// OpenMesh quirks handled here (DESIGN.md §5): normals are read only when requested both on the
// mesh and in the read options; STL's vertex normals are faceted, so they are recomputed; the
// readers report problems only on omerr() and drop faces silently, so omerr() is captured and the
// faces read are compared with the faces the file declares.

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh kernel include
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>

#include "../core/file_extension.h"
#include "declared_counts.h"
#include "mesh_readers.h"
#include "penumbra/atomic_file.h"
#include "penumbra/error.h"
#include "penumbra/mesh_io.h"

namespace penumbra {
namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

std::string known_formats() {
  std::string s;
  for (const std::string& e : readable_mesh_extensions()) s += (s.empty() ? "" : ", ") + e;
  return s;
}

std::string require_mesh_format(const std::string& path) {
  std::string ext = file_extension(path);
  const auto& known = mesh_file_extensions();
  if (std::find(known.begin(), known.end(), ext) == known.end())
    throw InputError(path, "",
                     "unknown mesh format '." + ext + "' (known: " + known_formats() + ")");
  return ext;
}

// OpenMesh's error stream is global. It is redirected once, for the life of the process, into a
// buffer that each read or write clears and then inspects (connecting per call would leak:
// OpenMesh's multiplexer does not free disconnected targets). Mesh IO is serialised because of it;
// it is not on any hot path.
std::mutex omerr_mutex;

class OmerrCapture {
 public:
  OmerrCapture() {
    buffer().str("");
    buffer().clear();
  }
  std::string text() {
    omerr().flush();
    std::string s = buffer().str();
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  }

 private:
  static std::ostringstream& buffer() {
    static std::ostringstream* captured = [] {
      // OpenMesh chats on its log and output streams ("#bytes written"); a library must not.
      omlog().disable();
      omout().disable();
      // Its errors become part of our exception messages instead of going to stderr.
      omerr().disconnect(std::cerr);
      auto* b = new std::ostringstream;  // lives as long as OpenMesh's stream refers to it
      omerr().connect(*b);
      return b;
    }();
    return *captured;
  }
};

std::string first_line(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  return line.size() > 200 ? line.substr(0, 200) + "..." : line;
}

}  // namespace

const std::vector<std::string>& mesh_file_extensions() {
  static const std::vector<std::string> ext = {"obj", "ply", "off", "stl", "om"};
  return ext;
}

bool mesh_format_has_normals(const std::string& extension) {
  return extension != "stl";
}
bool mesh_format_has_polygons(const std::string& extension) {
  return extension != "stl";
}
bool mesh_format_has_encodings(const std::string& extension) {
  return extension == "ply" || extension == "stl";
}

PolygonMesh read_polygon_mesh(const std::string& path, MeshFileReport* report) {
  std::error_code ec;
  if (const MeshReader reader = geometry::registered_mesh_reader(file_extension(path))) {
    if (!std::filesystem::is_regular_file(path, ec))
      throw InputError(path, "",
                       std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
    PolygonMesh mesh = reader(path);
    geometry::check_polygon_mesh(mesh, path);
    if (report) *report = {file_extension(path), mesh.face_count(), !mesh.normals.empty()};
    return mesh;
  }
  const std::string format = require_mesh_format(path);
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "",
                     std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
  const geometry::DeclaredCounts declared = geometry::read_declared_counts(path, format);

  PolyMesh poly;
  poly.request_vertex_normals();  // asked on the mesh ...
  poly.request_face_normals();
  OpenMesh::IO::Options read_options = OpenMesh::IO::Options::VertexNormal;  // ... and here
  if (declared.binary) read_options += OpenMesh::IO::Options::Binary;

  std::string messages;
  bool ok = false;
  {
    std::lock_guard<std::mutex> lock(omerr_mutex);
    OmerrCapture capture;
    try {
      ok = OpenMesh::IO::read_mesh(poly, path, read_options);
    } catch (const std::bad_alloc&) {
      throw InputError(path, "", "not enough memory to read it (corrupt counts?)");
    } catch (const std::exception& e) {
      throw InputError(path, "", std::string("cannot read: ") + e.what());
    }
    messages = capture.text();
  }
  if (!ok)
    throw InputError(
        path, "",
        "cannot read " + format + " file" + (messages.empty() ? "" : ": " + first_line(messages)));

  const uint64_t faces_read = poly.n_faces();
  if (declared.faces && faces_read != *declared.faces) {
    std::string why = messages.empty() ? "" : " (" + first_line(messages) + ")";
    throw InputError(path, "",
                     "the file declares " + std::to_string(*declared.faces) + " faces but only " +
                         std::to_string(faces_read) + " could be read" + why);
  }
  if (poly.n_vertices() == 0) throw InputError(path, "", "mesh has no vertices");
  if (faces_read == 0) throw InputError(path, "", "mesh has no faces");

  PolygonMesh mesh;
  mesh.positions.reserve(poly.n_vertices());
  for (auto v : poly.vertices()) {
    const auto& p = poly.point(v);
    Vec3 q{p[0], p[1], p[2]};
    if (!is_finite(q))
      throw InputError(path, "vertex " + std::to_string(v.idx() + 1), "non-finite coordinate");
    mesh.positions.push_back(q);
  }
  mesh.face_offsets.reserve(poly.n_faces() + 1);
  mesh.face_indices.reserve(poly.n_faces() * 3);
  std::vector<uint32_t> face;
  for (auto f : poly.faces()) {
    face.clear();
    for (auto v : poly.fv_range(f)) face.push_back(uint32_t(v.idx()));
    mesh.add_face(face.data(), face.size());
  }

  bool normals_ok = read_options.check(OpenMesh::IO::Options::VertexNormal) &&
                    mesh_format_has_normals(format);  // STL's vertex normals are faceted
  if (normals_ok) {
    mesh.normals.reserve(poly.n_vertices());
    for (auto v : poly.vertices()) {
      const auto& n = poly.normal(v);
      Vec3 m{n[0], n[1], n[2]};
      float l = length(m);
      if (!std::isfinite(l) || l < 1e-6f) {
        normals_ok = false;  // a zero or broken normal: the file's normals are not usable
        mesh.normals.clear();
        break;
      }
      mesh.normals.push_back(m / l);
    }
  }

  if (report) {
    report->format = format;
    report->file_faces = faces_read;
    report->normals_from_file = normals_ok;
  }
  return mesh;
}

TriangleMesh read_mesh(const std::string& path, const MeshReadOptions& options,
                       MeshFileReport* report) {
  TriangleMesh mesh = triangulate(read_polygon_mesh(path, report));
  if (!options.use_file_normals || mesh.normals.empty()) {
    mesh.normals = compute_vertex_normals(mesh);
    if (report) report->normals_from_file = false;
  }
  return mesh;
}

void write_mesh(const TriangleMesh& mesh, const std::string& path,
                const MeshWriteOptions& options) {
  write_mesh(to_polygon_mesh(mesh), path, options);
}

void write_mesh(const PolygonMesh& input, const std::string& path,
                const MeshWriteOptions& options) {
  const std::string format = require_mesh_format(path);
  // STL holds triangles only; OpenMesh's STL writer would skip the other faces.
  std::optional<PolygonMesh> triangulated;
  if (!mesh_format_has_polygons(format) && !input.is_triangles())
    triangulated = to_polygon_mesh(triangulate(input));
  const PolygonMesh& mesh = triangulated ? *triangulated : input;

  PolyMesh out;
  out.request_vertex_normals();
  out.request_face_normals();
  std::vector<PolyMesh::VertexHandle> handles;
  handles.reserve(mesh.positions.size());
  for (Vec3 p : mesh.positions) handles.push_back(out.add_vertex({p.x, p.y, p.z}));
  const bool have_normals = mesh.normals.size() == mesh.positions.size();
  if (have_normals)
    for (size_t i = 0; i < handles.size(); ++i)
      out.set_normal(handles[i], {mesh.normals[i].x, mesh.normals[i].y, mesh.normals[i].z});
  size_t rejected = 0;
  std::vector<PolyMesh::VertexHandle> face;
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    face.clear();
    for (size_t k = 0; k < mesh.face_size(f); ++k) {
      const uint32_t v = mesh.face(f)[k];
      if (v >= handles.size())
        throw Error(path + ": face " + std::to_string(f + 1) + " indexes a missing vertex");
      face.push_back(handles[v]);
    }
    if (out.add_face(face).is_valid()) continue;
    // A non-manifold face: give it its own copies of its vertices, as OpenMesh's readers do,
    // so that no face is lost.
    for (auto& h : face) {
      const auto original = h;
      h = out.add_vertex(out.point(original));
      if (have_normals) out.set_normal(h, out.normal(original));
    }
    if (!out.add_face(face).is_valid()) ++rejected;
  }
  if (rejected)
    throw Error(path + ": " + std::to_string(rejected) +
                " degenerate faces (a vertex used twice) cannot be written by OpenMesh");
  out.update_face_normals();

  OpenMesh::IO::Options write_options;
  // OpenMesh would also write a binary OFF, which hardly any other program reads.
  if ((options.binary && mesh_format_has_encodings(format)) || format == "om")
    write_options += OpenMesh::IO::Options::Binary;
  if (options.write_normals && have_normals && mesh_format_has_normals(format))
    write_options += OpenMesh::IO::Options::VertexNormal;
  if (format == "stl") write_options += OpenMesh::IO::Options::FaceNormal;

  write_file_atomically(path, [&](const std::string& tmp) {
    std::lock_guard<std::mutex> lock(omerr_mutex);
    OmerrCapture capture;
    if (!OpenMesh::IO::write_mesh(out, tmp, write_options))
      throw Error(path + ": cannot write " + format + " file: " + first_line(capture.text()));
  });
}

}  // namespace penumbra
