#include "declared_counts.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "number_parsing.h"
#include "penumbra/error.h"
#include "penumbra/math.h"
#include "penumbra/text.h"

namespace penumbra::geometry {
namespace {

uint64_t file_size_of(const std::string& path) {
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path, "", "cannot read: " + ec.message());
  return size;
}

bool is_index(std::string_view token, uint64_t limit, uint64_t* value = nullptr) {
  if (token.empty() || token.size() > 19) return false;
  for (char c : token)
    if (c < '0' || c > '9') return false;
  uint64_t v = 0;
  std::from_chars(token.data(), token.data() + token.size(), v);  // 19 digits always fit
  if (value) *value = v;
  return v < limit;
}

// Notes why OpenMesh would drop a face: a vertex used twice (degenerate: skipped with a
// warning) or an index out of range (an error, the first one named). `face` is 0-based;
// `where()` names it, called only when there is something to say (it runs for every face).
template <typename Where>
void note_face(DeclaredCounts& counts, const std::vector<int64_t>& face, uint64_t vertex_count,
               const Where& where) {
  for (size_t k = 0; k < face.size(); ++k)
    if (face[k] < 0 || uint64_t(face[k]) >= vertex_count) {
      if (counts.suspect_face.empty())
        counts.suspect_face = where() + " indexes vertex " + std::to_string(face[k] + 1) + " of " +
                              std::to_string(vertex_count);
      return;
    }
  for (size_t k = 0; k < face.size(); ++k)
    for (size_t j = 0; j < k; ++j)
      if (face[j] == face[k]) {
        if (counts.degenerate_faces++ == 0)
          counts.first_degenerate_face =
              where() + " uses vertex " + std::to_string(face[k] + 1) + " twice";
        return;
      }
}

// The largest polygon an ascii body may declare: OpenMesh allocates what the count says.
constexpr uint64_t kMaxPolygon = 1024;

// A PLY element as its header declares it: name, count, and which properties are lists and
// which list holds a face's vertices (other lists, such as MeshLab's per-face texcoord, are data).
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<bool> is_list;
  std::vector<bool> is_face_indices;
};

// The whitespace-separated tokens of a stream, read in large chunks: `in >> token` into a
// string cost 0.6 s on an 871k-triangle ascii PLY, this a fifth of it.
class Tokens {
 public:
  explicit Tokens(std::istream& in) : in_(in), buffer_(1 << 16) {}
  /// The next token, or false at the end. Valid until the next call.
  bool next(std::string_view& token) {
    spill_.clear();
    for (;;) {
      if (at_ == end_ && !fill()) {
        token = spill_;
        return !spill_.empty();
      }
      const char* data = buffer_.data();
      if (spill_.empty())
        while (at_ < end_ && is_space(data[at_])) ++at_;
      const size_t start = at_;
      while (at_ < end_ && !is_space(data[at_])) ++at_;
      if (at_ < end_) {  // the token ends in this chunk
        if (spill_.empty() && at_ > start) {
          token = std::string_view(data + start, at_ - start);
          return true;
        }
        spill_.append(data + start, at_ - start);
        if (!spill_.empty()) {
          token = spill_;
          return true;
        }
        continue;
      }
      spill_.append(data + start, at_ - start);  // it goes on in the next chunk
    }
  }

 private:
  static bool is_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }
  bool fill() {
    in_.read(buffer_.data(), std::streamsize(buffer_.size()));
    end_ = size_t(in_.gcount());
    at_ = 0;
    return end_ > 0;
  }
  std::istream& in_;
  std::vector<char> buffer_;
  size_t at_ = 0, end_ = 0;
  std::string spill_;
};

// A whole token that is a number as strtod reads it ("nan" and "inf" pass: finiteness is
// checked later).
bool is_number(std::string_view token, double* value = nullptr) {
  if (token.empty()) return false;
  // from_chars is several times faster and agrees wherever it reads the whole token; strtod
  // decides the rest (a leading '+', hexadecimal).
  double fast = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), fast);
  if (ec == std::errc() && ptr == token.data() + token.size()) {
    if (value) *value = fast;
    return true;
  }
  char small[128];
  std::string large;
  char* text = small;
  if (token.size() < sizeof small) {
    std::memcpy(small, token.data(), token.size());
    small[token.size()] = 0;
  } else {
    large.assign(token);
    text = large.data();
  }
  char* end = nullptr;
  const double x = std::strtod(text, &end);
  if (value) *value = x;
  return end == text + token.size();
}

