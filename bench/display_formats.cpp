// Display image encoders side by side: each format's encode time for one image, and the 8-bit
// PNG by libpng (what Penumbra writes) against OpenImageIO's, to say why libpng stays.
//
//   build/bench/display_formats [--size 2048] [--rounds 5]
//
// The image is the default scene rendered small and scaled up (the pixels a render gives: smooth
// gradients and edges), through the bundled config's sRGB / Standard view. Times are the median
// of --rounds encodes taken in turn, one thread for the encoder as in a render's output step.

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "penumbra/color/display_image.h"
#include "penumbra/color/image_io.h"
#include "penumbra/color/output_transform.h"
#include "penumbra/render.h"
#include "penumbra/scene_loader.h"

using namespace penumbra;

namespace {

double median_seconds(int rounds, const std::function<size_t()>& run, size_t& bytes) {
  std::vector<double> t;
  for (int r = 0; r < rounds; ++r) {
    const auto start = std::chrono::steady_clock::now();
    bytes = run();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int size = 2048, rounds = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--rounds")) rounds = std::atoi(argv[i + 1]);
  }
  RenderParams p;
  p.width = size / 4, p.height = size * 3 / 16;
  p.pixel_samples = 1;
  const Image small = render(load_scene(PENUMBRA_SOURCE_DIR "/data/scenes/default.json"), p).image;
  Image image(size, size * 3 / 4);
  for (const char* c : {"R", "G", "B"}) {
    std::vector<float>& to = image.add_channel(c).values;
    const std::vector<float>& from = small.at(c).values;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        to[size_t(y) * size_t(image.width) + size_t(x)] =
            from[size_t(y / 4) * size_t(small.width) + size_t(x / 4)];
  }
  const color::OutputTransform view({});
  const color::DisplayPixels pixels = view.to_display(image);
  const color::DisplayPixels linear = color::display_pixels_of(image, false);
  std::printf("| encoder (%dx%d) | seconds | bytes |\n|---|---:|---:|\n", image.width,
              image.height);
  auto row = [&](const char* name, const std::function<size_t()>& run) {
    size_t bytes = 0;
    const double s = median_seconds(rounds, run, bytes);
    std::printf("| %s | %.4f | %zu |\n", name, s, bytes);
  };
  auto ours = [&](color::DisplayFormat f, int bits, const color::DisplayPixels& px) {
    return [&, f, bits] {
      color::DisplayImageOptions o;
      o.bit_depth = bits;
      return color::encode_display_image(f, px, o).size();
    };
  };
  row("PNG 8-bit, libpng (dithered)", ours(*color::display_format_named("png"), 8, pixels));
  row("PNG 8-bit, libpng, --dither off", [&] {
    color::DisplayImageOptions o;
    o.dither = false;
    return color::encode_display_image(*color::display_format_named("png"), pixels, o).size();
  });
  row("PNG 8-bit, OpenImageIO", [&] {
    std::vector<uint8_t> rgb(pixels.values.size());
    for (size_t i = 0; i < rgb.size(); ++i)
      rgb[i] = color::quantise_8bit(pixels.values[i], i / 3, int(i % 3), true);
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    OIIO::Filesystem::IOProxy* pp = &proxy;
    OIIO::ImageSpec spec(pixels.width, pixels.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &pp);
    auto out = OIIO::ImageOutput::create("x.png");
    out->open("x.png", spec);
    out->write_image(OIIO::TypeDesc::UINT8, rgb.data());
    out->close();
    return bytes.size();
  });
  row("PNG 16-bit, OpenImageIO", ours(*color::display_format_named("png"), 16, pixels));
  row("TIFF 8-bit, OpenImageIO", ours(*color::display_format_named("tiff"), 8, pixels));
  row("TIFF 16-bit, OpenImageIO", ours(*color::display_format_named("tiff"), 16, pixels));
  row("JPEG quality 95, OpenImageIO", ours(*color::display_format_named("jpeg"), 8, pixels));
  row("Radiance HDR, OpenImageIO", ours(*color::display_format_named("hdr"), 8, linear));
  return 0;
}
