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

/// The name of `names` closest to a mistyped `given` ("widht" -> "width"), for a "did you
/// mean" line: at most two edits away (one for names of up to four letters; a swap of
/// neighbours is one edit), else empty.
template <class Names>
std::string nearest_name(const std::string& given, const Names& names) {
  const auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
    for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
    for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
    for (size_t i = 1; i <= a.size(); ++i)
      for (size_t j = 1; j <= b.size(); ++j) {
        d[i][j] = std::min(
            {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1] ? 1 : 0)});
        if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return d[a.size()][b.size()];
  };
  std::string best;
  size_t best_distance = given.size() <= 4 ? 2 : 3;
  for (const auto& candidate : names) {
    const std::string& name = candidate;  // a const char* becomes a string here
    const size_t d = distance(given, name);
    if (!name.empty() && d < best_distance) best = name, best_distance = d;
  }
  return best;
}

}  // namespace penumbra
