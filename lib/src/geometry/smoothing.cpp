// Per-corner normals to per-vertex ones (smoothing.h): each corner gets a key saying which
// normal it shares with the other corners of its vertex, then a vertex is copied once per key.

#include "penumbra/smoothing.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace penumbra {

const char* describe(NormalSource source) {
  switch (source) {
    case NormalSource::flat:
      return "flat (facet normals)";
    case NormalSource::file_corners:
      return "per corner, from the file";
    case NormalSource::file_vertices:
      return "per vertex, from the file";
    case NormalSource::smoothing_groups:
      return "from the file's smoothing groups";
    case NormalSource::auto_smooth:
      return "auto-smooth";
  }
  return "";
}

namespace {

constexpr uint64_t kNoKey = ~uint64_t(0);

// A corner's identity for splitting: which normal it takes and which texture coordinate.
struct CornerKey {
  uint64_t normal = 0, texcoord = kNoKey;
  bool operator==(const CornerKey& o) const { return normal == o.normal && texcoord == o.texcoord; }
};

struct VertexKey {
  uint32_t vertex;
  CornerKey key;
  bool operator==(const VertexKey& o) const { return vertex == o.vertex && key == o.key; }
};

struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    uint64_t h = k.vertex * 0x9E3779B97F4A7C15ull;
    h ^= k.key.normal + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
    h ^= k.key.texcoord + 0x8CB92BA72F3D8DD7ull + (h << 6) + (h >> 2);
    return size_t(h);
  }
};

uint64_t bits_of(TexCoord t) {
  uint32_t u, v;
  std::memcpy(&u, &t.u, 4);
  std::memcpy(&v, &t.v, 4);
  return (uint64_t(u) << 32) | v;
}

// Union-find over corners with path halving.
struct CornerSets {
  std::vector<uint32_t> parent;
  explicit CornerSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  }
  void join(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Newell's area vector of every face: its normal times twice its area (a fan's triangles'
// cross products summed), so that a polygon weighs as its triangles would.
std::vector<Vec3> face_area_vectors(const PolygonMesh& mesh) {
  std::vector<Vec3> out(mesh.face_count());
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    const uint32_t* v = mesh.face(f);
    const Vec3 p0 = mesh.positions[v[0]];
    Vec3 n{0, 0, 0};
    for (size_t k = 2; k < mesh.face_size(f); ++k)
      n = n + cross(mesh.positions[v[k - 1]] - p0, mesh.positions[v[k]] - p0);
    out[f] = n;
  }
  return out;
}

Vec3 unit_or(Vec3 n, Vec3 fallback) {
  const float l = length(n);
  return l > 0 && std::isfinite(l) ? n / l : fallback;
}

// The angle between two faces' area vectors in degrees; 0 when either has no area (it has no
// direction to disagree with).
float dihedral_degrees(Vec3 a, Vec3 b) {
  const float la = length(a), lb = length(b);
  if (!(la > 0) || !(lb > 0)) return 0;
  const float c = std::clamp(dot(a, b) / (la * lb), -1.0f, 1.0f);
  return float(std::acos(double(c)) * 180.0 / M_PI);
}

// The edges two or more faces share, each as a run of the corners that name it (an edge is
// named by the corner at its start). Bucketed by the edge's lower vertex, then matched within
// the bucket (a few entries): linear time, where sorting every edge took most of a large
// mesh's smoothing.
struct SharedEdges {
  std::vector<uint32_t> corners;                    // grouped by edge
  std::vector<std::pair<uint32_t, uint32_t>> runs;  // [begin, end) into corners, 2+ long
};

