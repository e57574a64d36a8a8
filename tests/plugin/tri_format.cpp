// A test plugin: the made-up ".tri" mesh format, lines "v X Y Z" (a vertex) and "t A B C" (a
// triangle of 0-based vertex indices). It links nothing: it uses the loading program's Penumbra.

#include <fstream>
#include <sstream>

#include "penumbra/error.h"
#include "penumbra/mesh_io.h"
#include "penumbra/plugin.h"

namespace {

penumbra::PolygonMesh read_tri(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw penumbra::InputError(path, "", "cannot open");
  penumbra::PolygonMesh mesh;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream words(line);
    std::string kind;
    if (!(words >> kind) || kind[0] == '#') continue;
    if (kind == "v") {
      penumbra::Vec3 p;
      if (!(words >> p.x >> p.y >> p.z))
        throw penumbra::InputError(path, "line " + std::to_string(number), "bad vertex");
      mesh.positions.push_back(p);
    } else if (kind == "t") {
      uint32_t v[3];
      if (!(words >> v[0] >> v[1] >> v[2]))
        throw penumbra::InputError(path, "line " + std::to_string(number), "bad triangle");
      mesh.add_face(v, 3);
    } else {
      throw penumbra::InputError(path, "line " + std::to_string(number), "unknown record " + kind);
    }
  }
  return mesh;
}

}  // namespace

PENUMBRA_PLUGIN(registry) {
  penumbra::register_mesh_reader("tri", read_tri);
}
