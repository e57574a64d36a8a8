#include "duplicate_faces.h"

#include <algorithm>
#include <array>
#include <numeric>

namespace penumbra::geometry {

size_t drop_duplicate_faces(PolygonMesh& mesh) {
  const size_t faces = mesh.face_count();
  // Each triangle's sorted vertices (other polygons are rare in scans: left alone), sorted so
  // that equal sets are neighbours; the first of each run is kept.
  struct Key {
    std::array<uint32_t, 3> v;
    uint32_t face;
  };
  std::vector<Key> keys;
  keys.reserve(faces);
  for (uint32_t f = 0; f < faces; ++f) {
    if (mesh.face_size(f) != 3) continue;
    std::array<uint32_t, 3> v = {mesh.face(f)[0], mesh.face(f)[1], mesh.face(f)[2]};
    std::sort(v.begin(), v.end());
    keys.push_back({v, f});
  }
  std::sort(keys.begin(), keys.end(),
            [](const Key& a, const Key& b) { return a.v != b.v ? a.v < b.v : a.face < b.face; });
  std::vector<uint8_t> drop(faces, 0);
  size_t dropped = 0;
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].v == keys[i - 1].v) drop[keys[i].face] = 1, ++dropped;
  if (!dropped) return 0;

  PolygonMesh out;
  out.positions = std::move(mesh.positions);
  out.normals = std::move(mesh.normals);
  out.texcoords = std::move(mesh.texcoords);
  out.colors = std::move(mesh.colors);
  out.materials = std::move(mesh.materials);
  const bool corner_normals = !mesh.corner_normals.empty(),
             corner_texcoords = !mesh.corner_texcoords.empty(),
             groups = !mesh.smoothing_groups.empty(), materials = !mesh.face_materials.empty();
  for (uint32_t f = 0; f < faces; ++f) {
    if (drop[f]) continue;
    const uint32_t begin = mesh.face_offsets[f], end = mesh.face_offsets[f + 1];
    out.add_face(mesh.face_indices.data() + begin, end - begin);
    if (corner_normals)
      out.corner_normals.insert(out.corner_normals.end(), mesh.corner_normals.begin() + begin,
                                mesh.corner_normals.begin() + end);
    if (corner_texcoords)
      out.corner_texcoords.insert(out.corner_texcoords.end(), mesh.corner_texcoords.begin() + begin,
                                  mesh.corner_texcoords.begin() + end);
    if (groups) out.smoothing_groups.push_back(mesh.smoothing_groups[f]);
    if (materials) out.face_materials.push_back(mesh.face_materials[f]);
  }
  mesh = std::move(out);
  return dropped;
}

}  // namespace penumbra::geometry
