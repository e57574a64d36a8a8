#include "mesh_readers.h"

#include <algorithm>
#include <map>
#include <mutex>

#include "penumbra/error.h"
#include "penumbra/scene_loader.h"
#include "penumbra/text.h"

namespace penumbra {
namespace {

struct Readers {
  std::mutex mutex;
  std::map<std::string, MeshReader> by_extension;
};

Readers& readers() {
  static Readers r;
  return r;
}

}  // namespace

void register_mesh_reader(const std::string& extension, MeshReader reader) {
  const std::string ext = normalize_extension(extension);
  if (ext.empty() || !reader) throw Error("register_mesh_reader: empty extension or reader");
  const auto& builtin = mesh_file_extensions();
  const auto& read_only = read_only_mesh_extensions();
  if (std::find(builtin.begin(), builtin.end(), ext) != builtin.end() ||
      std::find(read_only.begin(), read_only.end(), ext) != read_only.end())
    throw Error("register_mesh_reader: '." + ext + "' is a built-in format");
  {
    Readers& r = readers();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.by_extension[ext] = std::move(reader);
  }
  // The format renders as a bare mesh, like the built-in ones.
  register_scene_loader(ext, [](const std::string& path, const SceneLoadOptions& options) {
    Scene scene = make_bare_mesh_scene(read_mesh(path), path, options);
    scene.source = path;
    return scene;
  });
}

std::vector<std::string> readable_mesh_extensions() {
  std::vector<std::string> out = mesh_file_extensions();
  for (const std::string& ext : read_only_mesh_extensions()) out.push_back(ext);
  Readers& r = readers();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& [ext, reader] : r.by_extension) out.push_back(ext);
  std::sort(out.begin(), out.end());
  return out;
}

namespace geometry {

MeshReader registered_mesh_reader(const std::string& extension) {
  Readers& r = readers();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.by_extension.find(extension);
  return it == r.by_extension.end() ? MeshReader() : it->second;
}

void check_vertices(const std::vector<Vec3>& positions, const std::string& path) {
  for (size_t i = 0; i < positions.size(); ++i)
    if (!is_valid_point(positions[i]))
      throw InputError(path, "vertex " + std::to_string(i + 1),
                       "coordinate not finite or beyond +-1e17 (the range a scene may use)");
}

void check_face(size_t f, const uint32_t* indices, size_t count, size_t vertex_count,
                const std::string& path) {
  if (count < 3) throw InputError(path, "face " + std::to_string(f + 1), "fewer than 3 vertices");
  for (size_t k = 0; k < count; ++k)
    if (indices[k] >= vertex_count)
      throw InputError(path, "face " + std::to_string(f + 1),
                       "vertex index " + std::to_string(indices[k] + 1) + " out of range");
}

void check_polygon_mesh(const PolygonMesh& mesh, const std::string& path) {
  if (mesh.positions.empty()) throw InputError(path, "", "mesh has no vertices");
  if (mesh.face_offsets.empty() || mesh.face_offsets.front() != 0 ||
      mesh.face_offsets.back() != mesh.face_indices.size())
    throw InputError(path, "", "inconsistent face offsets");
  if (mesh.face_count() == 0) throw InputError(path, "", "mesh has no faces");
  check_vertices(mesh.positions, path);
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    if (mesh.face_offsets[f + 1] < mesh.face_offsets[f])
      throw InputError(path, "face " + std::to_string(f + 1), "fewer than 3 vertices");
    check_face(f, mesh.face(f), mesh.face_size(f), mesh.positions.size(), path);
  }
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size())
    throw InputError(path, "", "normals do not match the vertices one to one");
  if (!mesh.corner_normals.empty() && mesh.corner_normals.size() != mesh.face_indices.size())
    throw InputError(path, "", "corner normals do not match the face corners one to one");
  if (!mesh.corner_texcoords.empty() && mesh.corner_texcoords.size() != mesh.face_indices.size())
    throw InputError(path, "",
                     "corner texture coordinates do not match the face corners one to one");
  if (!mesh.smoothing_groups.empty() && mesh.smoothing_groups.size() != mesh.face_count())
    throw InputError(path, "", "smoothing groups do not match the faces one to one");
}

}  // namespace geometry
}  // namespace penumbra
