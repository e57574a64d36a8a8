// glTF 2.0 through tinygltf (gltf_reader.h). tinygltf parses the JSON and loads the buffers
// through the callbacks below; everything read out of a buffer is checked here.

#include "gltf_reader.h"

#include <tiny_gltf.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include "penumbra/error.h"
#include "penumbra/input_file.h"
#include "penumbra/math.h"
#include "penumbra/text.h"

namespace penumbra::geometry {
namespace {

using Matrix = std::array<double, 16>;  // column-major, as glTF writes it

Matrix identity() {
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix c{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[col * 4 + k];
      c[col * 4 + row] = s;
    }
  return c;
}

// A node's local transform: its matrix, or translation * rotation * scale.
Matrix local_transform(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    Matrix m;
    std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
    return m;
  }
  Matrix t = identity(), r = identity(), s = identity();
  if (node.translation.size() == 3)
    t[12] = node.translation[0], t[13] = node.translation[1], t[14] = node.translation[2];
  if (node.scale.size() == 3) s[0] = node.scale[0], s[5] = node.scale[1], s[10] = node.scale[2];
  if (node.rotation.size() == 4) {
    const double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2],
                 w = node.rotation[3];
    r = {1 - 2 * (y * y + z * z),
         2 * (x * y + z * w),
         2 * (x * z - y * w),
         0,
         2 * (x * y - z * w),
         1 - 2 * (x * x + z * z),
         2 * (y * z + x * w),
         0,
         2 * (x * z + y * w),
         2 * (y * z - x * w),
         1 - 2 * (x * x + y * y),
         0,
         0,
         0,
         0,
         1};
  }
  return multiply(t, multiply(r, s));
}

Vec3 transform_point(const Matrix& m, Vec3 p) {
  return {float(m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12]),
          float(m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13]),
          float(m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14])};
}

Vec3 transform_vector(const Matrix& m, Vec3 v) {
  return {float(m[0] * v.x + m[4] * v.y + m[8] * v.z), float(m[1] * v.x + m[5] * v.y + m[9] * v.z),
          float(m[2] * v.x + m[6] * v.y + m[10] * v.z)};
}

double determinant3(const Matrix& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
         m[8] * (m[1] * m[6] - m[5] * m[2]);
}

// The inverse transpose of the upper 3x3 (for normals), as a Matrix without translation.
Matrix normal_matrix(const Matrix& m) {
  const double d = determinant3(m);
  Matrix n{};
  const auto at = [&](int r, int c) { return m[c * 4 + r]; };
  // Cofactors of the 3x3 divided by the determinant: the inverse's transpose.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
      n[c * 4 + r] = (at(r1, c1) * at(r2, c2) - at(r1, c2) * at(r2, c1)) / d;
    }
  n[15] = 1;
  return n;
}

// Accessor `index`, which must exist and not be sparse.
const tinygltf::Accessor& accessor(const tinygltf::Model& model, int index, const std::string& path,
                                   const std::string& where) {
  if (index < 0 || size_t(index) >= model.accessors.size())
    throw InputError(path, where, "no such accessor");
  const tinygltf::Accessor& a = model.accessors[size_t(index)];
  if (a.sparse.isSparse) throw InputError(path, where, "sparse accessors are not supported");
  return a;
}

// Where accessor `a`'s elements of `element` bytes lie: its first byte and its stride, every
// element checked to lie inside its buffer view and its buffer. (A count larger than the buffer
// is refused before anything is multiplied or allocated by it.)
struct AccessorBytes {
  const unsigned char* first = nullptr;
  uint64_t stride = 0;
};

AccessorBytes accessor_bytes(const tinygltf::Model& model, const tinygltf::Accessor& a,
                             uint64_t element, const std::string& path, const std::string& where) {
  if (a.bufferView < 0 || size_t(a.bufferView) >= model.bufferViews.size())
    throw InputError(path, where, "its buffer view does not exist");
  const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
    throw InputError(path, where, "its buffer does not exist");
  const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
  const int stride = a.ByteStride(view);
  if (stride <= 0) throw InputError(path, where, "invalid byte stride");
  const uint64_t begin = uint64_t(view.byteOffset) + a.byteOffset;
  if (a.count > data.size() || begin > data.size())
    throw InputError(path, where, "reaches past the end of its buffer");
  const uint64_t span = uint64_t(stride) * (a.count - 1) + element;  // a.count >= 1 here
  if (a.byteOffset + span > view.byteLength || begin + span > data.size())
    throw InputError(path, where, "reaches past the end of its buffer");
  return {data.data() + begin, uint64_t(stride)};
}

