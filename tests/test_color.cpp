// The colour stage: OCIO transforms with known answers, EXR and PNG round trips, errors.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>

#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/error.h"
#include "test_util.h"

using namespace penumbra;
using namespace penumbra::color;
using penumbra::test::data_path;
using penumbra::test::ScratchDir;

namespace {

Image gradient(int w, int h) {
  Image img(w, h);
  auto& r = img.add_channel("R").values;
  auto& g = img.add_channel("G").values;
  auto& b = img.add_channel("B").values;
  auto& a = img.add_channel("A").values;
  auto& t = img.add_channel("visibility.tests").values;
  for (size_t i = 0; i < img.pixel_count(); ++i) {
    r[i] = float(i) / float(img.pixel_count());
    g[i] = 0.18f;
    b[i] = 4.0f - r[i] * 3.0f;
    a[i] = 1.0f;
    t[i] = float(i % 97);
  }
  return img;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_CASE("the bundled config maps scene-linear 0.18 to sRGB 0.4614 through the Standard view",
          "[color]") {
  OutputTransform t({bundled_config_path(), "", "sRGB", "Standard", {}});
  CHECK(t.display() == "sRGB");
  CHECK(t.view() == "Standard");
  float rgb[6] = {0.18f, 0.18f, 0.18f, 1.0f, 0.0f, 0.5f};
  t.apply_rgb(rgb, 2);
  CHECK(rgb[0] == Approx(0.4614f).margin(2e-4));
  CHECK(rgb[1] == Approx(0.4614f).margin(2e-4));
  CHECK(rgb[3] == Approx(1.0f).margin(1e-4));
  CHECK(rgb[4] == Approx(0.0f).margin(1e-4));
  CHECK(rgb[5] == Approx(0.7354f).margin(3e-4));  // sRGB OETF of 0.5
}

TEST_CASE("the default display and view are sRGB / Standard; Raw is the identity", "[color]") {
  OutputTransform def({bundled_config_path(), "", "", "", {}});
  CHECK(def.display() == "sRGB");
  CHECK(def.view() == "Standard");
  OutputTransform raw({bundled_config_path(), "", "sRGB", "Raw", {}});
  float rgb[3] = {0.25f, 2.0f, -0.5f};
  raw.apply_rgb(rgb, 1);
  CHECK(rgb[0] == 0.25f);
  CHECK(rgb[1] == 2.0f);
  CHECK(rgb[2] == -0.5f);
}

TEST_CASE("unknown display, view, colour space or config are errors naming the choices",
          "[color][errors]") {
  const std::string cfg = bundled_config_path();
  CHECK_THROWS_WITH(OutputTransform({cfg, "", "Nope", "", {}}),
                    Catch::Contains("unknown display 'Nope'") && Catch::Contains("sRGB"));
  CHECK_THROWS_WITH(OutputTransform({cfg, "", "sRGB", "Filmic", {}}),
                    Catch::Contains("unknown view 'Filmic'") && Catch::Contains("Standard"));
  CHECK_THROWS_WITH(OutputTransform({cfg, "bogus", "", "", {}}),
                    Catch::Contains("unknown colour space 'bogus'") && Catch::Contains("ACEScg"));
  CHECK_THROWS_WITH(OutputTransform({cfg, "", "", "", {"nolook"}}),
                    Catch::Contains("unknown look 'nolook'"));
  CHECK_THROWS_WITH(OutputTransform({"/nonexistent/config.ocio", "", "", "", {}}),
                    Catch::Contains("/nonexistent/config.ocio"));
}

TEST_CASE("$OCIO is honoured when no config is given", "[color]") {
  ScratchDir dir;
  // A config whose only display has a view named Only.
  const std::string path = dir.file("tiny.ocio");
  std::ofstream(path) << "ocio_profile_version: 2.1\nroles:\n  default: lin\n  scene_linear: lin\n"
                         "displays:\n  Mon:\n    - !<View> {name: Only, colorspace: lin}\n"
                         "colorspaces:\n  - !<ColorSpace>\n    name: lin\n";
  setenv("OCIO", path.c_str(), 1);
  OutputTransform t({"", "", "", "", {}});
  unsetenv("OCIO");
  CHECK(t.config_path() == path);
  CHECK(t.display() == "Mon");
  CHECK(t.view() == "Only");
}

TEST_CASE("EXR round trip keeps every channel, float and half", "[color][io]") {
  ScratchDir dir;
  Image img = gradient(37, 23);
  write_exr(dir.file("f.exr"), img, ExrPixelType::float32);
  Image back = read_exr(dir.file("f.exr"));
  REQUIRE(back.width == 37);
  REQUIRE(back.height == 23);
  for (const ImageChannel& c : img.channels) CHECK(back.at(c.name).values == c.values);

  write_exr(dir.file("h.exr"), img, ExrPixelType::half);
  Image half_back = read_exr(dir.file("h.exr"));
  for (const ImageChannel& c : img.channels)
    for (size_t i = 0; i < c.values.size(); ++i)
      REQUIRE(half_back.at(c.name).values[i] == Approx(c.values[i]).epsilon(1e-3).margin(1e-4));
}

TEST_CASE("PNG round trip keeps pixels and text", "[color][io]") {
  ScratchDir dir;
  std::vector<uint8_t> rgba(13 * 7 * 4);
  for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = uint8_t((i * 37) % 256);
  PngMetadata meta;
  meta.text["penumbra:view"] = "Standard";
  write_png(dir.file("a.png"), 13, 7, rgba, meta);
  PngMetadata back_meta;
  Image back = read_png(dir.file("a.png"), &back_meta);
  REQUIRE(back.width == 13);
  REQUIRE(back.height == 7);
  const char* names[4] = {"R", "G", "B", "A"};
  for (size_t i = 0; i < 13 * 7; ++i)
    for (int c = 0; c < 4; ++c)
      REQUIRE(uint8_t(back.at(names[c]).values[i] * 255.0f + 0.5f) == rgba[4 * i + size_t(c)]);
  CHECK(back_meta.srgb);
  CHECK(back_meta.text["penumbra:view"] == "Standard");
}

TEST_CASE("image IO errors name the file and never clobber a good file", "[color][io][errors]") {
  ScratchDir dir;
  std::ofstream(dir.file("junk.exr")) << "not an exr";
  CHECK_THROWS_WITH(read_exr(dir.file("junk.exr")), Catch::Contains("junk.exr"));
  std::ofstream(dir.file("junk.png")) << "not a png";
  CHECK_THROWS_WITH(read_png(dir.file("junk.png")), Catch::Contains("junk.png"));
  // A failing write (mismatched buffer) leaves the existing file as it was.
  std::ofstream(dir.file("keep.png")) << "original";
  CHECK_THROWS(write_png(dir.file("keep.png"), 4, 4, std::vector<uint8_t>(3)));
  CHECK(read_all(dir.file("keep.png")) == "original");
  CHECK_THROWS(write_exr(dir.file("missing-dir/x.exr"), gradient(2, 2)));
}
