// Mesh file IO through OpenMesh. This is the only file that includes OpenMesh.
//
// OpenMesh quirks handled here (DESIGN.md §5): normals are read only when requested both on the
// mesh and in the read options; STL's vertex normals are faceted, so they are recomputed; the
// readers report problems only on omerr() and drop faces silently, so omerr() is captured and the
// faces read are compared with the faces the file declares.

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh kernel include
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>

#include "../core/file_extension.h"
#include "declared_counts.h"
#include "penumbra/atomic_file.h"
#include "penumbra/error.h"
#include "penumbra/mesh_io.h"

namespace penumbra {
namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

std::string require_mesh_format(const std::string& path) {
  std::string ext = file_extension(path);
  const auto& known = mesh_file_extensions();
  if (std::find(known.begin(), known.end(), ext) == known.end())
    throw InputError(path, "",
                     "unknown mesh format '." + ext + "' (known: obj, ply, off, stl, om)");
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

TriangleMesh read_mesh(const std::string& path, const MeshReadOptions& options,
                       MeshFileReport* report) {
  const std::string format = require_mesh_format(path);
  std::error_code ec;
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

  TriangleMesh mesh;
  mesh.positions.reserve(poly.n_vertices());
  for (auto v : poly.vertices()) {
    const auto& p = poly.point(v);
    Vec3 q{p[0], p[1], p[2]};
    if (!is_finite(q))
      throw InputError(path, "vertex " + std::to_string(v.idx() + 1), "non-finite coordinate");
    mesh.positions.push_back(q);
  }
  // Fan triangulation keeps every polygon's vertex order (and so its facing).
  mesh.triangles.reserve(poly.n_faces() * 2);
  for (auto f : poly.faces()) {
    uint32_t first = 0, prev = 0;
    int k = 0;
    for (auto v : poly.fv_range(f)) {
      uint32_t idx = uint32_t(v.idx());
      if (k == 0)
        first = idx;
      else if (k >= 2)
        mesh.triangles.push_back({first, prev, idx});
      prev = idx;
      ++k;
    }
  }

  const bool file_has_normals = read_options.check(OpenMesh::IO::Options::VertexNormal) &&
                                format != "stl";  // STL's vertex normals are faceted
  bool normals_ok = file_has_normals && options.use_file_normals;
  if (normals_ok) {
    mesh.normals.reserve(poly.n_vertices());
    for (auto v : poly.vertices()) {
      const auto& n = poly.normal(v);
      Vec3 m{n[0], n[1], n[2]};
      float l = length(m);
      if (!std::isfinite(l) || l < 1e-6f) {
        normals_ok = false;  // a zero or broken normal: recompute them all
        break;
      }
      mesh.normals.push_back(m / l);
    }
  }
  if (!normals_ok) mesh.normals = compute_vertex_normals(mesh);

  if (report) {
    report->format = format;
    report->file_faces = faces_read;
    report->normals_from_file = normals_ok;
  }
  return mesh;
}

void write_mesh(const TriangleMesh& mesh, const std::string& path,
                const MeshWriteOptions& options) {
  const std::string format = require_mesh_format(path);
  TriMesh tri;
  tri.request_vertex_normals();
  tri.request_face_normals();
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(mesh.positions.size());
  for (Vec3 p : mesh.positions) handles.push_back(tri.add_vertex({p.x, p.y, p.z}));
  const bool have_normals = mesh.normals.size() == mesh.positions.size();
  if (have_normals)
    for (size_t i = 0; i < handles.size(); ++i)
      tri.set_normal(handles[i], {mesh.normals[i].x, mesh.normals[i].y, mesh.normals[i].z});
  size_t rejected = 0;
  for (const auto& t : mesh.triangles) {
    if (t[0] >= handles.size() || t[1] >= handles.size() || t[2] >= handles.size())
      throw Error(path + ": triangle index out of range");
    if (tri.add_face(handles[t[0]], handles[t[1]], handles[t[2]]).is_valid()) continue;
    // A non-manifold triangle: give it its own copies of its vertices, as OpenMesh's readers
    // do, so that no face is lost.
    TriMesh::VertexHandle copies[3];
    for (int k = 0; k < 3; ++k) {
      copies[k] = tri.add_vertex(tri.point(handles[t[k]]));
      if (have_normals) tri.set_normal(copies[k], tri.normal(handles[t[k]]));
    }
    if (!tri.add_face(copies[0], copies[1], copies[2]).is_valid()) ++rejected;
  }
  if (rejected)
    throw Error(path + ": " + std::to_string(rejected) +
                " degenerate triangles (a vertex used twice) cannot be written by OpenMesh");
  tri.update_face_normals();

  OpenMesh::IO::Options write_options;
  if (options.binary || format == "om") write_options += OpenMesh::IO::Options::Binary;
  if (options.write_normals && have_normals && format != "stl")
    write_options += OpenMesh::IO::Options::VertexNormal;
  if (format == "stl") write_options += OpenMesh::IO::Options::FaceNormal;

  write_file_atomically(path, [&](const std::string& tmp) {
    std::lock_guard<std::mutex> lock(omerr_mutex);
    OmerrCapture capture;
    if (!OpenMesh::IO::write_mesh(tri, tmp, write_options))
      throw Error(path + ": cannot write " + format + " file: " + first_line(capture.text()));
  });
}

}  // namespace penumbra
