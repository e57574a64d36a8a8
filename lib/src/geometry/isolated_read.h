#pragma once
// Reading a mesh file with OpenMesh in a helper process. OpenMesh's readers can crash (a failed
// assert in the OM reader), hang (ascii parsers that stop advancing) or exhaust memory on
// malformed files, and none of that can be caught in-process. So they run in
// penumbra-read-mesh, started with posix_spawn (no fork of a process whose other threads may
// hold locks), which sends back plain arrays through a pipe: its death or its time running out
// becomes an InputError.

#include <cstdint>
#include <string>
#include <vector>

namespace penumbra::geometry {

/// What OpenMesh read, in plain arrays.
struct RawMesh {
  bool ok = false, bad_alloc = false, has_normals = false, died = false;
  std::string messages, error;
  std::vector<float> positions, normals;
  std::vector<float> texcoords, colors;  ///< uv and rgb in [0, 1] per vertex, or empty
  std::vector<uint32_t> face_sizes, indices;
};

/// Reads `path` in the helper process, with vertex normals, binary when `binary`. Fills `died`
/// and `error` when the helper crashed, hung past its time limit or could not start.
RawMesh read_isolated(const std::string& path, bool binary);

/// The helper's main: `penumbra-read-mesh PATH ascii|binary` writes the RawMesh to stdout.
int mesh_reader_main(int argc, char** argv);

}  // namespace penumbra::geometry
