#pragma once
// Fuzz targets read through the same paths `penumbra` does, and those take file names: the
// input goes to a scratch file with the right extension first (one per process, in $TMPDIR).

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace penumbra::fuzz {

/// Writes data to this process's scratch file ending in `extension` and returns its path.
inline std::string write_scratch_file(const uint8_t* data, size_t size, const char* extension) {
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir && *dir ? dir : "/tmp") + "/penumbra-fuzz-" +
                           std::to_string(::getpid()) + extension;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace penumbra::fuzz
