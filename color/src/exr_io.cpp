// OpenEXR reading and writing (OpenEXR 3.1). Only this file includes OpenEXR.

#include <ImfChannelList.h>
#include <ImfChromaticities.h>
#include <ImfDeepScanLineInputPart.h>
#include <ImfDeepScanLineOutputPart.h>
#include <ImfDeepTiledInputPart.h>
#include <ImfDeepTiledOutputPart.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <ImfTiledInputPart.h>
#include <ImfTiledOutputPart.h>
#include <half.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <thread>

#include "penumbra/atomic_file.h"
#include "penumbra/cancel.h"
#include "penumbra/color/image_io.h"
#include "penumbra/error.h"
#include "penumbra/input_file.h"
#include "penumbra/scene_loader.h"

namespace penumbra::color {

namespace {

// A multi-part file: `first` (the image written) and every further part of `source`, copied
// as it is, whatever its kind (scanline, tiled, deep).
// An OpenEXR output stream into memory: the file is encoded whole before a byte of it is
// written, so that the one write function (penumbra/file_write.h) sees every byte.
class MemoryStream : public Imf::OStream {
 public:
  MemoryStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    // Appends as the file grows (no zero fill), overwrites where OpenEXR went back (its offset
    // table, written last).
    const size_t at = size_t(position_), count = size_t(n);
    const size_t inside = at < bytes.size() ? std::min(count, bytes.size() - at) : 0;
    if (inside) std::memcpy(bytes.data() + at, c, inside);
    if (inside < count) {
      if (at > bytes.size()) bytes.resize(at);
      bytes.append(c + inside, count - inside);
    }
    position_ = at + count;
  }
  uint64_t tellp() override { return position_; }
  void seekp(uint64_t position) override { position_ = position; }
  std::string bytes;

 private:
  uint64_t position_ = 0;
};

void write_with_other_parts(Imf::OStream& tmp, Imf::Header first, const Imf::FrameBuffer& frame,
                            int height, const std::string& source) {
  Imf::MultiPartInputFile in(source.c_str());
  std::vector<Imf::Header> headers;
  first.setName(in.header(0).hasName() ? in.header(0).name() : std::string("rgba"));
  first.setType(Imf::SCANLINEIMAGE);
  headers.push_back(first);
  for (int k = 1; k < in.parts(); ++k) headers.push_back(in.header(k));
  Imf::MultiPartOutputFile out(tmp, headers.data(), int(headers.size()));
  Imf::OutputPart part0(out, 0);
  part0.setFrameBuffer(frame);
  part0.writePixels(height);
  for (int k = 1; k < in.parts(); ++k) {
    const std::string type = in.header(k).hasType() ? in.header(k).type() : Imf::SCANLINEIMAGE;
    auto copy = [&](auto output, auto input) { output.copyPixels(input); };
    if (type == Imf::TILEDIMAGE)
      copy(Imf::TiledOutputPart(out, k), Imf::TiledInputPart(in, k));
    else if (type == Imf::DEEPSCANLINE)
      copy(Imf::DeepScanLineOutputPart(out, k), Imf::DeepScanLineInputPart(in, k));
    else if (type == Imf::DEEPTILE)
      copy(Imf::DeepTiledOutputPart(out, k), Imf::DeepTiledInputPart(in, k));
    else
      copy(Imf::OutputPart(out, k), Imf::InputPart(in, k));
  }
}

}  // namespace

std::optional<ExrCompression> exr_compression_named(const std::string& name) {
  if (name == "none") return ExrCompression::none;
  if (name == "zip") return ExrCompression::zip;
  if (name == "piz") return ExrCompression::piz;
  if (name == "dwaa") return ExrCompression::dwaa;
  return std::nullopt;
}

void write_exr(const std::string& path, const Image& image, ExrPixelType type,
               const ExrMetadata& metadata) {
  std::string bytes;
  try {
    bytes = encode_exr(image, type, metadata);
  } catch (const CancelledError&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path + ": " + e.what());
  }
  write_file_atomically(path, std::move(bytes));
}

size_t clamp_for_half(Image& image) {
  constexpr float kHalfMax = 65504.0f;
  size_t clamped = 0;
  for (ImageChannel& c : image.channels)
    for (float& v : c.values)
      if (std::isfinite(v) && std::fabs(v) > kHalfMax) {
        v = std::copysign(kHalfMax, v);
        ++clamped;
      }
  return clamped;
}

