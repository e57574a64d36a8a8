// Display images in every format: a render through the view, encoded, read back (OpenImageIO)
// and compared with the view's pixels within the format's precision.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "penumbra/color/display_image.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"
#include "test_util.h"

using namespace penumbra;
using namespace penumbra::color;

namespace {

// The default scene, small, rendered once: its view pixels and its linear light.
const RenderResult& small_render() {
  static const RenderResult r = [] {
    RenderParams p;
    p.width = 64, p.height = 48;
    p.pixel_samples = 1;
    return render(load_scene(PENUMBRA_TEST_DATA_DIR "/scenes/default.json"), p);
  }();
  return r;
}

struct Errors {
  double largest = 0, mean = 0;  // of decoded - expected, over every channel value
};

Errors compare(const DisplayPixels& expected, const DisplayPixels& decoded) {
  REQUIRE(decoded.width == expected.width);
  REQUIRE(decoded.height == expected.height);
  REQUIRE(decoded.alpha == expected.alpha);
  REQUIRE(decoded.values.size() == expected.values.size());
  Errors e;
  for (size_t i = 0; i < expected.values.size(); ++i) {
    const double d = double(decoded.values[i]) - std::clamp(double(expected.values[i]), 0.0, 1.0);
    e.largest = std::max(e.largest, std::fabs(d));
    e.mean += d;
  }
  e.mean /= double(expected.values.size());
  return e;
}

DisplayPixels round_trip(const std::string& name, DisplayFormat format, const DisplayPixels& p,
                         const DisplayImageOptions& options) {
  test::ScratchDir dir;
  const std::string bytes = encode_display_image(format, p, options);
  std::ofstream(dir.file(name), std::ios::binary) << bytes;
  return read_display_image(dir.file(name));
}

}  // namespace

TEST_CASE("display image formats are known by extension, in any case", "[color][io]") {
  CHECK(display_format_of("a/b.PNG") == *display_format_named("png"));
  CHECK(display_format_of("x.tiff") == *display_format_named("tiff"));
  CHECK(display_format_of("x.tif") == *display_format_named("tiff"));
  CHECK(display_format_of("x.JPEG") == *display_format_named("jpeg"));
  CHECK(display_format_of("x.hdr") == *display_format_named("hdr"));
  CHECK_FALSE(display_format_of("x.exr"));
  CHECK_FALSE(display_format_of("dir.png/x"));
  CHECK(bit_depths_of(*display_format_named("jpeg")) == std::vector<int>{8});
  DisplayImageOptions sixteen;
  sixteen.bit_depth = 16;
  CHECK_THROWS_WITH(encode_display_image(*display_format_named("jpeg"),
                                         DisplayPixels{1, 1, false, {0, 0, 0}}, sixteen),
                    Catch::Contains("holds 8 bits, not 16"));
}

TEST_CASE("every registered display format is listed, found by its extension, and round-trips",
          "[color][io]") {
  // The list is made from the registry of writers: each entry is a format the readers know.
  const std::string list = display_format_list();
  std::vector<std::string> extensions;
  for (size_t at = list.find('.'); at != std::string::npos; at = list.find('.', at + 1))
    extensions.push_back(list.substr(at + 1, list.find_first_of(", ", at) - at - 1));
  REQUIRE(extensions.size() >= 4);
  CHECK(display_format_list(true) + display_format_list(false) != "");
  // One colour (JPEG's chroma is shared between neighbours).
  const DisplayPixels grey{2, 1, false, {0.25f, 0.5f, 0.75f, 0.25f, 0.5f, 0.75f}};
  for (const std::string& ext : extensions) {
    INFO(ext);
    const std::optional<DisplayFormat> format = display_format_of("x." + ext);
    REQUIRE(format);
    CHECK(display_format_names().find(display_format_name(*format)) != std::string::npos);
    CHECK(list.find("." + ext) != std::string::npos);
    DisplayImageOptions o;
    o.dither = false;
    const DisplayPixels back = round_trip("a." + ext, *format, grey, o);
    REQUIRE(back.width == 2);
    REQUIRE(back.height == 1);
    const size_t k = back.alpha ? 4 : 3;
    for (size_t c = 0; c < 3; ++c) CHECK(back.values[c] == Approx(grey.values[c]).margin(0.02));
    CHECK(back.values[k + 2] == Approx(0.75f).margin(0.02));
  }
}