// `stride` > 1: only the edges whose lower vertex is a multiple of it (a sample, for the
// auto-smooth decision on a large mesh).
SharedEdges shared_edges(const PolygonMesh& mesh, const std::vector<uint32_t>& face_of,
                         uint32_t stride = 1) {
  const size_t corners = mesh.face_indices.size();
  const auto ends = [&](uint32_t c) {
    const uint32_t f = face_of[c];
    const uint32_t next = c + 1 < mesh.face_offsets[f + 1] ? c + 1 : mesh.face_offsets[f];
    const uint32_t a = mesh.face_indices[c], b = mesh.face_indices[next];
    return std::pair{std::min(a, b), std::max(a, b)};
  };
  const size_t buckets = mesh.positions.size() / stride + 1;
  std::vector<uint32_t> start(buckets + 1, 0);
  for (uint32_t c = 0; c < corners; ++c)
    if (const uint32_t lo = ends(c).first; lo % stride == 0) ++start[lo / stride + 1];
  for (size_t v = 0; v < buckets; ++v) start[v + 1] += start[v];
  std::vector<std::pair<uint32_t, uint32_t>> bucket(start.back());  // (upper vertex, corner)
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t c = 0; c < corners; ++c) {
      const auto [lo, hi] = ends(c);
      if (lo % stride == 0) bucket[fill[lo / stride]++] = {hi, c};
    }
  }
  SharedEdges out;
  out.corners.resize(bucket.size());
  for (size_t v = 0; v < buckets; ++v) {
    auto* first = bucket.data() + start[v];
    auto* last = bucket.data() + start[v + 1];
    std::sort(first, last);
    for (auto* i = first; i < last;) {
      auto* j = i + 1;
      while (j < last && j->first == i->first) ++j;
      if (j - i >= 2)
        out.runs.emplace_back(uint32_t(i - bucket.data()), uint32_t(j - bucket.data()));
      i = j;
    }
  }
  for (size_t i = 0; i < bucket.size(); ++i) out.corners[i] = bucket[i].second;
  return out;
}

// Rule 4's crease angle: the one given, else 30 degrees where it tells the mesh's edges apart
// cleanly. Modelled meshes (a box, a cylinder, a staircase) have edges far from it on both
// sides; a scan's or a decimated mesh's angles spread through it, and a crease would cut their
// surface into facets along noise, so they are smoothed everywhere (180).
float crease_angle(const SharedEdges& edges, const std::vector<uint32_t>& face_of,
                   const std::vector<Vec3>& area, const SmoothingOptions& options,
                   SmoothingReport& report) {
  if (options.smooth_angle_degrees) return *options.smooth_angle_degrees;
  const float crease = kAutoSmoothAngle;
  size_t near = 0;
  for (auto [i, j] : edges.runs) {
    const float angle =
        dihedral_degrees(area[face_of[edges.corners[i]]], area[face_of[edges.corners[i + 1]]]);
    near += angle > 0.5f * crease + 0.01f && angle < 1.5f * crease - 0.01f;
  }
  report.near_crease = edges.runs.empty() ? 0 : double(near) / double(edges.runs.size());
  return report.near_crease > kAutoCreaseNearShare ? 180 : crease;
}

// Joins the corners that rules 3 and 4 make smooth: across each edge two faces share, the
// corners of each end vertex. Counts the sharp edges in the report.
void join_smooth_corners(const PolygonMesh& mesh, const std::vector<uint32_t>& face_of,
                         const std::vector<Vec3>& area, const SharedEdges& edges, float crease,
                         bool use_groups, CornerSets& sets, SmoothingReport& report) {
  const size_t corners = mesh.face_indices.size();
  const auto next = [&](uint32_t c) {
    return c + 1 < mesh.face_offsets[face_of[c] + 1] ? c + 1 : mesh.face_offsets[face_of[c]];
  };
  if (!use_groups && crease >= 180) {
    // Every edge smooth: one normal a vertex, even where fans meet only at it (a pole, a
    // non-manifold vertex), as smooth vertex normals have always been.
    std::vector<uint32_t> first(mesh.positions.size(), ~0u);
    for (uint32_t c = 0; c < corners; ++c) {
      uint32_t& f = first[mesh.face_indices[c]];
      if (f == ~0u) f = c;
      sets.join(f, c);
    }
    return;
  }

  for (auto [i, j] : edges.runs) {
    // A non-manifold edge (three or more faces) joins each pair that is smooth.
    bool any_sharp = false;
    for (size_t x = i; x < j; ++x)
      for (size_t y = x + 1; y < j && y < x + 8; ++y) {
        const uint32_t c1 = edges.corners[x], c2 = edges.corners[y];
        const uint32_t f1 = face_of[c1], f2 = face_of[c2];
        if (f1 == f2) continue;
        const bool smooth = use_groups
                                ? mesh.smoothing_groups[f1] != 0 &&
                                      mesh.smoothing_groups[f1] == mesh.smoothing_groups[f2]
                                : crease >= 180 || dihedral_degrees(area[f1], area[f2]) <= crease;
        if (!smooth) {
          any_sharp = true;
          continue;
        }
        if (mesh.face_indices[c1] == mesh.face_indices[c2]) {
          sets.join(c1, c2), sets.join(next(c1), next(c2));
        } else {
          sets.join(c1, next(c2)), sets.join(next(c1), c2);
        }
      }
    report.sharp_edges += any_sharp;
  }
}