// Reads accessor `index` as `width` floats per element (normalised integers mapped to [0, 1]).
// Throws InputError naming the accessor when it lies outside its buffer.
std::vector<float> read_floats(const tinygltf::Model& model, int index, int width,
                               const std::string& path, const std::string& what) {
  const std::string where = "accessor " + std::to_string(index) + " (" + what + ")";
  const tinygltf::Accessor& a = accessor(model, index, path, where);
  const int components = tinygltf::GetNumComponentsInType(uint32_t(a.type));
  const int size = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  if (components < width || size <= 0)
    throw InputError(path, where,
                     "has " + std::to_string(components) + " components of type " +
                         std::to_string(a.componentType) + ", " + std::to_string(width) +
                         " expected");
  if (a.count == 0) return {};
  if (a.bufferView < 0) return std::vector<float>(a.count * size_t(width), 0.0f);  // the spec
  const AccessorBytes bytes =
      accessor_bytes(model, a, uint64_t(components) * uint64_t(size), path, where);
  std::vector<float> out(a.count * size_t(width), 0.0f);
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = bytes.first + bytes.stride * i;
    for (int k = 0; k < width; ++k) {
      const unsigned char* c = p + size_t(k) * size_t(size);
      float v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&v, c, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = float(*c) / (a.normalized ? 255.0f : 1);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t s;
          std::memcpy(&s, c, 2);
          v = float(s) / (a.normalized ? 65535.0f : 1);
          break;
        }
        default:
          throw InputError(path, where,
                           "component type " + std::to_string(a.componentType) + " is not read");
      }
      if (!std::isfinite(v)) throw InputError(path, where, "holds a value that is not finite");
      out[i * size_t(width) + size_t(k)] = v;
    }
  }
  return out;
}

// A primitive's indices (or 0..count-1 without any).
std::vector<uint32_t> read_indices(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                                   size_t vertex_count, const std::string& path) {
  std::vector<uint32_t> out;
  if (prim.indices < 0) {
    out.resize(vertex_count);
    for (size_t i = 0; i < vertex_count; ++i) out[i] = uint32_t(i);
    return out;
  }
  const std::string where = "accessor " + std::to_string(prim.indices) + " (indices)";
  const tinygltf::Accessor& a = accessor(model, prim.indices, path, where);
  if (a.type != TINYGLTF_TYPE_SCALAR) throw InputError(path, where, "indices must be scalars");
  const int size = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  if (size != 1 && size != 2 && size != 4)
    throw InputError(path, where, "index type " + std::to_string(a.componentType) + " is not read");
  if (a.count == 0) return out;
  const AccessorBytes bytes = accessor_bytes(model, a, uint64_t(size), path, where);
  out.resize(a.count);
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = bytes.first + bytes.stride * i;
    uint32_t v = 0;
    if (size == 1) v = *p;
    if (size == 2) v = uint32_t(p[0]) | uint32_t(p[1]) << 8;
    if (size == 4) std::memcpy(&v, p, 4);
    if (v >= vertex_count)
      throw InputError(path, where,
                       "index " + std::to_string(v) + " beyond the " +
                           std::to_string(vertex_count) + " vertices");
    out[i] = v;
  }
  return out;
}

// Buffers and images are read only as regular files, named from the glTF's folder, within the
// memory budget: a URI cannot make the reader block on a FIFO or read a device forever.
struct FileAccess {
  std::string gltf;
  std::vector<std::string>* files;
};

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& file,
                     void* user) {
  FileAccess& access = *static_cast<FileAccess*>(user);
  try {
    require_regular_input(file);
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec) throw InputError(file, "", "cannot read: " + ec.message());
    require_memory(double(size), 0.5, file, "reading it");
    std::ifstream in(file, std::ios::binary);
    out->resize(size);
    if (size && !in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size)))
      throw InputError(file, "", "cannot read it whole");
    access.files->push_back(file);
    return true;
  } catch (const std::exception& e) {
    if (err) *err += e.what();
    return false;
  }
}

