// PNG reading and writing with libpng's classic API (the simplified API cannot write text
// chunks). libpng reports errors by longjmp, so each function keeps the setjmp frame free of
// objects with destructors and turns the jump into an exception afterwards.

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

#include "penumbra/atomic_file.h"
#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/input_file.h"

namespace penumbra::color {
namespace {

struct ErrorSink {
  char message[256] = {0};
};

void on_png_error(png_structp png, png_const_charp msg) {
  auto* sink = static_cast<ErrorSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof(sink->message), "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

// Returns false with sink.message set when libpng failed.
void append_png_bytes(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<char*>(data), n);
}
void flush_nothing(png_structp) {}

bool write_png_file(std::string& out, int width, int height, const uint8_t* rgba, png_text* texts,
                    int text_count, const PngMetadata& metadata, ErrorSink& sink) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, on_png_error, on_png_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out, append_png_bytes, flush_nothing);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8,
               metadata.alpha ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);  // a third faster than zlib's 6, files 28% larger
  if (metadata.srgb) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  if (text_count) png_set_text(png, info, texts, text_count);
  png_write_info(png, info);
  if (!metadata.alpha) png_set_filler(png, 0, PNG_FILLER_AFTER);  // drops the A bytes
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(rgba + size_t(y) * size_t(width) * 4));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

struct ReadResult {
  png_uint_32 width = 0, height = 0;
  uint8_t* pixels = nullptr;  // malloc'd RGBA8
  int srgb = 0;
  png_textp texts = nullptr;
  int text_count = 0;
};

bool read_png_file(FILE* fp, ReadResult& out, ErrorSink& sink, png_structp& png, png_infop& info) {
  png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &sink, on_png_error, on_png_warning);
  if (!png) return false;
  info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, fp);
  png_set_user_limits(png, 1u << 16, 1u << 16);
  png_set_chunk_malloc_max(png, 16u << 20);
  png_set_chunk_cache_max(png, 1000);
  png_read_info(png, info);
  out.width = png_get_image_width(png, info);
  out.height = png_get_image_height(png, info);
  if (uint64_t(out.width) * out.height > (uint64_t(1) << 28)) png_error(png, "image too large");
  int color = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  // Normalise every PNG to 8-bit RGBA.
  if (depth == 16) png_set_strip_16(png);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (!(color & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
    png_set_filler(png, 0xFF, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  out.pixels = static_cast<uint8_t*>(std::malloc(size_t(out.width) * out.height * 4));
  if (!out.pixels) png_error(png, "out of memory");
  for (png_uint_32 y = 0; y < out.height; ++y)
    png_read_row(png, out.pixels + size_t(y) * out.width * 4, nullptr);
  png_read_end(png, info);
  int intent;
  out.srgb = png_get_sRGB(png, info, &intent) ? 1 : 0;
  png_get_text(png, info, &out.texts, &out.text_count);
  return true;
}

}  // namespace

void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba,
               const PngMetadata& metadata) {
  std::string bytes;
  try {
    bytes = encode_png(width, height, rgba, metadata);
  } catch (const std::exception& e) {
    throw Error(path + ": " + e.what());
  }
  write_file_atomically(path, std::move(bytes));
}

std::string encode_png(int width, int height, const std::vector<uint8_t>& rgba,
                       const PngMetadata& metadata) {
  if (width <= 0 || height <= 0 || rgba.size() != size_t(width) * size_t(height) * 4)
    throw Error("PNG pixel buffer does not match " + std::to_string(width) + "x" +
                std::to_string(height));
  std::vector<png_text> texts;
  for (const auto& [key, value] : metadata.text) {
    png_text t{};
    t.compression = PNG_TEXT_COMPRESSION_NONE;
    t.key = const_cast<char*>(key.c_str());
    t.text = const_cast<char*>(value.c_str());
    t.text_length = value.size();
    texts.push_back(t);
  }
  std::string bytes;
  ErrorSink sink;
  if (!write_png_file(bytes, width, height, rgba.data(), texts.data(), int(texts.size()), metadata,
                      sink))
    throw Error(std::string("cannot write PNG: ") + sink.message);
  return bytes;
}