TEST_CASE("a render's view pixels survive every display format within its precision",
          "[color][io]") {
  const OutputTransform view({});
  const DisplayPixels pixels = view.to_display(small_render().image);
  DisplayImageOptions plain;
  plain.dither = false;
  SECTION("PNG, 8 bits, undithered: rounded, within half a step") {
    const Errors e =
        compare(pixels, round_trip("a.png", *display_format_named("png"), pixels, plain));
    CHECK(e.largest <= 0.5 / 255 + 1e-6);
  }
  SECTION("PNG, 8 bits, dithered: within 1.5 steps, and no bias") {
    const Errors e = compare(pixels, round_trip("a.png", *display_format_named("png"), pixels, {}));
    CHECK(e.largest <= 1.5 / 255 + 1e-6);
    CHECK(std::fabs(e.mean) < 0.05 / 255);
  }
  SECTION("PNG, 16 bits") {
    DisplayImageOptions o;
    o.bit_depth = 16;
    const Errors e = compare(pixels, round_trip("a.png", *display_format_named("png"), pixels, o));
    CHECK(e.largest <= 0.5 / 65535 + 1e-6);
  }
  SECTION("TIFF, 8 bits") {
    const Errors e =
        compare(pixels, round_trip("a.tif", *display_format_named("tiff"), pixels, plain));
    CHECK(e.largest <= 0.5 / 255 + 1e-6);
  }
  SECTION("TIFF, 16 bits") {
    DisplayImageOptions o;
    o.bit_depth = 16;
    const Errors e = compare(pixels, round_trip("a.tif", *display_format_named("tiff"), pixels, o));
    CHECK(e.largest <= 0.5 / 65535 + 1e-6);
  }
  SECTION("JPEG (lossy, quality 95): close on average") {
    const Errors e =
        compare(pixels, round_trip("a.jpg", *display_format_named("jpeg"), pixels, {}));
    CHECK(std::fabs(e.mean) < 1.0 / 255);
    CHECK(e.largest < 0.25);
  }
}

TEST_CASE("a Radiance HDR holds the render's light as rendered, to RGBE's precision",
          "[color][io]") {
  const DisplayPixels linear = display_pixels_of(small_render().image, false);
  const DisplayPixels back = round_trip("a.hdr", *display_format_named("hdr"), linear, {});
  // RGBE: an 8-bit mantissa shared by the largest channel: within 1/128 of that channel.
  double largest = 0;
  for (size_t i = 0; i < linear.values.size(); i += 3) {
    const float top = std::max({linear.values[i], linear.values[i + 1], linear.values[i + 2]});
    for (size_t c = 0; c < 3; ++c)
      if (top > 1e-6f)
        largest =
            std::max(largest, double(std::fabs(back.values[i + c] - linear.values[i + c]) / top));
  }
  CHECK(largest <= 1.0 / 128);
}

TEST_CASE("8-bit dither: deterministic, black and white stay exact, gradients lose their steps",
          "[color]") {
  CHECK(quantise_8bit(0.0f, 7, 0, true) == 0);
  CHECK(quantise_8bit(1.0f, 7, 0, true) == 255);
  CHECK(quantise_8bit(0.3f, 7, 1, true) == quantise_8bit(0.3f, 7, 1, true));
  // A value a third of the way between two steps comes out as a mix whose mean is the value.
  const float v = (100 + 1.0f / 3) / 255;
  double sum = 0;
  int distinct_low = 0;
  for (uint64_t i = 0; i < 30000; ++i) {
    const int q = quantise_8bit(v, i, 0, true);
    CHECK(std::abs(q - 100) <= 2);
    sum += q;
    distinct_low += q == 100;
  }
  CHECK(sum / 30000 == Approx(100 + 1.0 / 3).margin(0.02));
  CHECK(distinct_low < 30000);
  CHECK(quantise_8bit(v, 5, 0, false) == 100);  // undithered: rounded
}