std::string encode_exr(const Image& image, ExrPixelType type, const ExrMetadata& metadata) {
  // OpenEXR compresses blocks on its own thread pool: one thread per core, set once. Without
  // it, compression runs on one thread and serialises the end of every render.
  static const bool threads_set = [] {
    Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
    return true;
  }();
  (void)threads_set;
  if (image.width <= 0 || image.height <= 0) throw Error("cannot write an empty image");
  for (const ImageChannel& c : image.channels)
    if (c.values.size() != image.pixel_count())
      throw Error("channel '" + c.name + "' has the wrong number of values");

  const Imath::Box2i data({metadata.data_x, metadata.data_y},
                          {metadata.data_x + image.width - 1, metadata.data_y + image.height - 1});
  const Imath::Box2i display =
      metadata.display_window
          ? Imath::Box2i({metadata.display_window->x0, metadata.display_window->y0},
                         {metadata.display_window->x1, metadata.display_window->y1})
          : data;
  Imf::Header header(display, data);
  switch (metadata.compression) {
    case ExrCompression::none:
      header.compression() = Imf::NO_COMPRESSION;
      break;
    case ExrCompression::zip:
      header.compression() = Imf::ZIP_COMPRESSION;
      header.zipCompressionLevel() = 1;  // 30% faster than 4, files 2% larger
      break;
    case ExrCompression::piz:
      header.compression() = Imf::PIZ_COMPRESSION;
      break;
    case ExrCompression::dwaa:
      header.compression() = Imf::DWAA_COMPRESSION;
      break;
  }
  if (metadata.chromaticities.size() == 8) {
    const std::vector<float>& c = metadata.chromaticities;
    Imf::addChromaticities(
        header, Imf::Chromaticities({c[0], c[1]}, {c[2], c[3]}, {c[4], c[5]}, {c[6], c[7]}));
  } else if (metadata.rec709_chromaticities) {
    Imf::addChromaticities(header, Imf::Chromaticities());  // Rec.709, D65
  }
  for (const auto& [name, value] : metadata.strings)
    header.insert(name, Imf::StringAttribute(value));

  const Imf::PixelType pixel_type = type == ExrPixelType::half ? Imf::HALF : Imf::FLOAT;
  std::vector<std::vector<half>> halves;
  if (type == ExrPixelType::half) {
    halves.reserve(image.channels.size());
    for (const ImageChannel& c : image.channels)
      halves.emplace_back(c.values.begin(), c.values.end());
  }
  Imf::FrameBuffer frame;
  for (size_t k = 0; k < image.channels.size(); ++k) {
    const ImageChannel& c = image.channels[k];
    header.channels().insert(c.name, Imf::Channel(pixel_type));
    char* base = type == ExrPixelType::half
                     ? reinterpret_cast<char*>(halves[k].data())
                     : reinterpret_cast<char*>(const_cast<float*>(c.values.data()));
    const size_t elem = type == ExrPixelType::half ? sizeof(half) : sizeof(float);
    // The base is offset so that data-window coordinates index the buffer from 0.
    base -= (int64_t(data.min.x) + int64_t(data.min.y) * image.width) * int64_t(elem);
    frame.insert(c.name, Imf::Slice(pixel_type, base, elem, elem * size_t(image.width)));
  }
  MemoryStream stream;
  try {
    if (!metadata.other_parts_from.empty()) {
      write_with_other_parts(stream, header, frame, image.height, metadata.other_parts_from);
      return std::move(stream.bytes);
    }
    Imf::OutputFile file(stream, header);
    file.setFrameBuffer(frame);
    // In bands, so that a cancel stops a large frame within a fraction of a second; 256
    // lines are 16 ZIP blocks, enough to keep the thread pool busy.
    for (int done = 0; done < image.height; done += 256) {
      if (cancel_requested()) throw CancelledError();
      file.writePixels(std::min(256, image.height - done));
    }
  } catch (const CancelledError&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(std::string("cannot write EXR: ") + e.what());
  }
  return std::move(stream.bytes);
}