// The file's corner normals, normalised, each keyed by its bits (equal normals share a key,
// with the top bit set); those of no length get kNoKey. Returns whether any had none.
bool key_file_corner_normals(const PolygonMesh& mesh, std::vector<Vec3>& normal,
                             std::vector<CornerKey>& keys) {
  const size_t corners = mesh.face_indices.size();
  bool need_smoothing = false;
  std::unordered_map<VertexKey, uint64_t, VertexKeyHash> normal_ids;  // by the normal's bits
  for (uint32_t c = 0; c < corners; ++c) {
    const Vec3 n = mesh.corner_normals[c];
    const float l = length(n);
    if (!(l > 1e-6f) || !std::isfinite(l)) {
      need_smoothing = true;
      keys[c].normal = kNoKey;
      continue;
    }
    normal[c] = n / l;
    VertexKey bits{};
    std::memcpy(&bits.vertex, &normal[c].x, 4);
    uint32_t y, z;
    std::memcpy(&y, &normal[c].y, 4), std::memcpy(&z, &normal[c].z, 4);
    bits.key = {uint64_t(y), uint64_t(z)};
    keys[c].normal =
        (uint64_t(1) << 63) | normal_ids.emplace(bits, normal_ids.size()).first->second;
  }
  return need_smoothing;
}

// One vertex per (vertex, key) of its corners, with the corner's normal; the first key a vertex
// meets keeps its index. Texture coordinates and colours follow the copies.
void split_vertices_by_key(PolygonMesh& mesh, const std::vector<Vec3>& normal,
                           const std::vector<CornerKey>& keys, bool corner_texcoords) {
  const Vec3 up{0, 1, 0};
  const size_t corners = mesh.face_indices.size();
  const size_t n = mesh.positions.size();
  std::vector<CornerKey> first(n, CornerKey{kNoKey, kNoKey});
  std::vector<uint8_t> seen(n, 0);
  std::unordered_map<VertexKey, uint32_t, VertexKeyHash> copies;
  std::vector<Vec3> normals(n, up);
  const bool texcoords = mesh.texcoords.size() == n;
  const bool colors = mesh.colors.size() == n;
  if (corner_texcoords && !texcoords) mesh.texcoords.assign(n, TexCoord{});
  for (uint32_t c = 0; c < corners; ++c) {
    const uint32_t v = mesh.face_indices[c];
    uint32_t out = v;
    if (!seen[v]) {
      seen[v] = 1, first[v] = keys[c];
      normals[v] = normal[c];
      if (corner_texcoords) mesh.texcoords[v] = mesh.corner_texcoords[c];
    } else if (!(first[v] == keys[c])) {
      auto [it, added] = copies.try_emplace(VertexKey{v, keys[c]}, uint32_t(mesh.positions.size()));
      out = it->second;
      if (added) {
        mesh.positions.push_back(mesh.positions[v]);
        normals.push_back(normal[c]);
        if (texcoords || corner_texcoords)
          mesh.texcoords.push_back(corner_texcoords ? mesh.corner_texcoords[c] : mesh.texcoords[v]);
        if (colors) mesh.colors.push_back(mesh.colors[v]);
      }
    }
    mesh.face_indices[c] = out;
  }
  mesh.normals = std::move(normals);
}

}  // namespace

