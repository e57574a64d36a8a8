// penumbra convert: a mesh from one format to another through the geometry stage's readers and
// writers (OpenMesh), keeping polygons, counts and normals wherever both formats can.

#include <boost/program_options.hpp>

#include <cstdio>

#include "commands.h"
#include "options.h"
#include "penumbra/error.h"
#include "penumbra/mesh_io.h"
#include "penumbra/output_set.h"
#include "penumbra/smoothing.h"
#include "signals.h"

namespace penumbra::app {
namespace po = boost::program_options;

namespace {

// The mesh's normals as the output will hold them: dropped, recomputed (as render shades a mesh
// without normals), or the file's, per-corner ones made per-vertex by splitting vertices; what
// no writer keeps goes to `dropped`. Returns what became of them, for the summary.
std::string prepare_normals(PolygonMesh& mesh, bool no_normals, bool recompute,
                            std::vector<std::string>& dropped) {
  std::string normals;
  const bool normals_in = !mesh.normals.empty() || !mesh.corner_normals.empty();
  const auto split_note = [](const SmoothingReport& r) {
    return r.split_vertices
               ? ", " + std::to_string(r.split_vertices) + " vertices split so that each holds one"
               : std::string();
  };
  if (no_normals) {
    normals = normals_in ? "dropped (--no-normals)" : "none";
    mesh.normals.clear(), mesh.corner_normals.clear();
  } else if (recompute) {
    // As `render` shades a mesh without normals (smoothing.h).
    mesh.normals.clear(), mesh.corner_normals.clear();
    const SmoothingReport r = resolve_normals(mesh);
    normals = std::string("recomputed, ") + describe(r.source) +
              (r.smooth_angle_degrees < 180 ? " at 30 degrees" : "") + split_note(r);
  } else if (!mesh.corner_normals.empty()) {
    normals = "kept per corner" + split_note(resolve_normals(mesh));
  } else {
    normals = mesh.normals.empty() ? "none in the input" : "kept";
  }
  if (!mesh.corner_texcoords.empty()) {
    // Texture seams: corners of one vertex that name different coordinates.
    const bool had_normals = !mesh.normals.empty();
    resolve_normals(mesh);
    if (!had_normals) mesh.normals.clear();
  }
  if (!mesh.smoothing_groups.empty() && mesh.normals.empty())
    dropped.push_back("smoothing groups (s)");
  // No writer keeps materials (OpenMesh's OBJ writer writes no .mtl).
  if (!mesh.materials.empty()) dropped.push_back("materials (mtllib, usemtl)");
  mesh.smoothing_groups.clear();
  return normals;
}

// The counts the output file holds, and a line for everything it does not.
void print_conversion(const std::string& in_path, const std::string& out_path,
                      const MeshFileReport& report, const MeshWriteReport& written,
                      const PolygonMesh& mesh, const MeshWriteOptions& options,
                      const std::string& polygons, const std::string& normals,
                      const std::vector<std::string>& dropped) {
  const std::string out_format = file_extension(out_path);
  const std::string encoding =
      mesh_format_has_encodings(out_format) ? (options.binary ? " binary" : " ascii") : "";
  std::printf("%s (%s) -> %s (%s%s): %zu vertices, %zu faces; %s; normals %s\n", in_path.c_str(),
              report.format.c_str(), out_path.c_str(), out_format.c_str(), encoding.c_str(),
              written.vertices, written.faces, polygons.c_str(), normals.c_str());
  std::vector<std::string> kept;
  if (!mesh.texcoords.empty() && mesh_format_has_texcoords(out_format))
    kept.push_back("texture coordinates");
  if (!mesh.colors.empty() && mesh_format_has_colors(out_format)) kept.push_back("vertex colours");
  if (!kept.empty()) std::printf("  kept: %s\n", join(kept).c_str());
  std::vector<std::string> lost = report.not_read;
  lost.insert(lost.end(), dropped.begin(), dropped.end());
  lost.insert(lost.end(), written.lost.begin(), written.lost.end());
  if (!lost.empty()) std::printf("  not kept: %s\n", join(lost).c_str());
  if (out_format == "stl")
    std::printf("  STL shares no vertices: each triangle stores its own three\n");
  if (written.split_vertices)
    std::printf(
        "  %zu vertices copied so that %zu non-manifold faces (at a complex edge or vertex) "
        "could be written\n",
        written.split_vertices, written.non_manifold_faces);
  for (const std::string& w : report.warnings) std::printf("  note: %s\n", w.c_str());
}

}  // namespace

int convert_command(const std::vector<std::string>& args) {
  std::string in_path, out_path;
  bool binary = false, ascii = false, recompute = false, no_normals = false,
       triangulate_faces = false, quiet = false;
  po::options_description opts(
      "usage: penumbra convert IN OUT [options]\n\n"
      "Converts a mesh between OBJ, PLY, OFF, STL and OM, or from glTF 2.0 (.gltf, .glb) to\n"
      "them (formats by extension). Polygons, vertex and face counts and vertex normals are kept\n"
      "where both formats carry them (an OBJ's per-corner normals by splitting vertices); STL\n"
      "holds only triangles and no vertex normals. The output is written completely or not at\n"
      "all.\n\n"
      "options");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add("binary", po::bool_switch(&binary), "binary PLY or STL (the default for both)");
  add("ascii", po::bool_switch(&ascii), "ascii PLY or STL");
  add("recompute-normals", po::bool_switch(&recompute),
      "replace the file's normals by those render gives a mesh without normals (auto-smooth)");
  add("no-normals", po::bool_switch(&no_normals), "write no vertex normals");
  add("triangulate", po::bool_switch(&triangulate_faces), "fan-triangulate every polygon");
  add("quiet,q", po::bool_switch(&quiet), "no summary line");
  po::variables_map vm;
  if (auto exit =
          parse_command_line("convert", args, opts, {{"in", &in_path}, {"out", &out_path}}, vm))
    return *exit;
  auto usage = [](const std::string& what) { return usage_error("convert", what); };
  if (in_path.empty() || out_path.empty()) return usage("need an input and an output mesh");
  if (binary && ascii) return usage("--binary and --ascii are alternatives");
  if (recompute && no_normals)
    return usage("--recompute-normals and --no-normals are alternatives");
  const std::string out_format = file_extension(out_path);
  const auto& known = mesh_file_extensions();
  if (std::find(known.begin(), known.end(), out_format) == known.end())
    return usage(out_path + ": unknown mesh format (known: " + join(known) + ")");
  if ((binary || ascii) && !mesh_format_has_encodings(out_format))
    return usage("--binary/--ascii apply to PLY and STL only, not ." + out_format);

  try {
    OutputSet outputs;  // checked before the mesh is read; an output may not replace the input
    outputs.add_input(in_path);
    outputs.add(out_path);
    MeshFileReport report;
    PolygonMesh mesh = read_polygon_mesh(in_path, &report);
    const size_t faces_in = mesh.face_count();

    // Normals first: per-corner data become per-vertex (split vertices) before faces change.
    std::vector<std::string> dropped;
    std::string normals = prepare_normals(mesh, no_normals, recompute, dropped);

    std::string polygons = mesh.is_triangles() ? "triangles" : "polygons kept";
    if (!mesh.is_triangles() && (triangulate_faces || !mesh_format_has_polygons(out_format))) {
      mesh = triangulated(mesh);
      polygons = "triangulated (" + std::to_string(faces_in) + " polygons -> " +
                 std::to_string(mesh.face_count()) + " triangles)";
      if (!triangulate_faces) polygons += ", as STL holds only triangles";
    }

    if (!mesh.normals.empty() && !mesh_format_has_normals(out_format))
      normals = "dropped (." + out_format + " has no vertex normals)";

    MeshWriteOptions options;
    options.binary = !ascii;  // binary unless asked: exact floats, a quarter of the size
    options.write_normals = !mesh.normals.empty();
    MeshWriteReport written;
    outputs.write(out_path, encode_mesh(mesh, out_path, options, &written));
    outputs.commit();
    if (!quiet)
      print_conversion(in_path, out_path, report, written, mesh, options, polygons, normals,
                       dropped);
    return kOk;
  } catch (const std::exception& e) {
    return command_failed("convert", e);
  }
}

}  // namespace penumbra::app