std::string first_chars(std::string_view token) {
  return std::string(token.substr(0, 40));
}

// Every token of an ascii PLY body is a number, and lists have sane counts; the first face that
// indexes a missing vertex or repeats one is remembered in counts.suspect_face.
void check_ply_ascii_body(const std::string& path, std::istream& in,
                          const std::vector<PlyElement>& elements, DeclaredCounts& counts) {
  Tokens tokens(in);
  std::string_view token;
  std::vector<int64_t> face;
  for (const PlyElement& e : elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (size_t property = 0; property < e.is_list.size(); ++property) {
        const bool list = e.is_list[property];
        const bool indices = e.name == "face" && e.is_face_indices[property];
        auto where = [&] { return e.name + " " + std::to_string(i + 1); };
        uint64_t items = 1;
        if (list) {
          if (!tokens.next(token))
            throw InputError(path, where(), "the file ends early (truncated)");
          if (!is_index(token, kMaxPolygon + 1, &items))
            throw InputError(path, where(), "bad list count '" + first_chars(token) + "'");
        }
        face.clear();
        for (uint64_t k = 0; k < items; ++k) {
          double x = 0;
          if (!tokens.next(token))
            throw InputError(path, where(), "the file ends early (truncated)");
          if (!is_number(token, &x))
            throw InputError(path, where(), "not a number: '" + first_chars(token) + "'");
          // An index too large for int64 is simply out of range.
          if (indices) face.push_back(x >= 0 && x < 9e18 ? int64_t(x) : -1);
        }
        if (indices) note_face(counts, face, counts.vertices.value_or(0), where);
      }
}

DeclaredCounts read_ply(const std::string& path, uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0)
    throw InputError(path, "line 1", "not a PLY file (no 'ply' magic)");
  DeclaredCounts counts;
  uint64_t min_bytes = 0;  // the least the body can take for what the header declares
  std::string element;
  uint64_t element_count = 0;
  uint64_t element_bytes = 0;
  auto close_element = [&]() {
    // ascii elements take at least 2 bytes each ("0\n"); binary ones their fixed property sizes
    // (a face list at least its count byte and three indices).
    uint64_t per = counts.binary ? std::max<uint64_t>(element_bytes, 1) : 2;
    if (element_count > (UINT64_MAX / 16) / per)
      min_bytes = UINT64_MAX;
    else
      min_bytes += element_count * per;
  };
  std::vector<PlyElement> elements;
  int line_no = 1;
  bool ended = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    // OpenMesh's PLY reader trusts its header (a bad type name crashes it): every line is
    // checked here first.
    const std::string where = "line " + std::to_string(line_no);
    auto known_type = [&](const std::string& type) {
      if (ply_type_size(type) == 0)
        throw InputError(path, where, "unknown PLY property type '" + type.substr(0, 40) + "'");
      return ply_type_size(type);
    };
    if (keyword == "format") {
      std::string f, version;
      words >> f >> version;
      if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian")
        throw InputError(path, where, "unknown PLY format '" + f.substr(0, 40) + "'");
      if (version != "1.0") throw InputError(path, where, "unsupported PLY version");
      counts.binary = f != "ascii";
    } else if (keyword == "element") {
      if (!element.empty()) close_element();
      words >> element;
      if (element.empty() || !(words >> element_count))
        throw InputError(path, where, "element without a name and a count");
      element_bytes = 0;
      elements.push_back({element, element_count, {}, {}});
      if (element == "vertex") counts.vertices = element_count;
      if (element == "face") counts.faces = element_count;
    } else if (keyword == "property") {
      if (element.empty()) throw InputError(path, where, "property before any element");
      std::string type, name;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        element_bytes += known_type(count_type) + 3 * known_type(item_type);
        elements.back().is_list.push_back(true);
      } else {
        element_bytes += known_type(type);
        elements.back().is_list.push_back(false);
      }
      if (!(words >> name)) throw InputError(path, where, "property without a name");
      elements.back().is_face_indices.push_back(
          type == "list" && (name == "vertex_indices" || name == "vertex_index"));
    } else if (keyword == "end_header") {
      ended = true;
      break;
    } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
      throw InputError(path, where, "unknown PLY header keyword '" + keyword.substr(0, 40) + "'");
    }
    if (line_no > 10000) break;
  }
  if (!ended) throw InputError(path, "header", "PLY header has no end_header");
  if (!element.empty()) close_element();
  uint64_t header_bytes = uint64_t(in.tellg());
  if (min_bytes > size - std::min(size, header_bytes))
    throw InputError(path, "header",
                     "declares " + std::to_string(counts.vertices.value_or(0)) + " vertices and " +
                         std::to_string(counts.faces.value_or(0)) +
                         " faces, more than the file's " + std::to_string(size) +
                         " bytes can hold (truncated or corrupt)");
  // OpenMesh's ascii reader loops forever on a token that is not a number: check the body.
  if (!counts.binary) check_ply_ascii_body(path, in, elements, counts);
  return counts;
}

