#pragma once
// The shaft's test (shaft.h) of a run of triangles at once, one triangle a SIMD lane. The
// instruction set is chosen when the program runs (Google Highway's dynamic dispatch: SSE2 up to
// AVX-512 in one binary), so a portable build still uses the machine's widest vectors.

#include <cstddef>
#include <cstdint>

#include "../backend/triangle_list.h"

namespace penumbra::integrator {

/// What the test reads of a shaft, as flat arrays of floats.
struct ShaftTestData {
  float lo[3] = {}, hi[3] = {};   // the shaft's box
  const float* planes = nullptr;  // n.x, n.y, n.z, d each: inside where dot(n, x) <= d
  size_t plane_count = 0;
  const float* receivers = nullptr;  // n.x, n.y, n.z, below each: culled below all of them
  size_t receiver_count = 0;
  const float* hull = nullptr;  // x, y, z each: the shaft's corners
  size_t hull_count = 0;
  float pad = 0;  // the margin a triangle's own plane keeps from the corners, per unit of |n|
  // One receiver: the light's corners relative to its ray origin, hull[0] (x, y, z each);
  // none for more receivers.
  const float* apex_light = nullptr;
  size_t apex_light_count = 0;
};

/// may[i] = whether triangle i of `span` may block a ray of the shaft: Shaft::may_block's
/// answer for each, computed in the same order of operations.
void shaft_which_may_block(const ShaftTestData& shaft, const backend::TriangleSpan& span,
                           uint8_t* may);

}  // namespace penumbra::integrator