bool file_exists(const std::string& file, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(file, ec);
}

std::string same_path(const std::string& file, void*) {
  return file;  // no ~ or $VAR expansion: a URI names a file beside the glTF
}

bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "writing is not allowed";
  return false;
}

// Images are not decoded by tinygltf: base colour textures are named by their URI.
// Images are not decoded by tinygltf: their encoded bytes are kept (an image embedded in a .glb
// or a data: URI has no file to read), for the colour stage's readers.
bool keep_image_undecoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                          const unsigned char* bytes, int size, void*) {
  if (image && bytes && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

// sRGB encoding of a linear colour (glTF vertex colours are linear; meshes hold them encoded).
float encode(float v) {
  return float(srgb_encode(double(v)));
}

}  // namespace

namespace {

// Reads the file into tinygltf's model: a .glb's header checked first, tinygltf's exceptions as
// InputErrors.
tinygltf::Model load_model(const std::string& path, GltfContents& out, std::string& warn) {
  tinygltf::TinyGLTF loader;
  FileAccess access{path, &out.files};
  loader.SetFsCallbacks({&file_exists, &same_path, &read_whole_file, &refuse_write, &access});
  loader.SetImageLoader(&keep_image_undecoded, nullptr);
  tinygltf::Model model;
  std::string err;
  const bool binary = file_extension(path) == "glb";
  {
    // A .glb begins with its 12-byte header ("glTF", version, length); tinygltf 2.7 reads an
    // empty or shorter file out of range (std::out_of_range from a vector's at()).
    std::ifstream in(path, std::ios::binary);
    char magic[4] = {};
    if (binary && !(in.read(magic, 4) && std::string(magic, 4) == "glTF"))
      throw InputError(path, "", "not a binary glTF (it does not begin with \"glTF\")");
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec) require_memory(4.0 * double(size), 0.5, path, "reading it");
  }
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // tinygltf's own checks throw on some malformed input instead of returning false.
    throw InputError(path, "", std::string("cannot read glTF: malformed (") + e.what() + ")");
  }
  if (!ok) {
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    throw InputError(path, "", "cannot read glTF: " + (err.empty() ? "malformed" : err));
  }
  return model;
}

// A glTF material as the mesh's: base colour factor and opacity, and its base colour texture
// (a file beside it, or an embedded PNG; other embedded types are listed in `unreadable`).
MeshMaterial read_material(const tinygltf::Model& model, size_t i, const std::string& path,
                           std::vector<std::string>& unreadable) {
  const tinygltf::Material& m = model.materials[i];
  MeshMaterial mat;
  mat.name = m.name.empty() ? "material " + std::to_string(i) : m.name;
  const auto& f = m.pbrMetallicRoughness.baseColorFactor;
  if (f.size() == 4) {
    const Vec3 c{float(f[0]), float(f[1]), float(f[2])};
    mat.diffuse = is_finite(c) ? min(max(c, Vec3{0, 0, 0}), Vec3{1, 1, 1}) : Vec3{0.8f, 0.8f, 0.8f};
    mat.opacity = std::isfinite(f[3]) ? float(std::clamp(f[3], 0.0, 1.0)) : 1.0f;
  }
  mat.has_diffuse = true;
  // The metallic-roughness model as glTF defines it: a dielectric's F0 is 0.04 (index 1.5;
  // KHR_materials_specular and _ior are not read), the factors default to 1.
  const auto unit = [](double v) {
    return std::isfinite(v) ? float(std::clamp(v, 0.0, 1.0)) : 1.0f;
  };
  mat.has_specular = true;
  mat.metallic = unit(m.pbrMetallicRoughness.metallicFactor);
  mat.roughness = unit(m.pbrMetallicRoughness.roughnessFactor);
  mat.specular = 0.04f;
  if (m.emissiveFactor.size() == 3) {
    const Vec3 e{float(m.emissiveFactor[0]), float(m.emissiveFactor[1]),
                 float(m.emissiveFactor[2])};
    if (is_finite(e)) mat.emission = max(e, Vec3{0, 0, 0});
  }
  const int texture = m.pbrMetallicRoughness.baseColorTexture.index;
  if (texture < 0 || size_t(texture) >= model.textures.size()) return mat;
  const int source = model.textures[size_t(texture)].source;
  if (source < 0 || size_t(source) >= model.images.size()) return mat;
  const tinygltf::Image& image = model.images[size_t(source)];
  if (!image.uri.empty() && image.uri.rfind("data:", 0) != 0) {
    mat.diffuse_map = (std::filesystem::path(path).parent_path() / image.uri).string();
  } else if (image.mimeType == "image/png" && !image.image.empty()) {
    // Embedded: its bytes, named as the file and image they came from.
    mat.diffuse_map = path + "#image" + std::to_string(source) + ".png";
    mat.diffuse_map_data =
        std::make_shared<const std::vector<uint8_t>>(image.image.begin(), image.image.end());
  } else {
    unreadable.push_back(mat.name + " (" + image.mimeType + ")");
  }
  return mat;
}

