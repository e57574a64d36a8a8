#pragma once
// Where the time of loading a scene went, for statistics (`render --stats`: seconds.load_parts).

namespace penumbra {

/// Seconds of wall time by part; a scene's are the sums over its files.
struct LoadTimes {
  double parse = 0;     ///< the file formats' readers (OpenMesh's, the scene description's)
  double checks = 0;    ///< what is checked before and after reading (counts, ranges, memory)
  double transfer = 0;  ///< the reader process's start and end, its arrays into this one's
  double prepare = 0;   ///< triangulation, vertex normals, placing meshes in the scene

  LoadTimes& operator+=(const LoadTimes& o) {
    parse += o.parse, checks += o.checks, transfer += o.transfer, prepare += o.prepare;
    return *this;
  }
};

}  // namespace penumbra