namespace {

// OpenEXR trusts the sizes in a header: a string attribute claiming gigabytes is allocated and
// filled before anything fails, and a huge data window sizes the offset tables. The header is
// walked here first, each attribute's size checked against the bytes the file has.
class ExrHeaderCheck {
 public:
  explicit ExrHeaderCheck(const std::string& path)
      : path_(path), size_(int64_t(require_regular_input(path))), in_(path, std::ios::binary) {
    if (!in_) throw InputError(path, "", "cannot open");
  }

  // Returns the number of parts.
  int run() {
    if (size_ < 8 || read_int() != 20000630) fail("no OpenEXR magic number");
    const int32_t version = read_int();
    max_name_ = (version & 0x400) ? 255 : 31;
    const bool multipart = version & 0x1000;
    int parts = 0;
    for (int part = 0;; ++part) {
      std::string name;
      read_name(name);
      if (name.empty()) {
        if (part == 0) fail("empty header");
        break;  // the end of a multipart file's headers
      }
      parts = part + 1;
      for (int attributes = 0; !name.empty(); ++attributes) {
        if (attributes > 10000) fail("too many attributes");
        check_attribute(name, part);
        read_name(name);
      }
      if (!multipart) break;
    }
    check_pixels_fit();
    return parts;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_, "", "not a valid EXR: " + what);
  }
  int32_t read_int() {
    unsigned char b[4];
    if (!in_.read(reinterpret_cast<char*>(b), 4)) fail("truncated header");
    return int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                   uint32_t(b[3]) << 24);
  }
  void read_name(std::string& out) {
    out.clear();
    for (char c; in_.get(c);) {
      if (c == 0) return;
      if (out.size() >= max_name_) fail("attribute name too long");
      out += c;
    }
    fail("truncated header");
  }

  // One attribute after its name: type, size, and the contents of the types OpenEXR sizes
  // things by.
  void check_attribute(const std::string& name, int part) {
    std::string type;
    read_name(type);
    const int32_t bytes = read_int();
    if (bytes < 0 || bytes > size_ - int64_t(in_.tellg()))
      fail("attribute '" + name + "' claims " + std::to_string(bytes) +
           " bytes, more than the file has");
    // OpenEXR reads the types it knows by their own layout, not by the size the file gives: a
    // size that disagrees would leave it parsing the next attribute from the wrong place.
    static const std::map<std::string, int32_t> fixed = {{"box2i", 16},
                                                         {"box2f", 16},
                                                         {"chromaticities", 32},
                                                         {"compression", 1},
                                                         {"envmap", 1},
                                                         {"lineOrder", 1},
                                                         {"deepImageState", 1},
                                                         {"float", 4},
                                                         {"double", 8},
                                                         {"int", 4},
                                                         {"v2i", 8},
                                                         {"v2f", 8},
                                                         {"v2d", 16},
                                                         {"v3i", 12},
                                                         {"v3f", 12},
                                                         {"v3d", 24},
                                                         {"m33f", 36},
                                                         {"m33d", 72},
                                                         {"m44f", 64},
                                                         {"m44d", 128},
                                                         {"keycode", 28},
                                                         {"timecode", 8},
                                                         {"rational", 8},
                                                         {"tiledesc", 9}};
    const auto known = fixed.find(type);
    if (known != fixed.end() && bytes != known->second)
      fail("attribute '" + name + "' of type " + type + " has size " + std::to_string(bytes) +
           ", not " + std::to_string(known->second));
    const int64_t start = int64_t(in_.tellg());
    if (name == "dataWindow" && type == "box2i") {
      const int64_t x0 = read_int(), y0 = read_int(), x1 = read_int(), y1 = read_int();
      const int64_t w = x1 - x0 + 1, h = y1 - y0 + 1;
      constexpr int64_t kMaxPixels = int64_t(1) << 28;
      if (w <= 0 || h <= 0 || w > kMaxPixels || h > kMaxPixels || w * h > kMaxPixels)
        throw InputError(path_, "",
                         "unsupported data window " + std::to_string(w) + "x" + std::to_string(h));
      if (part == 0) window_ = {w, h};
    } else if (type == "chlist") {
      // Channel entries (name, then 16 bytes) up to an empty name, exactly filling the size.
      std::string channel;
      for (;;) {
        read_name(channel);
        if (channel.empty()) break;
        if (part == 0) ++channels_;
        in_.seekg(16, std::ios::cur);
        if (!in_ || int64_t(in_.tellg()) - start > bytes) fail("channel list overruns its size");
      }
      if (int64_t(in_.tellg()) - start != bytes) fail("channel list does not fill its size");
    } else if (type == "preview") {
      if (bytes < 8) fail("preview too small");
      const int64_t w = uint32_t(read_int()), h = uint32_t(read_int());
      if (w > bytes || h > bytes || 8 + 4 * w * h != bytes)
        fail("preview size does not match its dimensions");
    } else if (type == "stringvector") {
      for (int64_t used = 0; used < bytes;) {
        const int32_t length = read_int();
        if (length < 0 || used + 4 + length > bytes) fail("string vector overruns its size");
        in_.seekg(length, std::ios::cur);
        used += 4 + length;
      }
    }
    in_.seekg(start + bytes);
    if (!in_) fail("truncated header");
  }

  // Pixels the file cannot hold: even deflate, the strongest of EXR's codecs, packs at most
  // about 1032:1, and every channel takes at least 2 bytes a pixel (half). Then the memory that
  // reading takes: every channel decoded to float and copied once.
  void check_pixels_fit() const {
    const double decoded = 2.0 * double(window_.first) * double(window_.second) *
                           double(std::max<int64_t>(channels_, 1));
    if (decoded > 1100.0 * double(size_) + 65536.0)
      fail("its " + std::to_string(window_.first) + "x" + std::to_string(window_.second) +
           " data window of " + std::to_string(channels_) +
           " channels cannot be held in a file of " + std::to_string(size_) + " bytes");
    require_memory(2.0 * decoded * 2.0, 0.8, path_, "reading it");
  }

  const std::string& path_;
  const int64_t size_;
  std::ifstream in_;
  size_t max_name_ = 31;
  std::pair<int64_t, int64_t> window_{0, 0};  // the first part's: the one read
  int64_t channels_ = 0;
};