DeclaredCounts read_off(const std::string& path, uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  in >> magic;
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0)
    throw InputError(path, "line 1", "not an OFF file (no 'OFF' magic)");
  DeclaredCounts counts;
  std::string word;
  // OpenMesh reads the counts from the line after the magic; counts on the magic line make it
  // read garbage and allocate gigabytes.
  std::getline(in, word);
  if (word.find_first_not_of(" \t\r") != std::string::npos &&
      word.find("BINARY") == std::string::npos)
    throw InputError(path, "line 1", "the OFF magic must be alone on its line");
  if (word.find("BINARY") != std::string::npos) counts.binary = true;
  // Skip comments between the magic and the counts.
  while (in >> std::ws && in.peek() == '#') std::getline(in, word);
  uint64_t nv = 0, nf = 0;
  if (!(in >> nv >> nf)) throw InputError(path, "header", "OFF header has no vertex/face counts");
  if (nv == 0 || nf == 0)
    throw InputError(path, "header", "OFF header declares no vertices or faces");
  if (nv > size / 2 || nf > size / 2 || nv + nf > size / 2)
    throw InputError(path, "header",
                     "declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                         " faces, more than the file's " + std::to_string(size) +
                         " bytes can hold (truncated or corrupt)");
  counts.vertices = nv;
  counts.faces = nf;
  if (!counts.binary) {
    // OpenMesh's ascii reader loops forever on a token that is not a number: check the body,
    // a vertex or a face per line as OFF has it.
    std::string line, token;
    std::getline(in, line);  // the rest of the counts line
    int line_no = 0;
    auto next_line = [&](const std::string& what) {
      while (std::getline(in, line)) {
        ++line_no;
        line = line.substr(0, line.find('#'));  // a comment runs to the end of its line
        if (line.find_first_not_of(" \t\r") != std::string::npos) return;
      }
      throw InputError(path, what, "the file ends early (truncated)");
    };
    for (uint64_t v = 0; v < nv; ++v) {
      const std::string where = "vertex " + std::to_string(v + 1);
      next_line(where);
      std::istringstream words(line);
      int numbers = 0;
      while (words >> token) {
        if (!is_number(token))
          throw InputError(path, where, "not a number: '" + token.substr(0, 40) + "'");
        ++numbers;
      }
      if (numbers < 3) throw InputError(path, where, "fewer than 3 coordinates");
    }
    for (uint64_t f = 0; f < nf; ++f) {
      const std::string where = "face " + std::to_string(f + 1);
      next_line(where);
      std::istringstream words(line);
      uint64_t n = 0;
      if (!(words >> token) || !is_index(token, kMaxPolygon + 1, &n) || n < 3)
        throw InputError(path, where, "bad vertex count '" + token.substr(0, 40) + "'");
      std::vector<int64_t> face;
      for (uint64_t k = 0; k < n; ++k) {
        uint64_t index = 0;
        if (!(words >> token) || !is_index(token, nv, &index))
          throw InputError(path, where,
                           "vertex index '" + token.substr(0, 40) + "' missing or out of range");
        face.push_back(int64_t(index));
      }
      note_face(counts, face, nv, [&] { return where; });
      while (words >> token)  // an optional colour
        if (!is_number(token))
          throw InputError(path, where, "not a number: '" + token.substr(0, 40) + "'");
    }
  }
  return counts;
}

