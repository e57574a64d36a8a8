#pragma once
// What anti-aliasing is measured against: the scene rendered at `factor` times the resolution
// with one ray per pixel centre, each block of factor x factor pixels averaged (a box filter of
// factor^2 samples per pixel, on a regular grid: nothing of the adaptive scheme's), and which
// pixels lie on a silhouette (their factor^2 camera rays see more than one mesh, or a mesh and
// the background). Used by the anti-aliasing test and its benchmark.

#include <cstdint>
#include <vector>

#include "penumbra/image.h"
#include "penumbra/render.h"

namespace penumbra::renderer {

struct SupersampledReference {
  Image image;                      ///< R, G, B, A at the requested resolution
  std::vector<uint8_t> silhouette;  ///< 1 for a pixel on a silhouette
};

/// `params` as for the render it is compared with (its width and height, if set, are the
/// reference's resolution); `params.pixel_samples` is ignored.
SupersampledReference supersampled_reference(const Scene& scene, RenderParams params,
                                             int factor = 8);

/// The RGB root-mean-square difference of `test` and `reference` over the pixels where
/// `mask` is `want` (1: silhouettes, 0: the rest).
double masked_rmse(const Image& test, const Image& reference, const std::vector<uint8_t>& mask,
                   uint8_t want);

}  // namespace penumbra::renderer
