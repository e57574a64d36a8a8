#pragma once
// Opening inputs safely, and what the process may allocate. Every reader checks its file here
// first: a FIFO or a device would block or never end (`/dev/zero` as a scene), so only regular
// files are read; and work that needs more memory than the process may use fails with a message
// before it allocates, instead of a bare std::bad_alloc or the kernel's OOM killer.

#include <cstdint>
#include <string>

namespace penumbra {

/// Checks that `path` is a regular file this process can read, without blocking (a FIFO with no
/// writer is refused, not waited for). Returns its size in bytes. Throws InputError naming the
/// path: "no such file", "not a regular file (a FIFO)", "permission denied", "symbolic link
/// loop", ...
uint64_t require_regular_input(const std::string& path);

/// Reads a whole regular file of at most `max_bytes`. Throws InputError naming the path when it
/// is not a readable regular file or is larger (`what` names the kind: "a scene file").
std::string read_input_file(const std::string& path, uint64_t max_bytes, const std::string& what);

/// How much more memory this process may allocate, and what sets the bound.
struct MemoryBudget {
  uint64_t bytes = 0;  ///< 0 when nothing could be read (no check is then made)
  std::string limit;   ///< "MemAvailable", "RLIMIT_AS", "RLIMIT_DATA" or "the cgroup's memory.max"
};

/// The smallest of the machine's MemAvailable, the room left under RLIMIT_AS and RLIMIT_DATA,
/// and the room left under the process's cgroup memory limit (v2 memory.max or v1
/// memory.limit_in_bytes).
MemoryBudget memory_budget();

/// Throws InputError(file, "", ...) when `need_bytes` is more than `fraction` of the budget:
/// "<what> needs about 2.0 GiB, more than 80% of the 1.5 GiB this process may use (RLIMIT_AS)".
void require_memory(double need_bytes, double fraction, const std::string& file,
                    const std::string& what);

/// "1.5 GiB".
std::string gibibytes(double bytes);

}  // namespace penumbra
