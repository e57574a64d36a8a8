#pragma once
// Small text helpers every stage and the command line share: lower-casing, file extensions (what
// loaders and writers are chosen by), and joining names into a list for a message.

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace penumbra {

/// `s` in lower case (ASCII).
inline std::string to_lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

/// The lower-case extension of a file name, without the dot ("Bunny.OBJ" -> "obj", "scene" -> "").
/// A number as printf's %g writes it ("0.5", "1e+18"): short, for messages.
inline std::string shortest_text(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

inline std::string file_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  return to_lower(ext.empty() ? ext : ext.substr(1));
}

/// An extension as given by a user or a plugin (".PLY", "ply"): lower case, no dot.
inline std::string normalize_extension(const std::string& extension) {
  std::string ext = to_lower(extension);
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  return ext;
}

/// "a, b, c": names for a message that lists choices.
template <class Names>
std::string join(const Names& names, const char* separator = ", ") {
  std::string s;
  for (const auto& name : names) {
    if (!s.empty()) s += separator;
    s += name;
  }
  return s;
}

}  // namespace penumbra
