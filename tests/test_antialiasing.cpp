// Adaptive anti-aliasing against an 8x8-supersampled reference (64 camera rays per pixel, a
// regular grid, one per fine pixel): silhouettes improve, the rest stays as it was, the shadow
// cost hardly grows, and the result does not depend on threads or tiles.

#include <catch2/catch.hpp>

#include <algorithm>

#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "render/supersampled_reference.h"
#include "test_util.h"

using namespace penumbra;

TEST_CASE("anti-aliasing cuts the silhouettes' error at little shadow cost", "[render][aa]") {
  for (const char* input : {"scenes/default.json", "meshes/bunny.obj"}) {
    INFO(input);
    const Scene scene = load_scene(test::data_path(input));
    RenderParams params;
    params.width = 128;
    const renderer::SupersampledReference ref = renderer::supersampled_reference(scene, params);
    REQUIRE(std::count(ref.silhouette.begin(), ref.silhouette.end(), 1) > 50);

    params.pixel_samples = 1;
    const RenderResult aliased = render(scene, params);
    params.pixel_samples = RenderParams::kDefaultPixelSamples;
    const RenderResult smooth = render(scene, params);
    const double before = renderer::masked_rmse(aliased.image, ref.image, ref.silhouette, 1);
    const double after = renderer::masked_rmse(smooth.image, ref.image, ref.silhouette, 1);
    CHECK(after * 4 <= before);
    CHECK(smooth.stats.visibility_tests <= 1.3 * double(aliased.stats.visibility_tests));
    CHECK(aliased.stats.supersampled_pixels == 0);
    CHECK(smooth.stats.supersampled_pixels > 0);

    // Pixels that were not supersampled are the centre's shading, bit for bit.
    const std::vector<float>&a = aliased.image.at("R").values, &b = smooth.image.at("R").values;
    size_t changed = 0;
    for (size_t i = 0; i < a.size(); ++i) changed += a[i] != b[i];
    CHECK(changed > 0);
    CHECK(changed <= smooth.stats.supersampled_pixels);
  }
}

TEST_CASE("anti-aliased images do not depend on thread count or tile size", "[render][aa]") {
  const Scene scene = load_scene(test::data_path("scenes/default.json"));
  RenderParams one;
  one.width = 70;  // not a multiple of the tiles: partial tiles at the right and bottom
  one.threads = 1;
  RenderParams two = one;
  two.threads = 2;
  two.tile_size = 8;
  const RenderResult a = render(scene, one), b = render(scene, two);
  REQUIRE(a.stats.supersampled_pixels > 0);
  for (size_t c = 0; c < a.image.channels.size(); ++c)
    CHECK(a.image.channels[c].values == b.image.channels[c].values);
  CHECK(a.stats.supersampled_pixels == b.stats.supersampled_pixels);
}

TEST_CASE("pixel samples out of range are errors", "[render][aa][errors]") {
  const Scene scene = load_scene(test::data_path("meshes/bunny.obj"));
  RenderParams p;
  p.width = 8;
  for (int bad : {0, -1, RenderParams::kMaxPixelSamples + 1}) {
    p.pixel_samples = bad;
    CHECK_THROWS_WITH(render(scene, p), Catch::Contains("pixel samples"));
  }
}
