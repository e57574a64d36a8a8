#pragma once
// FLIP: the perceptual difference a person sees when flipping between a test image and its
// reference, per pixel in [0, 1] (0: none). Written from the papers:
//   Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström, Fairchild, "FLIP: A Difference
//   Evaluator for Alternating Images", HPG 2020 (LDR-FLIP);
//   Andersson, Nilsson, Shirley, Akenine-Möller, "Visualizing Errors in Rendered High Dynamic
//   Range Images", Eurographics 2021 (HDR-FLIP).
//
// LDR-FLIP takes display-referred colours in [0, 1]. Two pipelines:
//   colour   the images in YCxCz (a linear opponent space) are filtered by the contrast
//            sensitivity of the eye at the viewer's pixels per degree (a Gaussian per channel,
//            a sum of two for blue-yellow), clamped to the RGB cube, taken to Hunt-adjusted
//            L*a*b* and compared by the HyAB distance |dL| + ||(da, db)||, raised to q_c = 0.7 and
//            mapped to [0, 1] so that p_c = 0.4 of the largest difference (green against blue)
//            maps to p_t = 0.95;
//   feature  edges (first derivative of a Gaussian of 0.082 degrees peak to trough) and points
//            (second derivative) of the luminance; the larger difference of their magnitudes,
//            d_f = (diff / sqrt 2)^0.5, says how much structure changed.
// The pixel's error is d_c^(1 - d_f): a feature difference raises a small colour difference.
//
// HDR-FLIP takes scene-linear images: it tone maps both (ACES by default) at exposures from
// where the reference's brightest pixel reaches 0.85 after tone mapping to where its median
// luminance does, one stop apart at most (at least two), and keeps each pixel's largest
// LDR-FLIP error over them.
//
// Pooled as the paper's tool reports: the mean, and the quartiles of the distribution weighted
// by the error itself (where the error mass lies), plus the mean over the penumbra when a
// visible-fraction mask is given (as metrics.h's penumbra).

#include <optional>
#include <vector>

#include "penumbra/image.h"

namespace penumbra {

enum class FlipMode { ldr, hdr };
/// HDR-FLIP's tone mappers (the paper's three).
enum class FlipToneMapper { aces, reinhard, hable };

/// Pixels per degree of visual angle for a viewer `distance` metres from a screen `width` metres
/// wide showing `resolution_x` pixels across. The papers' default observer, 0.7 m from a 0.7 m wide
/// 3840-pixel screen, sees 67.02 pixels per degree.
double flip_pixels_per_degree(double distance, double width, int resolution_x);

struct FlipOptions {
  FlipMode mode = FlipMode::hdr;
  double pixels_per_degree = flip_pixels_per_degree(0.7, 0.7, 3840);
  FlipToneMapper tone_mapper = FlipToneMapper::aces;
  /// HDR: the exposure range in stops; computed from the reference when not given.
  std::optional<double> start_exposure, stop_exposure;
  /// LDR: stops applied to both images before they are clamped to [0, 1].
  double exposure = 0;
};

struct FlipResult {
  std::vector<float> map;  ///< per-pixel error in [0, 1], scanline order
  double mean = 0;
  double weighted_q1 = 0, weighted_median = 0, weighted_q3 = 0;
  std::optional<double> penumbra_mean;  ///< when a mask was given and holds a penumbra
  size_t penumbra_pixels = 0;
  /// HDR: the exposures that were compared (start, stop, count); LDR: count 1.
  double start_exposure = 0, stop_exposure = 0;
  int exposures = 1;
};

/// FLIP of `test` against `reference` (R, G, B channels, the same size; linear). A pixel with a
/// NaN or an infinity in either is black in both and left out of the pooled numbers. Values in
/// (0.01, 0.99) of `visible_fraction` (the reference's size) mark the penumbra. Throws Error
/// when sizes or channels do not match or the options are out of range.
FlipResult flip(const Image& test, const Image& reference, const FlipOptions& options = {},
                const std::vector<float>* visible_fraction = nullptr);

}  // namespace penumbra