// Counts "v " and "f " lines. OBJ has no header, so this is the only way to know what it holds;
// the faces' indices are checked on the way, to name a face OpenMesh would drop.
DeclaredCounts read_obj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  DeclaredCounts counts;
  uint64_t v = 0, f = 0;
  bool groups = false;
  std::string line;
  std::vector<int64_t> face;
  for (uint64_t line_no = 1; std::getline(in, line); ++line_no) {
    size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || i + 1 >= line.size()) continue;
    if ((line[i + 1] == ' ' || line[i + 1] == '\t')) {
      if (line[i] == 'v') {
        ++v;
        // OpenMesh drops a vertex it cannot parse and renumbers the rest: catch it here. (strtod
        // on the line itself: this runs for every vertex of every OBJ.)
        const char* p = line.c_str() + i + 2;
        for (int k = 0; k < 3; ++k) {
          double x = 0;
          const char* end = parse_double(p, line.c_str() + line.size(), x);
          if (end == p || !std::isfinite(x) ||
              (*end && !std::isspace(static_cast<unsigned char>(*end))))
            throw InputError(path, "line " + std::to_string(line_no),
                             "vertex coordinate is not a finite number");
          if (!(std::fabs(float(x)) <= kMaxCoordinate))
            throw InputError(path, "line " + std::to_string(line_no),
                             "vertex coordinate " + shortest_text(x) +
                                 " is beyond +-1e17, the range a scene may use");
          p = end;
        }
      } else if (line[i] == 'f') {
        ++f;
        if (!counts.suspect_face.empty()) continue;
        face.clear();
        // "v", "v/vt", "v//vn", "v/vt/vn"; negative indices count back from the last vertex.
        for (const char* p = line.c_str() + i + 2;;) {
          long long index = 0;
          const char* end = parse_integer(p, line.c_str() + line.size(), index);
          if (end == p) break;
          face.push_back(index < 0 ? int64_t(v) + index : index - 1);
          p = end;
          while (*p && !std::isspace(static_cast<unsigned char>(*p))) ++p;  // the /vt/vn part
        }
        // OpenMesh's OBJ reader drops a face's repeated vertices (keeping the first of each) and
        // then a face of fewer than 3: that face is degenerate, the others are read as they are.
        for (size_t k = 0; k < face.size(); ++k)
          if (std::find(face.begin(), face.begin() + long(k), face[k]) != face.begin() + long(k))
            face.erase(face.begin() + long(k--));
        const auto where = [&] {
          return "face " + std::to_string(f) + " (line " + std::to_string(line_no) + ")";
        };
        if (face.size() < 3) {
          if (counts.degenerate_faces++ == 0)
            counts.first_degenerate_face = where() + " has fewer than 3 distinct vertices";
          continue;
        }
        // Checked against the vertices so far: OBJ faces may only use earlier vertices.
        note_face(counts, face, v, where);
      } else if (line[i] == 'g' || line[i] == 'o') {
        groups = true;
      } else if (line[i] == 's') {
        counts.obj_corner_data = true;
      }
    } else if (line[i] == 'v' && (line[i + 1] == 'n' || line[i + 1] == 't') &&
               i + 2 < line.size() && (line[i + 2] == ' ' || line[i + 2] == '\t')) {
      counts.obj_corner_data = true;
    } else if (line.compare(i, 7, "usemtl ") == 0 || line.compare(i, 7, "mtllib ") == 0) {
      counts.obj_corner_data = true;  // the second pass reads the faces' materials
    }
  }
  // What OpenMesh's mesh does not hold (its OBJ reader turns materials into face colours at
  // most), for a converter to say it was not kept.
  if (groups) counts.not_read.push_back("groups and objects (g, o)");
  counts.vertices = v;
  counts.faces = f;
  return counts;
}

