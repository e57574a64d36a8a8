// The colour stage: OCIO transforms with known answers, EXR and PNG round trips, errors.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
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

OutputTransformParams display_params(const std::string& config, const std::string& display,
                                     const std::string& view) {
  OutputTransformParams p;
  p.config = config;
  p.display = display;
  p.view = view;
  return p;
}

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
  OutputTransform t(display_params(bundled_config_path(), "sRGB", "Standard"));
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
  OutputTransform def(display_params(bundled_config_path(), "", ""));
  CHECK(def.display() == "sRGB");
  CHECK(def.view() == "Standard");
  OutputTransform raw(display_params(bundled_config_path(), "sRGB", "Raw"));
  float rgb[3] = {0.25f, 2.0f, -0.5f};
  raw.apply_rgb(rgb, 1);
  CHECK(rgb[0] == 0.25f);
  CHECK(rgb[1] == 2.0f);
  CHECK(rgb[2] == -0.5f);
}

TEST_CASE("unknown display, view, colour space or config are errors naming the choices",
          "[color][errors]") {
  const std::string cfg = bundled_config_path();
  CHECK_THROWS_WITH(OutputTransform(display_params(cfg, "Nope", "")),
                    Catch::Contains("unknown display 'Nope'") && Catch::Contains("sRGB"));
  CHECK_THROWS_WITH(OutputTransform(display_params(cfg, "sRGB", "Filmic")),
                    Catch::Contains("unknown view 'Filmic'") && Catch::Contains("Standard"));
  OutputTransformParams bogus_space;
  bogus_space.config = cfg;
  bogus_space.input_space = "bogus";
  CHECK_THROWS_WITH(OutputTransform(bogus_space),
                    Catch::Contains("unknown colour space 'bogus'") && Catch::Contains("ACEScg"));
  OutputTransformParams bogus_look;
  bogus_look.config = cfg;
  bogus_look.looks = {"nolook"};
  CHECK_THROWS_WITH(OutputTransform(bogus_look), Catch::Contains("unknown look 'nolook'"));
  CHECK_THROWS_WITH(OutputTransform(display_params("/nonexistent/config.ocio", "", "")),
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
  OutputTransform t(display_params("", "", ""));
  unsetenv("OCIO");
  CHECK(t.config_path() == path);
  CHECK(t.display() == "Mon");
  CHECK(t.view() == "Only");
}

namespace {
OutputTransformParams space_params(const std::string& from, const std::string& to,
                                   std::vector<std::string> looks = {}, bool inverse = false) {
  OutputTransformParams p;
  p.config = bundled_config_path();
  p.input_space = from;
  p.output_space = to;
  p.looks = std::move(looks);
  p.inverse = inverse;
  return p;
}
}  // namespace

TEST_CASE("colour space and display transforms invert within 1e-5", "[color]") {
  const float original[9] = {0.18f, 0.5f, 0.02f, 1.0f, 0.0f, 0.3f, 0.7f, 0.7f, 0.7f};
  SECTION("scene_linear -> ACEScg -> scene_linear") {
    float rgb[9];
    std::copy(original, original + 9, rgb);
    OutputTransform(space_params("", "ACEScg")).apply_rgb(rgb, 3);
    CHECK(std::fabs(rgb[0] - original[0]) > 1e-3f);  // it did something
    OutputTransform(space_params("", "ACEScg", {}, true)).apply_rgb(rgb, 3);
    for (int i = 0; i < 9; ++i) CHECK(rgb[i] == Approx(original[i]).margin(1e-5));
  }
  SECTION("sRGB / Standard and its inverse") {
    float rgb[9];
    std::copy(original, original + 9, rgb);
    OutputTransformParams p = display_params(bundled_config_path(), "sRGB", "Standard");
    OutputTransform(p).apply_rgb(rgb, 3);
    p.inverse = true;
    OutputTransform(p).apply_rgb(rgb, 3);
    for (int i = 0; i < 9; ++i) CHECK(rgb[i] == Approx(original[i]).margin(1e-5));
  }
}

TEST_CASE("exposure scales scene-linear light before the view or the target space", "[color]") {
  // To a linear space: +1 stop doubles, -2 quarters, exactly where the spaces are the same.
  float rgb[3] = {0.18f, 0.25f, 1.0f};
  OutputTransformParams p = space_params("", "Linear Rec.709 (sRGB)");
  p.exposure = 1;
  OutputTransform(p).apply_rgb(rgb, 1);
  CHECK(rgb[0] == Approx(0.36f).margin(1e-6));
  CHECK(rgb[2] == Approx(2.0f).margin(1e-6));
  p.exposure = -2;
  OutputTransform(p).apply_rgb(rgb, 1);
  CHECK(rgb[0] == Approx(0.09f).margin(1e-6));
  // Through a display: 0.09 one stop up is 0.18 -> 0.4614, as the "Plus One Stop" look gives.
  OutputTransformParams d = display_params(bundled_config_path(), "sRGB", "Standard");
  d.exposure = 1;
  float grey[3] = {0.09f, 0.09f, 0.09f};
  const OutputTransform exposed(d);
  exposed.apply_rgb(grey, 1);
  CHECK(grey[0] == Approx(0.4614f).margin(2e-4));
  CHECK_THAT(exposed.description(), Catch::Contains("exposure +1 stops"));
  // Its inverse undoes it.
  d.inverse = true;
  OutputTransform(d).apply_rgb(grey, 1);
  CHECK(grey[0] == Approx(0.09f).margin(1e-5));
  d.exposure = std::nan("");
  CHECK_THROWS_AS(OutputTransform(d), InputError);
}

TEST_CASE("a look is applied in its process space", "[color]") {
  // "Plus One Stop" doubles scene-linear values.
  float rgb[3] = {0.18f, 0.25f, 1.0f};
  OutputTransform t(space_params("", "Linear Rec.709 (sRGB)", {"Plus One Stop"}));
  t.apply_rgb(rgb, 1);
  CHECK(rgb[0] == Approx(0.36f).margin(1e-5));
  CHECK(rgb[1] == Approx(0.5f).margin(1e-5));
  CHECK(rgb[2] == Approx(2.0f).margin(1e-5));
  // Through a display, the look comes before the view: 0.09 plus a stop is 0.18 -> 0.4614.
  OutputTransformParams p = display_params(bundled_config_path(), "sRGB", "Standard");
  p.looks = {"Plus One Stop"};
  float grey[3] = {0.09f, 0.09f, 0.09f};
  OutputTransform(p).apply_rgb(grey, 1);
  CHECK(grey[0] == Approx(0.4614f).margin(2e-4));
}

TEST_CASE("a user's config with a LUT file on its search path works", "[color]") {
  ScratchDir dir;
  std::filesystem::create_directories(dir.path() / "luts");
  // A 1D LUT that halves [0, 1].
  std::ofstream(dir.file("luts/half.cube")) << "LUT_1D_SIZE 2\n0 0 0\n0.5 0.5 0.5\n";
  const std::string config = dir.file("lut.ocio");
  std::ofstream(config)
      << "ocio_profile_version: 2.1\nsearch_path: luts\nroles:\n  default: lin\n"
         "  scene_linear: lin\ndisplays:\n  Mon:\n    - !<View> {name: Halved, colorspace: "
         "halved}\ncolorspaces:\n  - !<ColorSpace>\n    name: lin\n  - !<ColorSpace>\n"
         "    name: halved\n    from_scene_reference: !<FileTransform> {src: half.cube, "
         "interpolation: linear}\n";
  OutputTransformParams p;
  p.config = config;
  OutputTransform t(p);
  CHECK(t.view() == "Halved");
  float rgb[3] = {0.4f, 1.0f, 0.0f};
  t.apply_rgb(rgb, 1);
  CHECK(rgb[0] == Approx(0.2f).margin(1e-4));
  CHECK(rgb[1] == Approx(0.5f).margin(1e-4));
  CHECK(rgb[2] == Approx(0.0f).margin(1e-4));
  // The same LUT by colour space name.
  p.output_space = "halved";
  float g[3] = {0.8f, 0.8f, 0.8f};
  OutputTransform(p).apply_rgb(g, 1);
  CHECK(g[0] == Approx(0.4f).margin(1e-4));
}

TEST_CASE("config listings, file rules and chromaticities", "[color]") {
  const ConfigSummary c = describe_config(bundled_config_path());
  CHECK(c.default_display == "sRGB");
  REQUIRE(c.displays.size() == 3);
  for (const auto& d : c.displays) {
    CHECK(std::count(d.views.begin(), d.views.end(), "Raw") == 1);
    CHECK(std::count(d.views.begin(), d.views.end(), "Standard") == 1);
    CHECK(std::count(d.views.begin(), d.views.end(), "ACES 1.0 - SDR Video") == 1);
  }
  CHECK(std::count_if(c.roles.begin(), c.roles.end(), [](const auto& r) {
          return r.first == "scene_linear" && r.second == "Linear Rec.709 (sRGB)";
        }) == 1);
  CHECK(!c.looks.empty());
  for (const char* name : {"ACEScg", "ACES2065-1", "CIE-XYZ-D65", "sRGB - Texture"})
    CHECK(std::count_if(c.color_spaces.begin(), c.color_spaces.end(),
                        [&](const auto& s) { return s.name == name; }) == 1);

  CHECK(color_space_for_file(bundled_config_path(), "photo.png") == "sRGB - Texture");
  CHECK(color_space_for_file(bundled_config_path(), "render.exr") == "Linear Rec.709 (sRGB)");

  const std::vector<float> rec709 =
      color_space_chromaticities(bundled_config_path(), "Linear Rec.709 (sRGB)");
  const float expected[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
  REQUIRE(rec709.size() == 8);
  for (int i = 0; i < 8; ++i) CHECK(rec709[size_t(i)] == Approx(expected[i]).margin(1e-3));
  CHECK(color_space_chromaticities(bundled_config_path(), "sRGB - Texture").empty());  // not linear
}

TEST_CASE("the bundled config passes ociocheck", "[color]") {
  if (std::system("command -v ociocheck >/dev/null 2>&1") != 0) FAIL("ociocheck is not installed");
  const std::string cmd = "ociocheck --iconfig '" + bundled_config_path() + "' >/dev/null 2>&1";
  CHECK(std::system(cmd.c_str()) == 0);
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

TEST_CASE("ACES spaces carry the ACES white, Rec.709 the D65 white", "[color]") {
  const std::string cfg = bundled_config_path();
  const std::vector<float> aces = color_space_chromaticities(cfg, "ACEScg");
  REQUIRE(aces.size() == 8);
  CHECK(aces[0] == Approx(0.713f).margin(1e-4));  // AP1 red
  CHECK(aces[6] == Approx(0.32168f).margin(1e-4));
  CHECK(aces[7] == Approx(0.33767f).margin(1e-4));
  const std::vector<float> rec709 = color_space_chromaticities(cfg, "Linear Rec.709 (sRGB)");
  REQUIRE(rec709.size() == 8);
  CHECK(rec709[0] == Approx(0.64f).margin(1e-4));
  CHECK(rec709[6] == Approx(0.3127f).margin(1e-4));
  CHECK(rec709[7] == Approx(0.3290f).margin(1e-4));
}

TEST_CASE("an EXR's colour space is read from its tag, else from its chromaticities", "[color]") {
  ScratchDir dir;
  const std::string cfg = bundled_config_path();
  Image img(4, 4);
  for (const char* c : {"R", "G", "B"}) img.add_channel(c);
  ExrMetadata tagged;
  tagged.strings["penumbra:colorspace"] = "ACEScg";
  write_exr(dir.file("tagged.exr"), img, ExrPixelType::float32, tagged);
  std::string why;
  CHECK(color_space_of_exr(cfg, read_exr_info(dir.file("tagged.exr")), &why) == "ACEScg");
  CHECK(why == "its penumbra:colorspace attribute");
  ExrMetadata by_primaries;
  by_primaries.chromaticities = color_space_chromaticities(cfg, "ACEScg");
  write_exr(dir.file("primaries.exr"), img, ExrPixelType::float32, by_primaries);
  CHECK(color_space_of_exr(cfg, read_exr_info(dir.file("primaries.exr")), &why) == "ACEScg");
  CHECK(why == "its chromaticities");
  ExrMetadata unknown;
  unknown.rec709_chromaticities = false;
  unknown.strings["penumbra:colorspace"] = "no such space";
  write_exr(dir.file("unknown.exr"), img, ExrPixelType::float32, unknown);
  CHECK(color_space_of_exr(cfg, read_exr_info(dir.file("unknown.exr"))).empty());
}

TEST_CASE("EXR data and display windows survive a write and a read", "[color]") {
  ScratchDir dir;
  Image img(3, 2);
  img.add_channel("R").values = {1, 2, 3, 4, 5, 6};
  ExrMetadata meta;
  meta.data_x = 10, meta.data_y = -4;
  meta.display_window = ExrWindow{0, -8, 31, 23};
  write_exr(dir.file("w.exr"), img, ExrPixelType::float32, meta);
  ExrFileInfo info;
  const Image back = read_exr(dir.file("w.exr"), &info);
  CHECK((info.data_window.x0 == 10 && info.data_window.y0 == -4 && info.data_window.x1 == 12 &&
         info.data_window.y1 == -3));
  CHECK((info.display_window.x0 == 0 && info.display_window.y0 == -8 &&
         info.display_window.x1 == 31 && info.display_window.y1 == 23));
  CHECK(back.at("R").values == img.at("R").values);
}

TEST_CASE("a PNG without alpha is written as RGB", "[color]") {
  ScratchDir dir;
  std::vector<uint8_t> rgba(4 * 4 * 4, 200);
  PngMetadata meta;
  meta.alpha = false;
  write_png(dir.file("rgb.png"), 4, 4, rgba, meta);
  std::ifstream in(dir.file("rgb.png"), std::ios::binary);
  char header[26];
  in.read(header, 26);
  CHECK(int(header[25]) == 2);  // IHDR colour type 2: RGB
  const Image back = read_png(dir.file("rgb.png"));
  CHECK(back.at("G").values[5] == Approx(200 / 255.0f));
}

TEST_CASE("EXR compressions: none, zip and piz are lossless, dwaa is close", "[color]") {
  ScratchDir dir;
  Image img(37, 21);  // not a multiple of any block height
  for (const char* c : {"R", "G", "B", "visibility.tests"}) {
    std::vector<float>& v = img.add_channel(c).values;
    for (size_t i = 0; i < v.size(); ++i) v[i] = float(std::sin(0.1 * double(i)) + 1.5);
  }
  for (const char* name : {"none", "zip", "piz", "dwaa"}) {
    INFO(name);
    REQUIRE(exr_compression_named(name));
    ExrMetadata meta;
    meta.compression = *exr_compression_named(name);
    write_exr(dir.file(std::string(name) + ".exr"), img, ExrPixelType::float32, meta);
    const Image back = read_exr(dir.file(std::string(name) + ".exr"));
    for (const char* c : {"R", "visibility.tests"})
      for (size_t i = 0; i < img.pixel_count(); ++i) {
        if (std::string(name) == "dwaa")
          CHECK(back.at(c).values[i] == Approx(img.at(c).values[i]).epsilon(0.05));
        else
          CHECK(back.at(c).values[i] == img.at(c).values[i]);
      }
  }
  CHECK_FALSE(exr_compression_named("lzma"));
}
