#pragma once
// Image quality against a reference (docs/DESIGN.md §4). All metrics take linear scene-referred
// images with R, G, B channels of the same size.
//
//   rmse           sqrt(mean over all pixels and R,G,B of (x - r)^2), as OpenImageIO's idiff
//   relmse         mean over pixels and R,G,B of (x - r)^2 / (r^2 + 0.01)
//   ssim           mean SSIM (11x11 Gaussian window, sigma 1.5) of the display-encoded luminance
//                  (sRGB curve of the clamped Rec.709 luminance)
//   max_error      the largest absolute difference of one channel of one pixel, as idiff's
//   penumbra_rmse  rmse over penumbra pixels: those whose reference visible fraction is in
//                  (0.01, 0.99); penumbra_relative_rmse divides it by the reference's RMS there
//
// A pixel with a NaN or an infinity in R, G or B of either image is counted and left out of
// every measure; when no pixel is left, every measure is NaN.

#include <optional>
#include <utility>
#include <vector>

#include "penumbra/image.h"

namespace penumbra {

/// How far a render is from a reference (see the file comment for each measure).
struct ImageMetrics {
  double rmse = 0;
  double relmse = 0;
  double ssim = 1;
  double max_error = 0;
  size_t compared_pixels = 0;             ///< pixels finite in both images
  size_t test_nonfinite_pixels = 0;       ///< pixels of the test with a NaN or an infinity
  size_t reference_nonfinite_pixels = 0;  ///< the same in the reference
  std::optional<double> penumbra_rmse;    ///< when a visible-fraction mask was given
  std::optional<double> penumbra_relative_rmse;
  size_t penumbra_pixels = 0;
};

/// Compares `test` to `reference`. `visible_fraction` (optional) is a channel of the reference's
/// size whose values in (0.01, 0.99) mark the penumbra. Throws Error when sizes or channels
/// do not match.
ImageMetrics compare_images(const Image& test, const Image& reference,
                            const std::vector<float>* visible_fraction = nullptr);

/// Monte Carlo's error at equal error, from a ladder of renders at n samples each compared with
/// a reference of the same estimator at `reference_samples`: the reference's own noise is in
/// every error, so e_n^2 = c^2 / n + c^2 / reference_samples is fitted (least squares over
/// the ladder's c^2), and another estimator's error is taken less that noise.
struct MonteCarloFit {
  double c2 = 0;  ///< per-sample variance: the error at n samples is sqrt(c2 / n)
  int reference_samples = 1;
  /// `rmse` measured against the reference, less the reference's noise (never below 1e-6).
  double without_reference_noise(double rmse) const;
  /// The samples Monte Carlo needs for `rmse` (already without the reference's noise).
  double samples_for(double rmse) const { return c2 / (rmse * rmse); }
};
/// Fits (samples, rmse) pairs measured against a reference of `reference_samples`.
MonteCarloFit fit_monte_carlo(const std::vector<std::pair<int, double>>& ladder,
                              int reference_samples);

/// A false-colour map of the per-pixel relative error |L(x) - L(r)| / (L(r) + 0.01) of luminance,
/// black (0) through purple, red and yellow to white (>= max_error), as 8-bit RGBA; a pixel that
/// is NaN or infinite in either image is cyan.
std::vector<uint8_t> error_heatmap(const Image& test, const Image& reference,
                                   double max_error = 0.2);

/// The same colour scale for any per-pixel values in [0, max_value] (e.g. visibility tests); NaN
/// is cyan.
std::vector<uint8_t> false_colour(const std::vector<float>& values, double max_value);

}  // namespace penumbra