DeclaredCounts read_stl(const std::string& path, uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  DeclaredCounts counts;
  std::vector<char> head(std::min<uint64_t>(size, 84));
  in.read(head.data(), std::streamsize(head.size()));
  // Binary STL has an 80-byte header and a 32-bit count; an ascii one begins "solid" and holds
  // "facet" keywords (some binary files begin "solid" too, so the size decides).
  uint32_t n = 0;
  if (size >= 84) {
    std::memcpy(&n, head.data() + 80, 4);
    if (84 + uint64_t(n) * 50 == size) {
      counts.binary = true;
      counts.faces = n;
      return counts;
    }
  }
  if (size >= 5 && std::string(head.data(), 5) == "solid") {
    // OpenMesh's ascii STL reader takes "nan", "abc" and "0.5x" as numbers and a loop of any
    // length as a triangle: every vertex is read here first, as OBJ's, PLY's and OFF's are.
    in.seekg(0);
    uint64_t facets = 0;
    int loop_vertices = -1;  // in a loop: its vertices so far
    std::string line;
    for (uint64_t line_no = 1; std::getline(in, line); ++line_no) {
      std::istringstream words(line);
      std::string word;
      if (!(words >> word)) continue;
      const std::string where = "line " + std::to_string(line_no);
      if (word == "outer") {
        loop_vertices = 0;
      } else if (word == "endloop") {
        if (loop_vertices != 3)
          throw InputError(path, where,
                           "a facet's loop has " + std::to_string(std::max(0, loop_vertices)) +
                               " vertices; STL facets are triangles (3)");
        loop_vertices = -1;
      } else if (word == "endfacet") {
        ++facets;
      } else if (word == "vertex") {
        if (loop_vertices < 0) throw InputError(path, where, "a vertex outside a facet's loop");
        ++loop_vertices;
        for (int k = 0; k < 3; ++k) {
          std::string token;
          if (!(words >> token)) throw InputError(path, where, "a vertex needs 3 coordinates");
          double x = 0;
          const char* end = parse_double(token.c_str(), token.c_str() + token.size(), x);
          if (end != token.c_str() + token.size() || !std::isfinite(x))
            throw InputError(path, where,
                             "vertex coordinate '" + token + "' is not a finite number");
          if (!(std::fabs(float(x)) <= kMaxCoordinate))
            throw InputError(path, where,
                             "vertex coordinate " + shortest_text(x) +
                                 " is beyond +-1e17, the range a scene may use");
        }
        if (std::string extra; words >> extra)
          throw InputError(path, where, "a vertex has more than 3 coordinates ('" + extra + "')");
      }
    }
    counts.faces = facets;
    return counts;
  }
  if (size >= 84)
    throw InputError(path, "header",
                     "binary STL declares " + std::to_string(n) + " triangles but the file has " +
                         std::to_string(size) + " bytes (truncated or corrupt)");
  throw InputError(path, "", "not an STL file (too short)");
}

}  // namespace

size_t ply_type_size(const std::string& type) {
  static const std::pair<const char*, size_t> sizes[] = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (auto& [name, size] : sizes)
    if (type == name) return size;
  return 0;
}

DeclaredCounts read_declared_counts(const std::string& path, const std::string& format) {
  uint64_t size = file_size_of(path);
  if (size == 0) throw InputError(path, "", "file is empty");
  if (format == "ply") return read_ply(path, size);
  if (format == "off") return read_off(path, size);
  if (format == "obj") return read_obj(path);
  if (format == "stl") return read_stl(path, size);
  // OM is OpenMesh's own binary format, read by the isolated helper; its counts are checked by
  // the faces read against the vertices read (check_polygon_mesh).
  if (format == "om") return {};
  // A built-in format without a pre-scan would skip the memory and face-count checks.
  throw Error(path + ": no header check for the built-in format '" + format + "'");
}

}  // namespace penumbra::geometry
