// .mtl files (obj_materials.h), as Wavefront's format and Blender's exporter write them.

#include "obj_materials.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "penumbra/input_file.h"
#include "penumbra/text.h"

namespace penumbra::geometry {
namespace {

struct Library {
  std::map<std::string, MeshMaterial> materials;
  std::set<std::string> unused_keywords;  // what the renderer does not use
  std::vector<std::string> problems;
  std::set<std::string> given_roughness;  // materials with a Pr, which wins over Ns
};

Library read_library(const std::string& path) {
  Library lib;
  std::ifstream in(path);
  MeshMaterial* current = nullptr;
  std::string line;
  for (size_t line_no = 1; std::getline(in, line); ++line_no) {
    std::istringstream l(line);
    std::string key;
    if (!(l >> key) || key[0] == '#') continue;
    const std::string where = path + ": line " + std::to_string(line_no);
    if (key == "newmtl") {
      std::string name;
      std::getline(l >> std::ws, name);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back())))
        name.pop_back();
      current = &lib.materials.try_emplace(name, MeshMaterial::named(name)).first->second;
      continue;
    }
    if (!current) continue;  // before any newmtl: nothing to attach it to
    if (key == "Kd") {
      float r = 0, g = 0, b = 0;
      if (!(l >> r)) {
        lib.problems.push_back(where + ": Kd needs a colour");
        continue;
      }
      if (!(l >> g >> b)) g = b = r;  // one value: grey
      const Vec3 kd{r, g, b};
      if (!is_finite(kd)) {
        lib.problems.push_back(where + ": Kd is not finite");
        continue;
      }
      const Vec3 clamped = min(max(kd, Vec3{0, 0, 0}), Vec3{1, 1, 1});
      if (!(clamped == kd))
        lib.problems.push_back(where + ": Kd " + shortest_text(r) + " " + shortest_text(g) + " " +
                               shortest_text(b) + " clamped to [0, 1]");
      current->diffuse = clamped, current->has_diffuse = true;
    } else if (key == "Ks" || key == "Ns" || key == "Pr" || key == "Pm") {
      // The lobe, as Blender writes and reads it: Ks the Principled BSDF's "Specular" (F0 =
      // 0.08 Ks: 0.5 is 0.04), Ns = (30 (1 - roughness))^2; the PBR extension's Pr (roughness)
      // and Pm (metallic) say it directly and win.
      float x = 0;
      if (!(l >> x) || !std::isfinite(x)) {
        lib.problems.push_back(where + ": " + key + " needs a number");
        continue;
      }
      float g = x, b = x;
      if (key == "Ks" && (l >> g >> b) && std::isfinite(g) && std::isfinite(b)) x = (x + g + b) / 3;
      current->has_specular = true;
      if (key == "Ks") current->specular = std::clamp(0.08f * x, 0.0f, 1.0f);
      if (key == "Ns" && !lib.given_roughness.count(current->name))
        current->roughness = std::clamp(1.0f - std::sqrt(std::max(0.0f, x)) / 30.0f, 0.0f, 1.0f);
      if (key == "Pr") {
        current->roughness = std::clamp(x, 0.0f, 1.0f);
        lib.given_roughness.insert(current->name);
      }
      if (key == "Pm") current->metallic = std::clamp(x, 0.0f, 1.0f);
    } else if (key == "d") {
      float x = 1;
      if (l >> x && std::isfinite(x)) current->opacity = std::clamp(x, 0.0f, 1.0f);
    } else if (key == "Tr") {
      // Transparency, 1 - d by the format; exporters that write opacity there write "Tr 1" for
      // an opaque material (OpenMesh's own test files do), so 0 and 1 both read as opaque.
      float x = 0;
      if (l >> x && std::isfinite(x) && x > 0 && x < 1) current->opacity = 1 - x;
    } else if (key == "map_Kd") {
      // Options (-s, -o, -bm ...) come first; the file name is the last word.
      std::string word, last;
      while (l >> word) last = word;
      if (!last.empty())
        current->diffuse_map = (std::filesystem::path(path).parent_path() / last).string();
    } else if (key == "Ka" || key == "illum") {
      // Ambient colour and the illumination model: no physically based renderer uses them.
    } else if (key == "Ke") {
      // Emission: the material's triangles become lights.
      float r = 0, g = 0, b = 0;
      if (!(l >> r)) continue;
      if (!(l >> g >> b)) g = b = r;
      const Vec3 ke{r, g, b};
      if (is_finite(ke)) current->emission = max(ke, Vec3{0, 0, 0});
    } else if (key == "Ni") {
      // An index of refraction matters only when not opaque.
      float x = 0;
      if (l >> x && current->opacity < 1) lib.unused_keywords.insert(key);
    } else {
      lib.unused_keywords.insert(key);
    }
  }
  return lib;
}

}  // namespace

std::vector<MeshMaterial> obj_materials(const std::string& obj_path,
                                        const std::vector<std::string>& libraries,
                                        const std::vector<std::string>& names,
                                        std::vector<std::string>& warnings) {
  const std::filesystem::path folder = std::filesystem::path(obj_path).parent_path();
  std::vector<Library> read;
  for (const std::string& name : libraries) {
    const std::string path = (folder / name).string();
    try {
      require_regular_input(path);
    } catch (const std::exception&) {
      warnings.push_back(obj_path + ": its material library '" + name +
                         "' cannot be read; its faces take the default material");
      continue;
    }
    read.push_back(read_library(path));
    Library& lib = read.back();
    for (const std::string& p : lib.problems) warnings.push_back(p);
    if (!lib.unused_keywords.empty())
      warnings.push_back(
          path + ": not rendered (Penumbra's materials are diffuse, glossy and mirror): " +
          join(std::vector<std::string>(lib.unused_keywords.begin(), lib.unused_keywords.end())));
  }
  std::vector<MeshMaterial> out;
  std::vector<std::string> undefined, translucent;
  for (const std::string& name : names) {
    const MeshMaterial* found = nullptr;
    for (const Library& lib : read)
      if (auto it = lib.materials.find(name); it != lib.materials.end() && !found)
        found = &it->second;
    if (!found) undefined.push_back(name);
    out.push_back(found ? *found : MeshMaterial::named(name));
    if (found && found->opacity < 1) translucent.push_back(name);
  }
  if (!undefined.empty())
    warnings.push_back(obj_path +
                       ": materials no library defines (default material): " + join(undefined));
  if (!translucent.empty())
    warnings.push_back(
        obj_path + ": opacity (d below 1) is not rendered; these are opaque: " + join(translucent));
  return out;
}

}  // namespace penumbra::geometry
