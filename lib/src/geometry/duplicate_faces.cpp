#include "duplicate_faces.h"

#include <algorithm>
#include <array>
#include <numeric>

namespace penumbra::geometry {

size_t drop_duplicate_faces(PolygonMesh& mesh) {
  const size_t faces = mesh.face_count();
  // Triangles (other polygons are rare in scans: left alone) bucketed by their lowest vertex;
  // a repeat has the same lowest vertex and the same other two, so only a bucket's few entries
  // (about six) are compared: linear time, where sorting every face took a tenth of a large
  // mesh's load.
  std::vector<uint32_t> start(mesh.positions.size() + 1, 0);
  const auto sorted = [&](uint32_t f) {
    std::array<uint32_t, 3> v = {mesh.face(f)[0], mesh.face(f)[1], mesh.face(f)[2]};
    if (v[0] > v[1]) std::swap(v[0], v[1]);
    if (v[1] > v[2]) std::swap(v[1], v[2]);
    if (v[0] > v[1]) std::swap(v[0], v[1]);
    return v;
  };
  for (uint32_t f = 0; f < faces; ++f)
    if (mesh.face_size(f) == 3) ++start[sorted(f)[0] + 1];
  for (size_t v = 0; v + 1 < start.size(); ++v) start[v + 1] += start[v];
  struct Entry {
    uint32_t mid, high, face;
  };
  std::vector<Entry> bucket(start.back());
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t f = 0; f < faces; ++f)
      if (mesh.face_size(f) == 3) {
        const auto v = sorted(f);
        bucket[fill[v[0]]++] = {v[1], v[2], f};
      }
  }
  std::vector<uint8_t> drop(faces, 0);
  size_t dropped = 0;
  for (size_t v = 0; v + 1 < start.size(); ++v)
    for (uint32_t i = start[v] + 1; i < start[v + 1]; ++i)
      for (uint32_t j = start[v]; j < i; ++j)
        if (bucket[i].mid == bucket[j].mid && bucket[i].high == bucket[j].high &&
            !drop[bucket[j].face]) {
          // Faces were filled in order: the earlier one (j) stays.
          drop[bucket[i].face] = 1, ++dropped;
          break;
        }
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
