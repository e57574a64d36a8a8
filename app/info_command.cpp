// penumbra info: what a mesh or scene file holds, for people (text) and scripts (--json).

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "commands.h"
#include "options.h"
#include "penumbra/error.h"
#include "penumbra/irradiance.h"
#include "penumbra/mesh_analysis.h"
#include "penumbra/mesh_io.h"
#include "penumbra/scene_loader.h"
#include "penumbra/smoothing.h"
#include "signals.h"

namespace penumbra::app {
namespace po = boost::program_options;
namespace {

nlohmann::json vec(Vec3 v) {
  return {v.x, v.y, v.z};
}

nlohmann::json mesh_json(const MeshAnalysis& a) {
  return {{"vertices", a.vertices},
          {"faces", a.faces},
          {"triangles", a.triangles},
          {"max_face_size", a.max_face_size},
          {"bounds", {{"min", vec(a.bounds.lo)}, {"max", vec(a.bounds.hi)}}},
          {"edges", a.edges},
          {"boundary_edges", a.boundary_edges},
          {"non_manifold_edges", a.non_manifold_edges},
          {"non_manifold_vertices", a.non_manifold_vertices},
          {"unused_vertices", a.unused_vertices},
          {"degenerate_faces", a.degenerate_faces},
          {"surface_area", a.surface_area}};
}

nlohmann::json light_json(const Light& light) {
  nlohmann::json j = {{"type", light_type_name(light)}};
  for (const LightProperty& p : describe_light(light)) {
    if (p.is_list) {
      std::vector<nlohmann::json> points;
      for (Vec3 v : p.vectors) points.push_back(vec(v));
      j[p.name] = points;
    } else if (!p.vectors.empty()) {
      j[p.name] = vec(p.vectors.front());
    } else {
      j[p.name] = p.number;
    }
  }
  return j;
}

void print_mesh(const MeshAnalysis& a, const char* indent) {
  std::printf(
      "%svertices %zu, faces %zu (%zu triangles%s)\n", indent, a.vertices, a.faces, a.triangles,
      a.max_face_size > 3 ? (", faces up to " + std::to_string(a.max_face_size) + "-gons").c_str()
                          : "");
  std::printf("%sbounds [%g %g %g] .. [%g %g %g], surface area %g\n", indent, a.bounds.lo.x,
              a.bounds.lo.y, a.bounds.lo.z, a.bounds.hi.x, a.bounds.hi.y, a.bounds.hi.z,
              a.surface_area);
  std::printf(
      "%sedges %zu: %zu boundary, %zu non-manifold; non-manifold vertices %zu, unused "
      "vertices %zu, degenerate faces %zu\n",
      indent, a.edges, a.boundary_edges, a.non_manifold_edges, a.non_manifold_vertices,
      a.unused_vertices, a.degenerate_faces);
}

bool is_mesh_file(const std::string& path) {
  const std::string ext = file_extension(path);
  const auto known = readable_mesh_extensions();
  return std::find(known.begin(), known.end(), ext) != known.end();
}

// A mesh file: its analysis, the normals it gives and those render would shade it with.
void describe_mesh_file(const std::string& path, bool as_json, nlohmann::json& j) {
  MeshFileReport report;
  const PolygonMesh mesh = read_polygon_mesh(path, &report);
  MeshAnalysis a = analyze_mesh(mesh);
  // The normals the file gives, and those `render` would shade it with by default.
  // Per corner, or per face when every face's corners agree (an OM file's face normals).
  bool per_face = !mesh.corner_normals.empty();
  for (size_t f = 0; per_face && f < mesh.face_count(); ++f)
    for (uint32_t c = mesh.face_offsets[f] + 1; per_face && c < mesh.face_offsets[f + 1]; ++c)
      per_face = mesh.corner_normals[c] == mesh.corner_normals[mesh.face_offsets[f]];
  const char* given = per_face                       ? "per face"
                      : !mesh.corner_normals.empty() ? "per corner"
                      : !mesh.normals.empty()        ? "per vertex"
                                                     : "none";
  PolygonMesh shaded = mesh;
  const SmoothingReport shading = resolve_normals(shaded);
  // The file's degenerate faces: those the reader left out and those with no area.
  a.degenerate_faces += report.skipped_faces;
  a.faces += report.skipped_faces;
  j["kind"] = "mesh";
  j["format"] = report.format;
  j.update(mesh_json(a));
  j["skipped_faces"] = report.skipped_faces;
  j["normals"] = given;
  j["smoothing_groups"] = !mesh.smoothing_groups.empty();
  j["shading"] = {{"normals", describe(shading.source)},
                  {"split_vertices", shading.split_vertices},
                  {"sharp_edges", shading.sharp_edges}};
  if (shading.source == NormalSource::auto_smooth) {
    j["shading"]["smooth_angle"] = shading.smooth_angle_degrees;
    j["shading"]["edges_near_crease"] = shading.near_crease;
  }
  if (!as_json) {
    std::printf("%s: %s mesh\n", path.c_str(), report.format.c_str());
    print_mesh(a, "  ");
    std::printf("  normals: %s%s; shaded %s", given,
                mesh.smoothing_groups.empty() ? "" : ", smoothing groups",
                describe(shading.source));
    if (shading.source == NormalSource::auto_smooth)
      std::printf(shading.smooth_angle_degrees < 180
                      ? " at %g degrees"
                      : " (every edge: %.1f%% of the edges bend by 15-45 degrees)",
                  shading.smooth_angle_degrees < 180 ? double(shading.smooth_angle_degrees)
                                                     : 100 * shading.near_crease);
    std::printf(", %zu sharp edges, %zu vertices split\n", shading.sharp_edges,
                shading.split_vertices);
    for (const std::string& w : report.warnings) std::printf("  note: %s\n", w.c_str());
  }
}

// A scene file: its camera, bounds, meshes and lights.
void describe_scene_file(const std::string& path, bool as_json, nlohmann::json& j) {
  const Scene scene = load_scene(path);
  j["kind"] = "scene";
  j["format"] = file_extension(path);
  j["triangles"] = scene.triangle_count();
  const Camera& c = scene.camera;
  j["camera"] = {{"position", vec(c.position)},
                 {"look_at", vec(c.look_at)},
                 {"up", vec(c.up)},
                 {"fov", c.vertical_fov_degrees},
                 {"resolution", {c.width, c.height}}};
  const Bounds3 b = scene.bounds();
  j["bounds"] = {{"min", vec(b.lo)}, {"max", vec(b.hi)}};
  j["meshes"] = nlohmann::json::array();
  j["lights"] = nlohmann::json::array();
  j["materials"] = nlohmann::json::array();
  if (!as_json)
    std::printf(
        "%s: scene, %zu meshes, %zu triangles, %zu lights\n  camera at [%g %g %g] "
        "looking at [%g %g %g], fov %g, %dx%d\n",
        path.c_str(), scene.meshes.size(), scene.triangle_count(), scene.lights.size(),
        c.position.x, c.position.y, c.position.z, c.look_at.x, c.look_at.y, c.look_at.z,
        c.vertical_fov_degrees, c.width, c.height);
  for (const Material& m : scene.materials) {
    nlohmann::json mj = {{"name", m.name},
                         {"albedo", vec(m.albedo)},
                         {"mirror", vec(m.mirror)},
                         {"roughness", m.roughness},
                         {"metallic", m.metallic},
                         {"specular", m.specular},
                         {"emission", vec(m.emission)}};
    j["materials"].push_back(mj);
    if (as_json) continue;
    std::printf("  material %s: albedo [%g %g %g]", m.name.c_str(), m.albedo.x, m.albedo.y,
                m.albedo.z);
    if (m.glossy())
      std::printf(", specular %g, metallic %g, roughness %g", m.specular, m.metallic, m.roughness);
    if (max_component(m.mirror) > 0)
      std::printf(", mirror [%g %g %g]", m.mirror.x, m.mirror.y, m.mirror.z);
    if (m.emits()) std::printf(", emission [%g %g %g]", m.emission.x, m.emission.y, m.emission.z);
    std::printf("\n");
  }
  for (const SceneMesh& m : scene.meshes) {
    const MeshAnalysis a = analyze_mesh(to_polygon_mesh(m.mesh));
    nlohmann::json mj = {{"name", m.name}, {"material", scene.materials[m.material].name}};
    mj.update(mesh_json(a));
    j["meshes"].push_back(mj);
    if (!as_json) {
      std::printf("  mesh %s (material %s)\n", m.name.c_str(),
                  scene.materials[m.material].name.c_str());
      print_mesh(a, "    ");
    }
  }
  for (const Light& l : scene.lights) {
    nlohmann::json lj = light_json(l);
    j["lights"].push_back(lj);
    if (!as_json) std::printf("  light %s\n", lj.dump().c_str());
  }
}

}  // namespace

int info_command(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  bool as_json = false;
  po::options_description opts(
      "usage: penumbra info FILE... [--json]\n\n"
      "Describes meshes (OBJ, PLY, OFF, STL, OM, glTF: format, counts, bounds, normals and how\n"
      "render shades them, boundary and non-manifold edges and vertices, degenerate faces) and\n"
      "scenes (the same per mesh, plus lights, camera and the total triangle count).\n\noptions");
  auto add = opts.add_options();
  add("help,h", "show this help");
  add("json", po::bool_switch(&as_json), "print a JSON array, one object per file");
  po::variables_map vm;
  if (auto exit = parse_command_line("info", args, opts, {}, vm, &files)) return *exit;
  if (files.empty()) return usage_error("info", "no file given");

  nlohmann::json out = nlohmann::json::array();
  int status = kOk;
  for (const std::string& path : files) {
    try {
      nlohmann::json j = {{"file", path}};
      if (is_mesh_file(path))
        describe_mesh_file(path, as_json, j);
      else
        describe_scene_file(path, as_json, j);
      out.push_back(j);
    } catch (const std::exception& e) {
      status = command_failed("info", e);
      if (status == kCancelled) return status;
    }
  }
  if (as_json) std::printf("%s\n", out.dump(2).c_str());
  return status;
}

}  // namespace penumbra::app