int check_exr_header(const std::string& path) {
  return ExrHeaderCheck(path).run();
}

}  // namespace

namespace {

ExrFileInfo info_of(const Imf::InputFile& file, int parts) {
  ExrFileInfo info;
  const Imf::Header& header = file.header();
  bool all_half = header.channels().begin() != header.channels().end();
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it)
    all_half &= it.channel().type == Imf::HALF;
  info.pixel_type = all_half ? ExrPixelType::half : ExrPixelType::float32;
  for (auto it = header.begin(); it != header.end(); ++it)
    if (auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
      info.strings[it.name()] = text->value();
  if (Imf::hasChromaticities(header)) {
    const Imf::Chromaticities& c = Imf::chromaticities(header);
    info.chromaticities = {c.red.x,  c.red.y,  c.green.x, c.green.y,
                           c.blue.x, c.blue.y, c.white.x, c.white.y};
  }
  const Imath::Box2i& dw = header.dataWindow();
  const Imath::Box2i& sw = header.displayWindow();
  info.data_window = {dw.min.x, dw.min.y, dw.max.x, dw.max.y};
  info.display_window = {sw.min.x, sw.min.y, sw.max.x, sw.max.y};
  info.parts = parts;
  return info;
}

}  // namespace

ExrFileInfo read_exr_info(const std::string& path) {
  const int parts = check_exr_header(path);
  try {
    Imf::InputFile file(path.c_str());
    return info_of(file, parts);
  } catch (const std::exception& e) {
    throw InputError(path, "", std::string("cannot read EXR: ") + e.what());
  }
}

Image read_exr(const std::string& path, ExrFileInfo* info) {
  const int parts = check_exr_header(path);
  try {
    Imf::InputFile file(path.c_str());
    if (info) *info = info_of(file, parts);
    const Imath::Box2i dw = file.header().dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w * h > (int64_t(1) << 28))
      throw InputError(path, "",
                       "unsupported data window " + std::to_string(w) + "x" + std::to_string(h));
    Image image{int(w), int(h)};
    Imf::FrameBuffer frame;
    for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
      ImageChannel& c = image.add_channel(it.name());
      // The slice base is offset so that data-window coordinates index the vector from 0.
      char* base = reinterpret_cast<char*>(c.values.data()) -
                   (int64_t(dw.min.x) + int64_t(dw.min.y) * w) * int64_t(sizeof(float));
      frame.insert(it.name(),
                   Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * size_t(w)));
    }
    file.setFrameBuffer(frame);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "", std::string("cannot read EXR: ") + e.what());
  }
}

}  // namespace penumbra::color
