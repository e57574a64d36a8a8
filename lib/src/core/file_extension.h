#pragma once
// The lower-case extension of a file name, without the dot: what loaders and writers are
// chosen by ("Bunny.OBJ" -> "obj", "scene" -> "").

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace penumbra {

inline std::string to_lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

inline std::string file_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  return to_lower(ext.empty() ? ext : ext.substr(1));
}

}  // namespace penumbra
