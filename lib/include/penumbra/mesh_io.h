#pragma once
// Reading and writing mesh files: OBJ, PLY (ascii and binary), OFF, STL (ascii and binary), OM;
// glTF 2.0 (.gltf, .glb) is read, not written.
// Polygons are triangulated; normals come from the file when it has them, per corner (OBJ) or
// per vertex (not STL's, which are faceted), else from smoothing groups or auto-smooth
// (smoothing.h). A file that is missing, malformed,
// empty, has non-finite coordinates or faces that index missing vertices is an InputError naming
// it.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "penumbra/camera.h"
#include "penumbra/load_times.h"
#include "penumbra/mesh.h"
#include "penumbra/smoothing.h"

namespace penumbra {

/// What was read from a mesh file, besides the mesh itself.
struct MeshFileReport {
  std::string format;     ///< "obj", "ply", "off", "stl" or "om"
  size_t file_faces = 0;  ///< polygons read (before triangulation)
  bool normals_from_file = false;
  /// Which normals the file gives (read_polygon_mesh) or the mesh got (read_mesh).
  NormalSource normals = NormalSource::auto_smooth;
  size_t split_vertices = 0;   ///< read_mesh: vertices added so that corners keep their normals
  size_t sharp_edges = 0;      ///< read_mesh: edges smoothing kept sharp
  size_t duplicate_faces = 0;  ///< read_mesh: faces left out as repeats of earlier ones
  size_t skipped_faces = 0;    ///< degenerate faces (a vertex used twice) left out
  std::vector<std::string> warnings;  ///< what was left out, one sentence each, naming the file
  std::vector<std::string> not_read;  ///< what the file holds that the mesh does not (OBJ groups)
  LoadTimes times;                    ///< where reading it took its time
  std::vector<std::string> files;     ///< the other files it read (a glTF's buffers)
  /// A glTF's first perspective camera, placed in the world (its resolution is not the file's).
  std::optional<Camera> camera;
};

/// Options for read_mesh.
struct MeshReadOptions {
  bool use_file_normals = true;  ///< false: the file's normals are ignored (smoothing applies)
  SmoothingOptions smoothing;    ///< how a mesh without normals of its own is smoothed
};

/// Reads a mesh file; the format comes from the extension. Throws InputError.
TriangleMesh read_mesh(const std::string& path, const MeshReadOptions& options = {},
                       MeshFileReport* report = nullptr);

/// Reads a mesh file keeping its polygons as they are (for conversion). `normals` holds the
/// file's vertex normals, or is empty when it has none (STL's faceted ones are not kept); an
/// OBJ's per-corner normals, texture coordinates and smoothing groups are in `corner_normals`,
/// `corner_texcoords` and `smoothing_groups` (resolve_normals turns them into vertex data).
PolygonMesh read_polygon_mesh(const std::string& path, MeshFileReport* report = nullptr);

/// Options for write_mesh.
struct MeshWriteOptions {
  bool binary = false;        ///< PLY, STL: binary encoding (OM is always binary; OBJ, OFF ascii)
  bool write_normals = true;  ///< write vertex normals where the format carries them
};

/// What write_mesh wrote: the counts the file holds, and what the format could not keep.
struct MeshWriteReport {
  size_t vertices = 0;  ///< vertices in the file (STL: 3 per triangle, it shares none)
  size_t faces = 0;
  size_t split_vertices = 0;      ///< copies made so that non-manifold faces can be written
  size_t non_manifold_faces = 0;  ///< the faces that needed them
  std::vector<std::string> lost;  ///< "texture coordinates (.stl has none)", ...
};

/// Writes a mesh; the format comes from the extension. The file is written to a temporary
/// name beside it and renamed, so a failure never leaves a partial file. Throws Error.
void write_mesh(const TriangleMesh& mesh, const std::string& path,
                const MeshWriteOptions& options = {});
/// Writes a polygon mesh the same way, with its texture coordinates and vertex colours where the
/// format holds them; ascii coordinates with 9 significant digits (a float's round trip). STL
/// holds only triangles: its faces are fan-triangulated.
void write_mesh(const PolygonMesh& mesh, const std::string& path,
                const MeshWriteOptions& options = {}, MeshWriteReport* report = nullptr);
/// The file write_mesh writes, as bytes (for an OutputSet); `path` gives the format and the
/// name in messages. Throws Error.
std::string encode_mesh(const PolygonMesh& mesh, const std::string& path,
                        const MeshWriteOptions& options = {}, MeshWriteReport* report = nullptr);

/// Whether a format stores vertex normals (OBJ, PLY, OFF, OM; not STL).
bool mesh_format_has_normals(const std::string& extension);
/// Whether a format stores polygons of any size (all but STL).
bool mesh_format_has_polygons(const std::string& extension);
/// Whether a format has a binary and an ascii encoding (PLY, STL).
bool mesh_format_has_encodings(const std::string& extension);
/// Whether a format stores per-vertex texture coordinates (OBJ, PLY, OFF, OM).
bool mesh_format_has_texcoords(const std::string& extension);
/// Whether a format stores per-vertex colours (PLY, OFF, OM).
bool mesh_format_has_colors(const std::string& extension);

/// File extensions (lower case, without the dot) of the built-in formats, which read_mesh and
/// write_mesh both understand.
const std::vector<std::string>& mesh_file_extensions();

/// A reader for a mesh format Penumbra does not have built in: reads `path` or throws
/// InputError naming it.
using MeshReader = std::function<PolygonMesh(const std::string& path)>;

/// Registers `reader` for files ending in `.extension` (case-insensitive, no dot). From then on
/// read_mesh and read_polygon_mesh read such files (checked like the built-in formats: finite
/// positions, indices in range, at least one face), load_scene loads them as bare meshes, and
/// `penumbra render`, `info` and `convert` (as input) accept them. The built-in formats cannot
/// be replaced. Thread-safe.
void register_mesh_reader(const std::string& extension, MeshReader reader);

/// The formats read_mesh reads but write_mesh does not: glTF 2.0 ("gltf", "glb").
const std::vector<std::string>& read_only_mesh_extensions();

/// Every extension read_mesh reads: the built-in formats and the registered ones, sorted.
std::vector<std::string> readable_mesh_extensions();

}  // namespace penumbra
