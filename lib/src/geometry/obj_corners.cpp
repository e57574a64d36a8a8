// OBJ's per-corner normals, texture coordinates and smoothing groups (obj_corners.h), read the
// way OpenMesh's OBJ reader reads faces, so that its faces and these line up one to one.

#include "obj_corners.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string_view>

#include "number_parsing.h"
#include "obj_materials.h"

namespace penumbra::geometry {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// The next whitespace-separated token of `s`, removed from it.
std::string_view next_token(std::string_view& s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  size_t n = 0;
  while (n < s.size() && !is_space(s[n])) ++n;
  std::string_view token = s.substr(0, n);
  s.remove_prefix(n);
  return token;
}

// Up to `count` floats from `s`; how many were read.
int read_floats(std::string_view s, float* out, int count) {
  int read = 0;
  const char* p = s.data();
  const char* end = s.data() + s.size();
  for (; read < count; ++read) {
    double x = 0;
    const char* q = parse_double(p, end, x);
    if (q == p) break;
    out[read] = float(x);
    p = q;
  }
  return read;
}

// An OBJ index (1-based, or negative counting back from `count` so far) as 0-based, or -1.
long long resolve_index(std::string_view text, size_t count) {
  long long value = 0;
  const char* end = text.data() + text.size();
  if (text.empty() || parse_integer(text.data(), end, value) == text.data()) return -1;
  if (value < 0) value += (long long)count + 1;
  return value - 1;
}

// Whether every corner of each vertex has the same value (bit for bit).
template <typename T>
bool agree_per_vertex(const std::vector<T>& values, const std::vector<uint32_t>& vertices,
                      size_t vertex_count) {
  std::vector<uint32_t> first(vertex_count, ~0u);
  for (uint32_t c = 0; c < vertices.size(); ++c) {
    uint32_t& f = first[vertices[c]];
    if (f == ~0u)
      f = c;
    else if (std::memcmp(&values[f], &values[c], sizeof(T)) != 0)
      return false;
  }
  return true;
}

}  // namespace

