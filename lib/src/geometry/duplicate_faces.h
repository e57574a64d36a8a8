#pragma once
// Faces a file lists twice. Decimated scans have them (the small Stanford dragons: 502 and 1,489),
// mostly with opposite windings: a fold of zero thickness whose two area vectors cancel in the
// smooth normals of its vertices, which then point anywhere and render as black specks.

#include <cstddef>

#include "penumbra/mesh.h"

namespace penumbra::geometry {

/// Removes every face whose vertex set an earlier face has (whatever its order or winding),
/// with its per-face and per-corner data; returns how many went.
size_t drop_duplicate_faces(PolygonMesh& mesh);

}  // namespace penumbra::geometry
