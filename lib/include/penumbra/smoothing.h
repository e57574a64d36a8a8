#pragma once
// Shading normals as artists expect them. A mesh reaches the renderer with one normal per
// vertex; a file may give more (a normal per face corner, OBJ's smoothing groups) or none. This
// turns either into one normal per vertex, splitting a vertex where its corners' normals differ
// (a cube's corner becomes three vertices at one position, so its faces stay flat).
//
// Which normals a mesh gets, first rule that applies:
//  1. `flat`: every face its facet normal, whatever the file gives.
//  2. The file's normals: per corner (OBJ `f v//vn`), or per vertex (PLY, OFF, OM, OBJ).
//  3. OBJ smoothing groups (`s N`): faces of one group are smooth across their shared edges;
//     `s 0` / `s off` faces are flat.
//  4. Auto-smooth (Blender's rule): an edge between two faces whose normals differ by more than
//     the smooth angle is sharp, every other edge is smooth, and each vertex takes one normal per
//     fan of faces joined by smooth edges (area-weighted). 30 degrees keeps a box's faces flat
//     and a 32-segment cylinder's side round; 180 smooths every edge. Unless an angle is given,
//     30 degrees applies only where it tells the mesh's edges apart cleanly: when more than 2%
//     of the edges bend by between 15 and 45 degrees (a scan, a decimated or low-poly organic
//     mesh), a crease would cut the surface into facets along noise, and every edge is smooth.

#include <cstddef>
#include <optional>

#include "penumbra/mesh.h"

namespace penumbra {

/// Rule 4's crease angle when none is given, and the share of edges near it above which it
/// smooths everything instead.
inline constexpr float kAutoSmoothAngle = 30;
inline constexpr double kAutoCreaseNearShare = 0.02;

/// How a mesh without normals of its own is smoothed.
struct SmoothingOptions {
  /// The crease angle of rule 4 in degrees, in [0, 180]; none: auto (30 or 180, see above).
  std::optional<float> smooth_angle_degrees;
  bool flat = false;  ///< rule 1: facet normals, the file's ignored
};

/// Where a mesh's normals came from (rules above), for `info` and the loaders' reports.
enum class NormalSource {
  flat,              ///< rule 1
  file_corners,      ///< rule 2, a normal per face corner
  file_vertices,     ///< rule 2, a normal per vertex
  smoothing_groups,  ///< rule 3
  auto_smooth,       ///< rule 4
};

/// A short phrase for `source`: "per corner, from the file", "auto-smooth at 30 degrees", ...
const char* describe(NormalSource source);

/// What resolve_normals did.
struct SmoothingReport {
  NormalSource source = NormalSource::auto_smooth;
  size_t split_vertices = 0;         ///< vertices added so that corners could differ
  size_t sharp_edges = 0;            ///< edges rule 3 or 4 kept sharp
  float smooth_angle_degrees = 180;  ///< rule 4's crease angle as applied
  double near_crease =
      0;  ///< rule 4 (auto): the share of edges between 0.5 and 1.5 times 30 degrees
};

/// Gives every vertex of `mesh` one unit normal by the rules above, adding vertices (copies of
/// position, texture coordinate and colour) where corners differ, and consuming
/// `corner_normals`, `corner_texcoords` and `smoothing_groups` (afterwards empty). Corners that
/// name different texture coordinates are split too, so that textures keep their seams.
SmoothingReport resolve_normals(PolygonMesh& mesh, const SmoothingOptions& options = {});

}  // namespace penumbra