namespace {

// libpng treats an oversized ancillary chunk as a benign error and allocates what its length
// says before the read fails (found by fuzzing: 1.9 GB for a tEXt chunk of a 451-byte file).
// The chunk lengths are checked against the file here first.
void check_png_chunks(FILE* fp, const std::string& path) {
  std::fseek(fp, 0, SEEK_END);
  const long size = std::ftell(fp);
  std::fseek(fp, 0, SEEK_SET);
  unsigned char b[8];
  if (size < 8 || std::fread(b, 1, 8, fp) != 8 || png_sig_cmp(b, 0, 8) != 0)
    throw InputError(path, "", "not a PNG file (no PNG signature)");
  long at = 8;
  for (int chunks = 0; at + 8 <= size; ++chunks) {
    if (std::fread(b, 1, 8, fp) != 8) break;
    const uint32_t length =
        uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | b[3];
    const std::string type(reinterpret_cast<char*>(b + 4), 4);
    if (length > 0x7fffffffu || long(length) > size - at - 12)
      throw InputError(path, "",
                       "cannot read PNG: chunk " + std::to_string(chunks + 1) + " ('" + type +
                           "') claims " + std::to_string(length) +
                           " bytes, more than the file has");
    if (type == "IEND") break;
    at += 12 + long(length);
    std::fseek(fp, at, SEEK_SET);
  }
  std::fseek(fp, 0, SEEK_SET);
}

}  // namespace

Image read_png(const std::string& path, PngMetadata* metadata) {
  const uint64_t size = require_regular_input(path);  // no FIFO, no device
  FilePtr fp(std::fopen(path.c_str(), "rb"));
  if (!fp) throw InputError(path, "", std::strerror(errno));
  check_png_chunks(fp.get(), path);
  // The pixels IHDR claims, against what the file can hold (deflate packs at most about 1032:1)
  // and what the process may allocate: libpng would allocate them first.
  unsigned char ihdr[8];
  if (std::fseek(fp.get(), 16, SEEK_SET) == 0 && std::fread(ihdr, 1, 8, fp.get()) == 8) {
    auto be32 = [](const unsigned char* b) {
      return uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | b[3];
    };
    const double w = be32(ihdr), h = be32(ihdr + 4), decoded = w * h * 4;
    if (w * h / 8 > 1100.0 * double(size) + 65536.0)  // at least a bit a pixel in the stream
      throw InputError(path, "",
                       "cannot read PNG: its " + std::to_string(uint64_t(w)) + "x" +
                           std::to_string(uint64_t(h)) + " pixels cannot be held in a file of " +
                           std::to_string(size) + " bytes");
    require_memory(decoded, 0.8, path, "reading it");
  }
  std::fseek(fp.get(), 0, SEEK_SET);
  ErrorSink sink;
  ReadResult r;
  png_structp png = nullptr;
  png_infop info = nullptr;
  bool ok = read_png_file(fp.get(), r, sink, png, info);
  Image image;
  if (ok) {
    image = Image(int(r.width), int(r.height));
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) {
      std::vector<float>& v = image.add_channel(names[c]).values;
      for (size_t i = 0; i < v.size(); ++i) v[i] = r.pixels[4 * i + size_t(c)] / 255.0f;
    }
    if (metadata) {
      metadata->srgb = r.srgb != 0;
      metadata->text.clear();
      for (int i = 0; i < r.text_count; ++i)
        metadata->text[r.texts[i].key] = r.texts[i].text ? r.texts[i].text : "";
    }
  }
  std::free(r.pixels);
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok)
    throw InputError(
        path, "",
        std::string("cannot read PNG: ") + (sink.message[0] ? sink.message : "not a PNG file"));
  return image;
}

}  // namespace penumbra::color
