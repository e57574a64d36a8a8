#include "readable_copy.h"

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "declared_counts.h"
#include "penumbra/error.h"

namespace penumbra::geometry {
namespace {

struct Property {
  bool list = false;
  size_t count_size = 0, item_size = 0;  // bytes (binary); a scalar's size is item_size
  bool keep = true;
};
struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

// An unsigned list count of `size` bytes in the file's byte order.
uint64_t read_count(const unsigned char* p, size_t size, bool big_endian) {
  uint64_t v = 0;
  for (size_t i = 0; i < size; ++i) v |= uint64_t(p[big_endian ? size - 1 - i : i]) << (8 * i);
  return v;
}

std::string temporary_copy_name(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return (std::filesystem::temp_directory_path() /
          ("penumbra-ply-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) +
           std::filesystem::path(path).extension().string()))
      .string();
}

}  // namespace

std::string ply_without_data_lists(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> header;
  std::vector<Element> elements;
  std::string format;
  bool strip = false;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string keyword, a, b, c, name;
    words >> keyword;
    if (keyword == "format") words >> format;
    if (keyword == "element") {
      elements.push_back({});
      words >> elements.back().name >> elements.back().count;
    }
    if (keyword == "property" && !elements.empty()) {
      Property p;
      words >> a;
      if (a == "list") {
        words >> b >> c >> name;
        p.list = true, p.count_size = ply_type_size(b), p.item_size = ply_type_size(c);
        const std::string& element = elements.back().name;
        p.keep = element == "face" ? name == "vertex_indices" || name == "vertex_index"
                                   : element != "vertex";
        strip = strip || !p.keep;
      } else {
        p.item_size = ply_type_size(a);
      }
      elements.back().properties.push_back(p);
      if (!p.keep) continue;  // the line is left out of the copy
    }
    header.push_back(line);
    if (keyword == "end_header") break;
  }
  if (!strip) return {};

  const std::string copy = temporary_copy_name(path);
  std::ofstream out(copy, std::ios::binary);
  for (const std::string& line : header) out << line << "\n";
  auto truncated = [&]() {
    out.close();
    std::remove(copy.c_str());
    throw InputError(path, "", "the file ends early (truncated)");
  };
  if (format == "ascii") {
    std::string token;
    for (const Element& e : elements)
      for (uint64_t i = 0; i < e.count; ++i) {
        for (const Property& p : e.properties) {
          uint64_t items = 1;
          std::string kept;
          if (p.list) {
            if (!(in >> token)) truncated();
            items = std::stoull(token);
            kept = token;
          }
          for (uint64_t k = 0; k < items; ++k) {
            if (!(in >> token)) truncated();
            if (p.keep) kept += (kept.empty() ? "" : " ") + token;
          }
          if (p.keep) out << kept << " ";
        }
        out << "\n";
      }
  } else {
    const bool big_endian = format == "binary_big_endian";
    std::vector<unsigned char> buffer;
    for (const Element& e : elements)
      for (uint64_t i = 0; i < e.count; ++i)
        for (const Property& p : e.properties) {
          unsigned char count[8] = {};
          uint64_t bytes = p.item_size;
          if (p.list) {
            if (!in.read(reinterpret_cast<char*>(count), std::streamsize(p.count_size)))
              truncated();
            bytes = read_count(count, p.count_size, big_endian) * p.item_size;
          }
          buffer.resize(bytes);
          if (!in.read(reinterpret_cast<char*>(buffer.data()), std::streamsize(bytes))) truncated();
          if (!p.keep) continue;
          if (p.list)
            out.write(reinterpret_cast<const char*>(count), std::streamsize(p.count_size));
          out.write(reinterpret_cast<const char*>(buffer.data()), std::streamsize(bytes));
        }
  }
  out.close();
  if (!out) {
    std::remove(copy.c_str());
    throw Error(path + ": cannot write a temporary copy to read it");
  }
  return copy;
}

std::string off_without_comments(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string first;
  std::getline(in, first);
  if (first.find("BINARY") != std::string::npos) return {};
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (first.find('#') == std::string::npos && text.find('#') == std::string::npos) return {};
  const std::string copy = temporary_copy_name(path);
  std::ofstream out(copy, std::ios::binary);
  out << first.substr(0, first.find('#')) << "\n";
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    line = line.substr(0, line.find('#'));
    if (line.find_first_not_of(" \t\r") != std::string::npos) out << line << "\n";
  }
  out.close();
  if (!out) {
    std::remove(copy.c_str());
    throw Error(path + ": cannot write a temporary copy to read it");
  }
  return copy;
}

}  // namespace penumbra::geometry