// The nodes a scene starts from: the default scene's, or without one every node no other node
// has as a child.
std::vector<int> root_nodes(const tinygltf::Model& model) {
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (size_t(scene) < model.scenes.size()) return model.scenes[size_t(scene)].nodes;
  std::vector<int> roots;
  std::vector<bool> child(model.nodes.size(), false);
  for (const auto& n : model.nodes)
    for (int c : n.children)
      if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = true;
  for (size_t i = 0; i < model.nodes.size(); ++i)
    if (!child[i]) roots.push_back(int(i));
  return roots;
}

// The walk of the node tree into one mesh in world space.
class NodeWalk {
 public:
  NodeWalk(const tinygltf::Model& model, const std::string& path, GltfContents& out)
      : model_(model), path_(path), out_(out), mesh_(out.mesh) {
    default_material_ = uint32_t(mesh_.materials.size());
  }

  void visit(int node_index, const Matrix& parent, int depth) {
    if (node_index < 0 || size_t(node_index) >= model_.nodes.size() || depth > 64)
      throw InputError(path_, "node " + std::to_string(node_index),
                       depth > 64 ? "nodes nest deeper than 64 (a cycle?)" : "no such node");
    const tinygltf::Node& node = model_.nodes[size_t(node_index)];
    const Matrix world = multiply(parent, local_transform(node));
    for (double x : world)
      if (!std::isfinite(x))
        throw InputError(path_, "node " + std::to_string(node_index), "transform is not finite");
    if (node.camera >= 0 && size_t(node.camera) < model_.cameras.size())
      take_camera(model_.cameras[size_t(node.camera)], world);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model_.meshes.size())
        throw InputError(path_, "node " + std::to_string(node_index), "its mesh does not exist");
      const tinygltf::Mesh& m = model_.meshes[size_t(node.mesh)];
      for (size_t pi = 0; pi < m.primitives.size(); ++pi)
        add_primitive(m.primitives[pi], node_index, world,
                      "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi));
    }
    for (int child : node.children) visit(child, world, depth + 1);
  }

  // What not every primitive filled is dropped; the warnings of what was not rendered.
  void finish(const std::string& warn, const std::vector<std::string>& unreadable) {
    if (used_default_) mesh_.materials.push_back(MeshMaterial::named("(none)"));
    if (!all_normals_) mesh_.normals.clear();
    if (!all_texcoords_) mesh_.texcoords.clear();
    // Some primitives have colours: the others are white, so every face shows its own.
    if (!all_colors_ && !any_colors_) mesh_.colors.clear();
    if (mesh_.positions.empty() || mesh_.face_count() == 0)
      throw InputError(path_, "",
                       "the scene has no triangles" +
                           std::string(points_ || lines_ ? " (only points or lines)" : ""));
    // A normal of zero length (a broken file's) means the file's normals are not usable.
    for (Vec3 n : mesh_.normals)
      if (!(length(n) > 0.5f)) {
        mesh_.normals.clear();
        out_.warnings.push_back(path_ + ": some normals have no length; normals are computed");
        break;
      }
    if (points_ || lines_)
      out_.warnings.push_back(path_ + ": " + std::to_string(points_ + lines_) +
                              " primitives of points or lines are not rendered");
    if (cameras_unused_)
      out_.warnings.push_back(path_ + ": " + std::to_string(cameras_unused_) +
                              " camera(s) not used (the first perspective one is)");
    if (!model_.lights.empty())
      out_.warnings.push_back(path_ + ": its " + std::to_string(model_.lights.size()) +
                              " KHR_lights_punctual light(s) (point, spot, directional) are not "
                              "rendered: Penumbra's lights are linear and area lights");
    if (!unreadable.empty())
      out_.warnings.push_back(path_ +
                              ": base colour textures of a type the colour stage cannot read "
                              "(PNG and EXR it can); these take their base colour factor: " +
                              join(unreadable));
    if (!warn.empty()) out_.warnings.push_back(path_ + ": " + warn.substr(0, warn.find('\n')));
  }

 private:
  // The first perspective camera; a glTF camera looks along its -z with +y up.
  void take_camera(const tinygltf::Camera& c, const Matrix& world) {
    if (out_.camera || c.type != "perspective" || !(c.perspective.yfov > 0)) {
      ++cameras_unused_;
      return;
    }
    GltfCamera cam;
    cam.position = transform_point(world, {0, 0, 0});
    cam.look_at = cam.position + normalize(transform_vector(world, {0, 0, -1}));
    cam.up = normalize(transform_vector(world, {0, 1, 0}));
    cam.vertical_fov_degrees = float(c.perspective.yfov * 180 / kPi);
    cam.aspect_ratio = float(c.perspective.aspectRatio);
    out_.camera = cam;
  }

  void add_primitive(const tinygltf::Primitive& prim, int node_index, const Matrix& world,
                     const std::string& what) {
    if (prim.mode == TINYGLTF_MODE_POINTS) {
      ++points_;
      return;
    }
    if (prim.mode == TINYGLTF_MODE_LINE || prim.mode == TINYGLTF_MODE_LINE_LOOP ||
        prim.mode == TINYGLTF_MODE_LINE_STRIP) {
      ++lines_;
      return;
    }
    const auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) throw InputError(path_, what, "has no POSITION");
    // Primitives of one node that share their vertex accessors (one per material, as Blender
    // writes them) share their vertices.
    std::string key = std::to_string(node_index);
    for (const char* name : {"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0"}) {
      const auto a = prim.attributes.find(name);
      key += " " + std::to_string(a == prim.attributes.end() ? -1 : a->second);
    }
    auto shared = vertex_sets_.find(key);
    if (shared == vertex_sets_.end())
      shared = vertex_sets_.emplace(key, add_vertices(prim, pos->second, world, what)).first;
    const auto [base, n] = shared->second;
    add_faces(prim, base, n, determinant3(world) < 0, what);
  }

  // A primitive's vertices in world space, with their normals, texture coordinates and colours
  // where it has them: (first vertex, count).
  std::pair<size_t, size_t> add_vertices(const tinygltf::Primitive& prim, int position,
                                         const Matrix& world, const std::string& what) {
    const std::vector<float> p = read_floats(model_, position, 3, path_, what + " POSITION");
    const size_t n = p.size() / 3, base = mesh_.positions.size();
    if (base + n > 0xFFFFFFF0ull) throw InputError(path_, what, "too many vertices");
    for (size_t i = 0; i < n; ++i)
      mesh_.positions.push_back(transform_point(world, {p[3 * i], p[3 * i + 1], p[3 * i + 2]}));
    auto attribute = [&](const char* name, int size) {
      const auto a = prim.attributes.find(name);
      if (a == prim.attributes.end()) return std::vector<float>();
      std::vector<float> v = read_floats(model_, a->second, size, path_, what + " " + name);
      return v.size() == size_t(size) * n ? v : std::vector<float>();
    };
    const Matrix normals = normal_matrix(world);
    const std::vector<float> nv = attribute("NORMAL", 3), tv = attribute("TEXCOORD_0", 2),
                             cv = attribute("COLOR_0", 3);
    for (size_t i = 0; i < n && !nv.empty(); ++i) {
      const Vec3 t = transform_vector(normals, {nv[3 * i], nv[3 * i + 1], nv[3 * i + 2]});
      const float l = length(t);
      mesh_.normals.push_back(l > 0 ? t / l : Vec3{0, 0, 0});
    }
    // glTF's v runs down the image; the other formats' (OBJ's) up.
    for (size_t i = 0; i < n && !tv.empty(); ++i)
      mesh_.texcoords.push_back({tv[2 * i], 1 - tv[2 * i + 1]});
    for (size_t i = 0; i < n && !cv.empty(); ++i)
      mesh_.colors.push_back({encode(cv[3 * i]), encode(cv[3 * i + 1]), encode(cv[3 * i + 2])});
    all_normals_ &= !nv.empty(), all_texcoords_ &= !tv.empty(), all_colors_ &= !cv.empty();
    any_colors_ |= !cv.empty();
    // Arrays stay aligned with the positions while every primitive so far has them.
    if (!all_normals_) mesh_.normals.resize(mesh_.positions.size());
    if (!all_texcoords_) mesh_.texcoords.resize(mesh_.positions.size());
    if (!all_colors_) mesh_.colors.resize(mesh_.positions.size(), Vec3{1, 1, 1});
    return {base, n};
  }

  // A primitive's triangles (lists, strips or fans) over its vertices from `base`, wound the
  // other way under a mirroring transform.
  void add_faces(const tinygltf::Primitive& prim, size_t base, size_t n, bool mirrored,
                 const std::string& what) {
    const std::vector<uint32_t> idx = read_indices(model_, prim, n, path_);
    uint32_t material = default_material_;
    if (prim.material >= 0 && size_t(prim.material) < model_.materials.size())
      material = uint32_t(prim.material);
    else
      used_default_ = true;
    const auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (a == b || b == c || a == c) return;  // degenerate (strips' joins)
      uint32_t f[3] = {uint32_t(base) + a, uint32_t(base) + (mirrored ? c : b),
                       uint32_t(base) + (mirrored ? b : c)};
      mesh_.add_face(f, 3);
      mesh_.face_materials.push_back(material);
    };
    if (prim.mode == TINYGLTF_MODE_TRIANGLES || prim.mode == -1) {
      if (idx.size() % 3) throw InputError(path_, what, "index count is not a multiple of 3");
      for (size_t i = 0; i + 2 < idx.size(); i += 3) add(idx[i], idx[i + 1], idx[i + 2]);
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 0; i + 2 < idx.size(); ++i)
        i % 2 ? add(idx[i + 1], idx[i], idx[i + 2]) : add(idx[i], idx[i + 1], idx[i + 2]);
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t i = 1; i + 1 < idx.size(); ++i) add(idx[0], idx[i], idx[i + 1]);
    } else {
      throw InputError(path_, what, "unknown primitive mode " + std::to_string(prim.mode));
    }
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  GltfContents& out_;
  PolygonMesh& mesh_;
  uint32_t default_material_ = 0;
  bool used_default_ = false;
  size_t points_ = 0, lines_ = 0, cameras_unused_ = 0;
  bool all_normals_ = true, all_texcoords_ = true, all_colors_ = true, any_colors_ = false;
  std::map<std::string, std::pair<size_t, size_t>> vertex_sets_;  // key: (first vertex, count)
};

}  // namespace

GltfContents read_gltf(const std::string& path) {
  require_regular_input(path);
  GltfContents out;
  std::string warn;
  const tinygltf::Model model = load_model(path, out, warn);
  std::vector<std::string> unreadable;  // embedded textures of other types than PNG
  // Materials: one per glTF material, and a default for primitives without one.
  for (size_t i = 0; i < model.materials.size(); ++i)
    out.mesh.materials.push_back(read_material(model, i, path, unreadable));
  NodeWalk walk(model, path, out);
  for (int root : root_nodes(model)) walk.visit(root, identity(), 0);
  walk.finish(warn, unreadable);
  return out;
}

}  // namespace penumbra::geometry