ObjCorners read_obj_corners(const std::string& path, size_t corners, size_t faces,
                            size_t vertices) {
  ObjCorners out;
  // Room for what OpenMesh read (capped: the hints come from a file already read, but a file
  // can change between two reads).
  constexpr size_t kMaxReserve = size_t(1) << 28;
  corners = std::min(corners, kMaxReserve), faces = std::min(faces, kMaxReserve);
  out.vertices.reserve(corners), out.normals.reserve(corners), out.texcoords.reserve(corners);
  out.has_texcoord.reserve(corners);
  out.face_offsets.reserve(faces + 1), out.smoothing_groups.reserve(faces);
  out.face_materials.reserve(faces);
  std::ifstream in(path, std::ios::binary);
  std::vector<Vec3> normals;
  std::vector<TexCoord> texcoords;
  normals.reserve(std::min(vertices, kMaxReserve));
  size_t positions = 0, texcoord_lines = 0, normal_lines = 0;
  uint32_t group = 0, material = ~0u;
  std::string line;
  // One face's corners before OpenMesh's rule removes repeated vertices.
  struct Corner {
    long long vertex;
    Vec3 normal;
    TexCoord texcoord;
    bool has_texcoord;
  };
  std::vector<Corner> face;
  while (std::getline(in, line)) {
    std::string_view rest = trimmed(line);
    if (rest.empty() || rest.front() == '#') continue;
    const std::string_view keyword = next_token(rest);
    if (keyword == "v") {
      ++positions;
    } else if (keyword == "vt") {
      ++texcoord_lines;
      float t[2];
      if (read_floats(rest, t, 2) == 2) texcoords.push_back({t[0], t[1]});
    } else if (keyword == "vn") {
      ++normal_lines;
      float n[3];
      if (read_floats(rest, n, 3) == 3) normals.push_back({n[0], n[1], n[2]});
    } else if (keyword == "s") {
      const std::string_view value = next_token(rest);
      long long g = 1;
      if (value == "off" || value.empty()) {
        g = 0;
      } else if (parse_integer(value.data(), value.data() + value.size(), g) == value.data()) {
        g = 1;  // a named group: smooth
      }
      group = uint32_t(std::clamp<long long>(g, 0, 0xFFFFFFFFll));
      out.any_smoothing = true;
    } else if (keyword == "usemtl") {
      const std::string name(trimmed(rest));
      const auto it = std::find(out.material_names.begin(), out.material_names.end(), name);
      material = uint32_t(it - out.material_names.begin());
      if (it == out.material_names.end()) out.material_names.push_back(name);
    } else if (keyword == "mtllib") {
      // Names separated by spaces (a name with spaces cannot be told apart; the whole rest of
      // the line is tried first, as OpenMesh does).
      out.material_libraries.emplace_back(trimmed(rest));
    } else if (keyword == "f") {
      face.clear();
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        // "v", "v/vt", "v//vn", "v/vt/vn".
        std::string_view part[3];
        for (int k = 0; k < 3 && !token.empty(); ++k) {
          const size_t slash = token.find('/');
          part[k] = token.substr(0, slash);
          token = slash == std::string_view::npos ? std::string_view() : token.substr(slash + 1);
        }
        Corner c{resolve_index(part[0], positions), {0, 0, 0}, {}, false};
        const long long t = resolve_index(part[1], texcoord_lines);
        if (t >= 0 && size_t(t) < texcoords.size())
          c.texcoord = texcoords[size_t(t)], c.has_texcoord = true;
        const long long n = resolve_index(part[2], normal_lines);
        if (n >= 0 && size_t(n) < normals.size()) c.normal = normals[size_t(n)];
        if (c.vertex < 0) continue;
        // OpenMesh keeps the first corner of a vertex a face names twice.
        if (std::none_of(face.begin(), face.end(),
                         [&](const Corner& o) { return o.vertex == c.vertex; }))
          face.push_back(c);
      }
      if (face.size() < 3) continue;
      for (const Corner& c : face) {
        out.vertices.push_back(uint32_t(c.vertex));
        out.normals.push_back(c.normal);
        out.texcoords.push_back(c.texcoord);
        out.has_texcoord.push_back(c.has_texcoord);
        out.any_normals |= c.normal.x != 0 || c.normal.y != 0 || c.normal.z != 0;
        out.any_texcoords |= c.has_texcoord;
      }
      out.face_offsets.push_back(uint32_t(out.vertices.size()));
      out.smoothing_groups.push_back(group);
      out.face_materials.push_back(material);
    }
  }
  return out;
}

bool apply_obj_corners(const ObjCorners& corners, const std::string& obj_path, PolygonMesh& mesh,
                       std::vector<std::string>& warnings) {
  if (corners.face_offsets != mesh.face_offsets || corners.vertices != mesh.face_indices)
    return false;
  // Corners that agree at every vertex (a smooth export's `f v//vn` names one normal per vertex)
  // are what OpenMesh's per-vertex arrays already hold: nothing for resolve_normals to split
  // (on the 871k dragon written so, 1.6 s of hashing corners saved).
  if (corners.any_normals &&
      !(mesh.normals.size() == mesh.positions.size() &&
        agree_per_vertex(corners.normals, corners.vertices, mesh.positions.size())))
    mesh.corner_normals = corners.normals;
  // Texture coordinates per corner only when every corner has one (else OpenMesh's stay).
  if (corners.any_texcoords &&
      std::all_of(corners.has_texcoord.begin(), corners.has_texcoord.end(),
                  [](uint8_t h) { return h != 0; }) &&
      !(mesh.texcoords.size() == mesh.positions.size() &&
        agree_per_vertex(corners.texcoords, corners.vertices, mesh.positions.size())))
    mesh.corner_texcoords = corners.texcoords;
  if (corners.any_smoothing) mesh.smoothing_groups = corners.smoothing_groups;
  if (!corners.material_names.empty()) {
    mesh.materials =
        obj_materials(obj_path, corners.material_libraries, corners.material_names, warnings);
    // Faces before any usemtl take a default material of their own.
    mesh.face_materials = corners.face_materials;
    if (std::find(mesh.face_materials.begin(), mesh.face_materials.end(), ~0u) !=
        mesh.face_materials.end()) {
      for (uint32_t& m : mesh.face_materials)
        if (m == ~0u) m = uint32_t(mesh.materials.size());
      mesh.materials.push_back(MeshMaterial::named("(none)"));
    }
  }
  return true;
}

}  // namespace penumbra::geometry
