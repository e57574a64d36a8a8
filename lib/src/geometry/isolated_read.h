#pragma once
// Reading a mesh file with OpenMesh in a helper process. OpenMesh's readers can crash (a failed
// assert in the OM reader), hang (ascii parsers that stop advancing) or exhaust memory on
// malformed files, and none of that can be caught in-process. So they run in
// penumbra-read-mesh, started with posix_spawn (no fork of a process whose other threads may
// hold locks), which reads through FlatImporter (flat_importer.h) and writes plain arrays into a
// memory file of its caller's; a pipe's end tells when it is done. Its death or its time running
// out becomes an InputError.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "penumbra/mesh.h"

namespace penumbra::geometry {

/// What OpenMesh read, in plain arrays.
struct RawMesh {
  bool ok = false, bad_alloc = false, has_normals = false, died = false;
  std::string messages, error;
  std::vector<Vec3> positions, normals;
  std::vector<TexCoord> texcoords;  ///< per vertex, or empty
  std::vector<Vec3> colors;         ///< rgb in [0, 1] per vertex, or empty
  std::vector<Vec3> face_normals;   ///< per face, or empty (an OM file can store them)
  /// The faces: in `triangles` when every face is a triangle (a renderer takes them as they
  /// are), else as `face_sizes` and their vertex `indices`, face after face.
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> face_sizes, indices;
  double parse_seconds = 0;  ///< the helper's time in OpenMesh's reader

  size_t face_count() const { return triangles.empty() ? face_sizes.size() : triangles.size(); }
};

/// How to read a file: its encoding, and the counts it declares (0: unknown), which size the
/// helper's arrays once instead of growing them.
struct ReadHints {
  bool binary = false;
  uint64_t vertices = 0, faces = 0;
};

/// A read of `path` in the helper process, started on construction, with vertex normals, so
/// that the caller can work beside it (check the file) until finish(). Destroying an unfinished
/// read kills and reaps the helper: a caller that throws leaves no process behind.
class IsolatedRead {
 public:
  IsolatedRead(const std::string& path, const ReadHints& hints);
  ~IsolatedRead();
  IsolatedRead(const IsolatedRead&) = delete;
  IsolatedRead& operator=(const IsolatedRead&) = delete;
  /// Readies this process's memory for the counts the file declares, while the helper reads.
  void prepare(uint64_t vertices, uint64_t faces);
  /// Waits for the helper; fills `died` and `error` when it crashed, hung past its time limit
  /// or could not start.
  RawMesh finish();

 private:
  ReadHints believable(ReadHints hints) const;
  struct State;
  std::unique_ptr<State> state_;
  uint64_t bytes_ = 0;  // the file's size
};

/// Starts, prepares for `hints` and finishes a read.
RawMesh read_isolated(const std::string& path, const ReadHints& hints);

/// The helper's main: `penumbra-read-mesh PATH ascii|binary` writes the mesh to its fd 3.
int mesh_reader_main(int argc, char** argv);

}  // namespace penumbra::geometry
