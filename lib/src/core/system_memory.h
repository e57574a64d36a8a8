#pragma once
// How much memory the machine can give, so that oversized work fails with a message before it
// allocates instead of being killed by the kernel.

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

namespace penumbra {

/// MemAvailable from /proc/meminfo in bytes, or 0 when it cannot be read.
inline uint64_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  return 0;
}

/// "1.5 GiB".
inline std::string gibibytes(double bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return s;
}

}  // namespace penumbra
