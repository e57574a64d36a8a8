#pragma once
// What the benchmark programs share: a file's text, a bench scene's text (with the small dragon
// for a quick run), the key a cached render is named by, and their option lists' parsing.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "penumbra/error.h"

namespace penumbra::bench {

/// The whole file; throws InputError when it cannot be read.
inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A bench scene file's text; with `quick`, the small dragon in data/ stands in for the one
/// bench/fetch-assets fetches.
inline std::string scene_text(const std::string& path, bool quick) {
  std::string text = read_text(path);
  if (quick) {
    const std::string big = "../../../bench/assets/dragon_vrip.ply",
                      small = "../../meshes/dragon_vrip_res4.ply";
    for (size_t at; (at = text.find(big)) != std::string::npos;)
      text.replace(at, big.size(), small);
  }
  return text;
}

/// The non-empty pieces of `s` between `sep`s ("a,b" -> {"a", "b"}).
inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at <= s.size()) {
    const size_t end = std::min(s.find(sep, at), s.size());
    if (end > at) out.push_back(s.substr(at, end - at));
    at = end + 1;
  }
  return out;
}

/// 16 hex digits of FNV-1a over `key`: the name of a cached render made from it.
inline std::string cache_key(const std::string& key) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : key) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)h);
  return hex;
}

}  // namespace penumbra::bench