SmoothingReport resolve_normals(PolygonMesh& mesh, const SmoothingOptions& options) {
  SmoothingReport report;
  const size_t corners = mesh.face_indices.size();
  const bool corner_normals = mesh.corner_normals.size() == corners && corners > 0;
  const bool corner_texcoords = mesh.corner_texcoords.size() == corners && corners > 0;
  const bool groups = mesh.smoothing_groups.size() == mesh.face_count();
  const bool vertex_normals = mesh.normals.size() == mesh.positions.size();

  if (options.flat) {
    report.source = NormalSource::flat;
  } else if (corner_normals) {
    report.source = NormalSource::file_corners;
  } else if (vertex_normals) {
    report.source = NormalSource::file_vertices;
  } else if (groups) {
    report.source = NormalSource::smoothing_groups;
  } else {
    report.source = NormalSource::auto_smooth;
  }
  // The file's vertex normals need no corners, unless texture seams split vertices.
  if (report.source == NormalSource::file_vertices && !corner_texcoords) {
    mesh.corner_normals.clear(), mesh.corner_texcoords.clear(), mesh.smoothing_groups.clear();
    return report;
  }

  std::vector<uint32_t> face_of(corners);
  for (uint32_t f = 0; f < mesh.face_count(); ++f)
    std::fill(face_of.begin() + mesh.face_offsets[f], face_of.begin() + mesh.face_offsets[f + 1],
              f);
  const std::vector<Vec3> area = face_area_vectors(mesh);
  const Vec3 up{0, 1, 0};  // a vertex of degenerate faces only: any unit vector

  // Rule 4 needs the shared edges; when it smooths every edge, the vertex normals are the sums
  // of their faces' area vectors, with nothing to split.
  std::optional<SharedEdges> edges;
  float crease = 180;
  if (report.source == NormalSource::auto_smooth) {
    // The decision needs only the share of edges near the crease: on a large mesh, a sample of
    // an eighth of them (over 12,000 edges) tells it within a few tenths of a percent.
    const uint32_t stride = !options.smooth_angle_degrees && corners > 300000 ? 8 : 1;
    edges = shared_edges(mesh, face_of, stride);
    crease = crease_angle(*edges, face_of, area, options, report);
    if (stride > 1 && crease < 180) edges = shared_edges(mesh, face_of);
  }
  if (report.source == NormalSource::auto_smooth && crease >= 180 && !corner_texcoords) {
    std::vector<Vec3> sum(mesh.positions.size(), Vec3{0, 0, 0});
    for (uint32_t c = 0; c < corners; ++c)
      sum[mesh.face_indices[c]] = sum[mesh.face_indices[c]] + area[face_of[c]];
    for (Vec3& n : sum) n = unit_or(n, up);
    mesh.normals = std::move(sum);
    mesh.smoothing_groups.clear();
    report.smooth_angle_degrees = crease;
    return report;
  }

  // Each corner's normal, and the key it shares with the corners of its vertex that have it.
  std::vector<Vec3> normal(corners);
  std::vector<CornerKey> keys(corners);
  if (report.source == NormalSource::flat) {
    for (uint32_t c = 0; c < corners; ++c)
      normal[c] = unit_or(area[face_of[c]], up), keys[c].normal = face_of[c];
  } else if (report.source == NormalSource::file_vertices) {
    for (uint32_t c = 0; c < corners; ++c) {
      const uint32_t v = mesh.face_indices[c];
      normal[c] = mesh.normals[v], keys[c].normal = v;
    }
  } else {
    // The file's corner normals (equal ones share a key); the corners without one take rule 3
    // or 4's, whose keys are corner indices (below 2^32, so never equal to a normal's).
    bool need_smoothing = !corner_normals;
    if (corner_normals) need_smoothing = key_file_corner_normals(mesh, normal, keys);
    if (need_smoothing) {
      CornerSets sets(corners);
      if (!edges) {
        edges = shared_edges(mesh, face_of);
        if (!groups) crease = crease_angle(*edges, face_of, area, options, report);
      }
      join_smooth_corners(mesh, face_of, area, *edges, crease, groups, sets, report);
      std::vector<Vec3> sum(corners, Vec3{0, 0, 0});
      for (uint32_t c = 0; c < corners; ++c)
        sum[sets.find(c)] = sum[sets.find(c)] + area[face_of[c]];
      for (uint32_t c = 0; c < corners; ++c) {
        if (corner_normals && keys[c].normal != kNoKey) continue;
        const uint32_t root = sets.find(c);
        normal[c] = unit_or(sum[root], up);
        keys[c].normal = root;
      }
    }
  }
  if (corner_texcoords)
    for (uint32_t c = 0; c < corners; ++c) keys[c].texcoord = bits_of(mesh.corner_texcoords[c]);

  const size_t n = mesh.positions.size();
  split_vertices_by_key(mesh, normal, keys, corner_texcoords);
  report.smooth_angle_degrees = crease;
  report.split_vertices = mesh.positions.size() - n;
  mesh.corner_normals.clear(), mesh.corner_texcoords.clear(), mesh.smoothing_groups.clear();
  return report;
}

}  // namespace penumbra
