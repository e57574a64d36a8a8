// Mesh file IO through OpenMesh (with isolated_read.cpp, where its readers run in a helper).
//
// OpenMesh quirks handled here (docs/DESIGN.md §5): normals are read only when requested both on
// the mesh and in the read options; STL's vertex normals are faceted, so they are recomputed; the
// readers report problems only on omerr() and drop faces silently, so omerr() is captured and the
// faces read are compared with the faces the file declares.

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh kernel include
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <optional>
#include <sstream>

#include "declared_counts.h"
#include "duplicate_faces.h"
#include "gltf_reader.h"
#include "isolated_read.h"
#include "mesh_readers.h"
#include "obj_corners.h"
#include "openmesh_errors.h"
#include "penumbra/atomic_file.h"
#include "penumbra/error.h"
#include "penumbra/input_file.h"
#include "penumbra/mesh_io.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"
#include "readable_copy.h"

namespace penumbra {
namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

std::string known_formats() {
  return join(readable_mesh_extensions());
}

std::string require_mesh_format(const std::string& path) {
  std::string ext = file_extension(path);
  const auto& known = mesh_file_extensions();
  if (std::find(known.begin(), known.end(), ext) == known.end())
    throw InputError(path, "",
                     "unknown mesh format '." + ext + "' (known: " + known_formats() + ")");
  return ext;
}

}  // namespace

const std::vector<std::string>& mesh_file_extensions() {
  static const std::vector<std::string> ext = {"obj", "ply", "off", "stl", "om"};
  return ext;
}

const std::vector<std::string>& read_only_mesh_extensions() {
  static const std::vector<std::string> ext = {"gltf", "glb"};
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
bool mesh_format_has_texcoords(const std::string& extension) {
  return extension != "stl";
}
bool mesh_format_has_colors(const std::string& extension) {
  return extension == "ply" || extension == "off" || extension == "om";
}

namespace {

// The file's normals, unit length, when there is one per vertex and every one is usable (a zero
// or broken normal means the file's normals are not); else none.
std::vector<Vec3> usable_normals(geometry::RawMesh& raw, const std::string& format) {
  // STL's vertex normals are faceted.
  if (!raw.has_normals || raw.normals.size() != raw.positions.size() ||
      !mesh_format_has_normals(format))
    return {};
  for (Vec3& n : raw.normals) {
    const float l = length(n);
    if (!std::isfinite(l) || l < 1e-6f) return {};
    n = n / l;
  }
  return std::move(raw.normals);
}

// What the helper gave, checked: it did not fail, read every face the file declares (but the
// degenerate ones OpenMesh drops by design: returns whether it dropped those), and its counts,
// positions and indices are sound.
bool check_read(const geometry::RawMesh& raw, const std::string& path, const std::string& format,
                const geometry::DeclaredCounts& declared, bool faces_needed) {
  if (raw.died)
    throw InputError(
        path, "",
        "OpenMesh's " + format + " reader " + raw.error + " on this file: it is malformed");
  if (raw.bad_alloc) throw InputError(path, "", "not enough memory to read it (corrupt counts?)");
  if (!raw.error.empty()) throw InputError(path, "", "cannot read: " + raw.error);
  const std::string& messages = raw.messages;
  if (!raw.ok)
    throw InputError(path, "",
                     "cannot read " + format + " file" +
                         (messages.empty() ? "" : ": " + geometry::first_line(messages)));

  const uint64_t faces_read = raw.face_count();
  // Degenerate faces (a vertex used twice) are what OpenMesh drops by design: skipped, said.
  const bool only_degenerate_dropped = declared.faces && declared.degenerate_faces > 0 &&
                                       faces_read + declared.degenerate_faces == *declared.faces;
  if (declared.faces && faces_read != *declared.faces && !only_degenerate_dropped) {
    std::string why = !declared.suspect_face.empty()
                          ? ": " + declared.suspect_face
                          : (messages.empty() ? "" : " (" + geometry::first_line(messages) + ")");
    throw InputError(path, "",
                     "the file declares " + std::to_string(*declared.faces) + " faces but only " +
                         std::to_string(faces_read) + " could be read" + why);
  }
  // Counts, finiteness and index ranges: the checks every reader gets.
  if (raw.positions.empty()) throw InputError(path, "", "mesh has no vertices");
  if (faces_read == 0 && faces_needed)
    throw InputError(path, "",
                     raw.positions.empty()
                         ? "mesh has no faces"
                         : "a point cloud (" + std::to_string(raw.positions.size()) +
                               " vertices, no faces): rendering needs faces (info and convert "
                               "read it)");
  geometry::check_vertices(raw.positions, path);
  if (!raw.triangles.empty()) {
    for (size_t f = 0; f < faces_read; ++f)
      geometry::check_face(f, raw.triangles[f].data(), 3, raw.positions.size(), path);
  } else {
    uint64_t at = 0;
    for (size_t f = 0; f < faces_read; at += raw.face_sizes[f], ++f) {
      if (at + raw.face_sizes[f] > raw.indices.size())
        throw InputError(path, "", "inconsistent faces");
      geometry::check_face(f, raw.indices.data() + at, raw.face_sizes[f], raw.positions.size(),
                           path);
    }
    if (at != raw.indices.size()) throw InputError(path, "", "inconsistent faces");
  }

  return only_degenerate_dropped;
}

// Reads `path` in the helper process with every check a file gets before and after (declared
// counts, memory, faces lost, vertex and index ranges); fills `report`, times included.
// `faces_needed`: a file without faces (a point cloud) is an error, else it is read.
geometry::RawMesh read_checked(const std::string& path, MeshFileReport& report,
                               geometry::DeclaredCounts* declared_out, bool faces_needed) {
  LoadTimes& times = report.times;
  times = {};
  Stopwatch checks;
  const std::string format = require_mesh_format(path);
  require_regular_input(path);
  // OpenMesh's OBJ reader allocates nothing by what a file declares (OBJ declares nothing), so
  // it can start before the file is checked, and the check runs beside it (on a 2.6M-triangle
  // OBJ: 0.25-0.4 s of the check hidden behind the reader's 2.5 s). PLY and OFF readers allocate by
  // their headers' counts: they start only once those are checked.
  Stopwatch helper_life;
  std::optional<geometry::IsolatedRead> early;
  if (format == "obj") {
    // Room for as many vertices and faces as the file could hold (a line is 8 bytes or more),
    // reserved in the helper's memory file, whose pages exist only once written: no growing.
    std::error_code ec;
    const uint64_t most = uint64_t(std::filesystem::file_size(path, ec)) / 8;
    early.emplace(path, geometry::ReadHints{false, ec ? 0 : most, ec ? 0 : most});
  }
  const geometry::DeclaredCounts declared = geometry::read_declared_counts(path, format);

  // What the reader's arrays, the memory file they come back in and the mesh made of them take
  // for what the file declares (up to 100 bytes a vertex with every attribute, 64 a face),
  // against what the machine has: fail before allocating.
  const double need = 100.0 * double(declared.vertices.value_or(3 * declared.faces.value_or(0))) +
                      64.0 * double(declared.faces.value_or(0));
  require_memory(need, 0.8, path, "reading it");

  // A file OpenMesh misreads goes to it as a copy without what trips it (readable_copy.h).
  struct RemovedAfter {
    std::string path;
    ~RemovedAfter() {
      if (!path.empty()) std::remove(path.c_str());
    }
  } copy{format == "ply"   ? geometry::ply_without_data_lists(path)
         : format == "off" ? geometry::off_without_comments(path)
                           : std::string()};
  times.checks += checks.seconds();

  if (!early) helper_life.restart();
  const geometry::ReadHints hints{declared.binary, declared.vertices.value_or(0),
                                  declared.faces.value_or(0)};
  geometry::RawMesh raw;
  if (early) {
    early->prepare(hints.vertices, hints.faces);
    raw = early->finish();
  } else {
    raw = geometry::read_isolated(copy.path.empty() ? path : copy.path, hints);
  }
  // Transfer: what the helper's life took besides its parse (start, arrays back, end).
  times.parse = raw.parse_seconds;
  // (Beside the checks, the helper's life went to whichever of its parse and them was longer.)
  const double beside = early ? std::max(raw.parse_seconds, times.checks) : raw.parse_seconds;
  times.transfer = std::max(0.0, helper_life.seconds() - beside);
  checks.restart();
  const bool only_degenerate_dropped = check_read(raw, path, format, declared, faces_needed);
  const uint64_t faces_read = raw.face_count();
  report.format = format;
  report.file_faces = faces_read;
  report.skipped_faces = only_degenerate_dropped ? declared.degenerate_faces : 0;
  report.not_read = declared.not_read;
  report.warnings.clear();
  if (only_degenerate_dropped)
    report.warnings.push_back(path + ": skipped " + std::to_string(declared.degenerate_faces) +
                              " degenerate face(s) (the first: " + declared.first_degenerate_face +
                              ")");
  times.checks += checks.seconds();
  if (declared_out) *declared_out = declared;
  return raw;
}

// The helper's arrays as a polygon mesh; texture coordinates and colours kept when finite and
// one per vertex.
PolygonMesh polygon_mesh_from(geometry::RawMesh& raw, const std::string& format) {
  PolygonMesh mesh;
  const size_t vertex_count = raw.positions.size();
  mesh.normals = usable_normals(raw, format);
  mesh.positions = std::move(raw.positions);
  const size_t faces = raw.face_count();
  mesh.face_offsets.resize(faces + 1);
  for (size_t f = 0; f < faces; ++f)
    mesh.face_offsets[f + 1] =
        mesh.face_offsets[f] + (raw.triangles.empty() ? raw.face_sizes[f] : 3);
  if (raw.triangles.empty()) {
    mesh.face_indices = std::move(raw.indices);
  } else {
    mesh.face_indices.reserve(3 * raw.triangles.size());
    for (const auto& t : raw.triangles)
      mesh.face_indices.insert(mesh.face_indices.end(), t.begin(), t.end());
  }
  if (mesh_format_has_texcoords(format) && raw.texcoords.size() == vertex_count &&
      std::all_of(raw.texcoords.begin(), raw.texcoords.end(),
                  [](TexCoord t) { return std::isfinite(t.u) && std::isfinite(t.v); }))
    mesh.texcoords = std::move(raw.texcoords);
  if (mesh_format_has_colors(format) && raw.colors.size() == vertex_count &&
      std::all_of(raw.colors.begin(), raw.colors.end(), [](Vec3 c) { return is_finite(c); }))
    mesh.colors = std::move(raw.colors);
  // Normals a file gives its faces (and none to its vertices): every corner of a face has its
  // face's, a flat mesh as the file means it. Not STL's facet normals, which every STL has
  // (often zero): an STL is auto-smoothed.
  if (mesh_format_has_normals(format) && mesh.normals.empty() && raw.face_normals.size() == faces &&
      faces > 0) {
    mesh.corner_normals.resize(mesh.face_indices.size());
    for (size_t f = 0; f < faces; ++f)
      std::fill(mesh.corner_normals.begin() + mesh.face_offsets[f],
                mesh.corner_normals.begin() + mesh.face_offsets[f + 1], raw.face_normals[f]);
  }
  return mesh;
}

// What an OBJ gives per corner and per face besides OpenMesh's per-vertex data, laid onto `mesh`.
void add_obj_corners(const std::string& path, const geometry::DeclaredCounts& declared,
                     PolygonMesh& mesh, MeshFileReport& report) {
  if (report.format != "obj" || !declared.obj_corner_data) return;
  Stopwatch prepare;
  if (!geometry::apply_obj_corners(
          geometry::read_obj_corners(path, mesh.face_indices.size(), mesh.face_count(),
                                     mesh.positions.size()),
          path, mesh, report.warnings))
    report.warnings.push_back(path +
                              ": its per-corner normals and smoothing groups are not used (its "
                              "faces read differently in a second pass); normals are per vertex");
  report.times.prepare += prepare.seconds();
}

// Which normals a polygon mesh as read carries.
NormalSource normals_given(const PolygonMesh& mesh) {
  if (!mesh.corner_normals.empty()) return NormalSource::file_corners;
  if (!mesh.normals.empty()) return NormalSource::file_vertices;
  if (!mesh.smoothing_groups.empty()) return NormalSource::smoothing_groups;
  return NormalSource::auto_smooth;
}

}  // namespace

PolygonMesh read_polygon_mesh(const std::string& path, MeshFileReport* report) {
  if (const std::string ext = file_extension(path); ext == "gltf" || ext == "glb") {
    Stopwatch parse;
    geometry::GltfContents gltf = geometry::read_gltf(path);
    LoadTimes times;
    times.parse = parse.seconds();
    Stopwatch checks;
    geometry::check_polygon_mesh(gltf.mesh, path);
    times.checks = checks.seconds();
    // glTF: "when normals are not specified, client implementations MUST calculate flat
    // normals" (the specification, 3.7.2.1): every face its own smoothing group of none.
    if (gltf.mesh.normals.empty()) gltf.mesh.smoothing_groups.assign(gltf.mesh.face_count(), 0);
    if (report) {
      *report = {};
      report->format = ext;
      report->file_faces = gltf.mesh.face_count();
      report->normals = normals_given(gltf.mesh);
      report->normals_from_file = !gltf.mesh.normals.empty();
      report->warnings = std::move(gltf.warnings);
      report->files = std::move(gltf.files);
      if (gltf.camera) {
        Camera c;
        c.position = gltf.camera->position, c.look_at = gltf.camera->look_at;
        c.up = gltf.camera->up, c.vertical_fov_degrees = gltf.camera->vertical_fov_degrees;
        if (gltf.camera->aspect_ratio > 0)
          c.width = int(std::lround(c.height * gltf.camera->aspect_ratio));
        report->camera = c;
      }
      report->times = times;
    }
    return std::move(gltf.mesh);
  }
  if (const MeshReader reader = geometry::registered_mesh_reader(file_extension(path))) {
    require_regular_input(path);
    Stopwatch parse;
    PolygonMesh mesh = reader(path);
    LoadTimes times;
    times.parse = parse.seconds();
    Stopwatch checks;
    geometry::check_polygon_mesh(mesh, path);
    times.checks = checks.seconds();
    if (report) {
      *report = {};
      report->format = file_extension(path);
      report->file_faces = mesh.face_count();
      report->normals = normals_given(mesh);
      report->normals_from_file = !mesh.normals.empty() || !mesh.corner_normals.empty();
      report->times = times;
    }
    return mesh;
  }
  MeshFileReport checked;
  geometry::DeclaredCounts declared;
  geometry::RawMesh raw = read_checked(path, checked, &declared, false);
  Stopwatch prepare;
  PolygonMesh mesh = polygon_mesh_from(raw, checked.format);
  checked.times.prepare += prepare.seconds();
  add_obj_corners(path, declared, mesh, checked);
  checked.normals = normals_given(mesh);
  checked.normals_from_file = !mesh.normals.empty() || !mesh.corner_normals.empty();
  if (report) *report = std::move(checked);
  return mesh;
}

TriangleMesh read_mesh(const std::string& path, const MeshReadOptions& options,
                       MeshFileReport* report) {
  MeshFileReport checked;
  TriangleMesh mesh;
  std::optional<PolygonMesh> polygons;
  const std::string ext = file_extension(path);
  if (geometry::registered_mesh_reader(ext) || ext == "gltf" || ext == "glb") {
    polygons = read_polygon_mesh(path, &checked);
  } else {
    geometry::DeclaredCounts declared;
    geometry::RawMesh raw = read_checked(path, checked, &declared, true);
    Stopwatch prepare;
    const bool corners = checked.format == "obj" && declared.obj_corner_data;
    std::vector<Vec3> normals;  // (usable_normals moves them out only when it returns them)
    if (!raw.triangles.empty() && !corners && !options.smoothing.flat && options.use_file_normals)
      normals = usable_normals(raw, checked.format);
    if (!normals.empty()) {
      // The renderer's fast path: the helper's triangles and the file's normals as they came.
      mesh.normals = std::move(normals);
      if (mesh_format_has_colors(checked.format) && raw.colors.size() == raw.positions.size())
        mesh.colors = std::move(raw.colors);
      if (mesh_format_has_texcoords(checked.format) && raw.texcoords.size() == raw.positions.size())
        mesh.texcoords = std::move(raw.texcoords);
      mesh.positions = std::move(raw.positions);
      mesh.triangles = std::move(raw.triangles);
      checked.normals = NormalSource::file_vertices;
    } else {
      polygons = polygon_mesh_from(raw, checked.format);
    }
    checked.times.prepare += prepare.seconds();
    if (polygons) add_obj_corners(path, declared, *polygons, checked);
  }
  if (polygons) {
    Stopwatch prepare;
    if (const size_t repeated = geometry::drop_duplicate_faces(*polygons)) {
      checked.duplicate_faces = repeated;
      checked.warnings.push_back(
          path + ": " + std::to_string(repeated) +
          " faces repeat an earlier face's vertices (a fold of zero thickness): left out, so "
          "that their normals do not cancel");
    }
    if (!options.use_file_normals) polygons->normals.clear(), polygons->corner_normals.clear();
    const SmoothingReport smoothing = resolve_normals(*polygons, options.smoothing);
    checked.normals = smoothing.source;
    checked.split_vertices = smoothing.split_vertices;
    checked.sharp_edges = smoothing.sharp_edges;
    mesh = triangulate(std::move(*polygons));
    checked.times.prepare += prepare.seconds();
  }
  checked.normals_from_file = checked.normals == NormalSource::file_corners ||
                              checked.normals == NormalSource::file_vertices;
  // Vertex colours are display colours (8-bit sRGB in PLY, OFF, OM): the renderer's tint is
  // linear. One that is not finite drops them all, as polygon_mesh_from does.
  if (!std::all_of(mesh.colors.begin(), mesh.colors.end(), [](Vec3 c) { return is_finite(c); }))
    mesh.colors.clear();
  for (Vec3& c : mesh.colors)
    for (float* x : {&c.x, &c.y, &c.z}) *x = float(srgb_decode(std::clamp(*x, 0.0f, 1.0f)));
  if (report) *report = std::move(checked);
  return mesh;
}

void write_mesh(const TriangleMesh& mesh, const std::string& path,
                const MeshWriteOptions& options) {
  write_mesh(to_polygon_mesh(mesh), path, options);
}

void write_mesh(const PolygonMesh& mesh, const std::string& path, const MeshWriteOptions& options,
                MeshWriteReport* report) {
  write_file_atomically(path, encode_mesh(mesh, path, options, report));
}

namespace {

// The mesh's faces into OpenMesh's; returns how many were non-manifold there, and took copies
// of their vertices.
size_t add_faces(const PolygonMesh& mesh, const std::vector<PolyMesh::VertexHandle>& handles,
                 const std::string& path, PolyMesh& out) {
  size_t rejected = 0, non_manifold = 0;
  std::vector<PolyMesh::VertexHandle> face;
  // OpenMesh says "PolyMeshT::add_face: complex edge" for every non-manifold face (1,104 lines
  // for the small dragon): captured, and said once as a count (MeshWriteReport).
  std::unique_lock<std::mutex> omerr_lock(geometry::omerr_mutex);
  std::optional<geometry::OmerrCapture> quiet(std::in_place);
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
    ++non_manifold;
    for (auto& h : face) {
      const auto original = h;
      const PolyMesh::Point point = out.point(original);  // a copy: add_vertex may move the array
      h = out.add_vertex(point);
      out.set_normal(h, out.normal(original));
      out.set_texcoord2D(h, out.texcoord2D(original));
      out.set_color(h, out.color(original));
    }
    if (!out.add_face(face).is_valid()) ++rejected;
  }
  quiet.reset();
  omerr_lock.unlock();
  if (rejected)
    throw Error(path + ": " + std::to_string(rejected) +
                " degenerate faces (a vertex used twice) cannot be written by OpenMesh");
  return non_manifold;
}

}  // namespace

std::string encode_mesh(const PolygonMesh& input, const std::string& path,
                        const MeshWriteOptions& options, MeshWriteReport* report) {
  const std::string format = require_mesh_format(path);
  // STL holds triangles only; OpenMesh's STL writer would skip the other faces.
  std::optional<PolygonMesh> triangles;
  if (!mesh_format_has_polygons(format) && !input.is_triangles()) triangles = triangulated(input);
  const PolygonMesh& mesh = triangles ? *triangles : input;

  PolyMesh out;
  out.request_vertex_normals();
  out.request_face_normals();
  out.request_vertex_texcoords2D();
  out.request_vertex_colors();
  std::vector<PolyMesh::VertexHandle> handles;
  handles.reserve(mesh.positions.size());
  for (Vec3 p : mesh.positions) handles.push_back(out.add_vertex({p.x, p.y, p.z}));
  const bool have_normals = mesh.normals.size() == mesh.positions.size();
  const bool have_texcoords = mesh.texcoords.size() == mesh.positions.size();
  const bool have_colors = mesh.colors.size() == mesh.positions.size();
  for (size_t i = 0; i < handles.size(); ++i) {
    if (have_normals)
      out.set_normal(handles[i], {mesh.normals[i].x, mesh.normals[i].y, mesh.normals[i].z});
    if (have_texcoords) out.set_texcoord2D(handles[i], {mesh.texcoords[i].u, mesh.texcoords[i].v});
    if (have_colors) {
      auto byte = [](float c) {
        return (unsigned char)(std::clamp(c, 0.0f, 1.0f) * 255.0f + 0.5f);
      };
      out.set_color(handles[i],
                    {byte(mesh.colors[i].x), byte(mesh.colors[i].y), byte(mesh.colors[i].z)});
    }
  }
  const size_t non_manifold = add_faces(mesh, handles, path, out);
  out.update_face_normals();

  OpenMesh::IO::Options write_options;
  // OpenMesh would also write a binary OFF, which hardly any other program reads.
  if ((options.binary && mesh_format_has_encodings(format)) || format == "om")
    write_options += OpenMesh::IO::Options::Binary;
  if (options.write_normals && have_normals && mesh_format_has_normals(format))
    write_options += OpenMesh::IO::Options::VertexNormal;
  if (format == "stl") write_options += OpenMesh::IO::Options::FaceNormal;
  MeshWriteReport written;
  if (have_texcoords && mesh_format_has_texcoords(format))
    write_options += OpenMesh::IO::Options::VertexTexCoord;
  else if (have_texcoords)
    written.lost.push_back("texture coordinates (." + format + " has none)");
  if (have_colors && mesh_format_has_colors(format))
    write_options += OpenMesh::IO::Options::VertexColor;
  else if (have_colors)
    written.lost.push_back("vertex colours (." + format + " has none)");

  // Encoded in memory first: OpenMesh's writers do not check their stream, so a full disk would
  // leave a truncated file that reads as complete. The bytes then go through the one checked
  // write (penumbra/file_write.h).
  std::ostringstream encoded(std::ios::out | std::ios::binary);
  {
    std::lock_guard<std::mutex> lock(geometry::omerr_mutex);
    geometry::OmerrCapture capture;
    // 9 significant digits: every float survives an ascii round trip (6 lose small meshes).
    if (!OpenMesh::IO::write_mesh(out, encoded, format, write_options, 9) || !encoded)
      throw Error(path + ": cannot write " + format +
                  " file: " + geometry::first_line(capture.text()));
  }
  if (report) {
    written.faces = out.n_faces();
    written.split_vertices = out.n_vertices() - mesh.positions.size();
    written.non_manifold_faces = non_manifold;
    // STL shares no vertex: each triangle stores its three.
    written.vertices = format == "stl" ? 3 * out.n_faces() : out.n_vertices();
    *report = std::move(written);
  }
  return encoded.str();
}

}  // namespace penumbra
