#include "penumbra/file_write.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "penumbra/error.h"

namespace penumbra {
namespace {

// The bytes left before writes fail; UINT64_MAX: no limit. Taken from the environment once.
std::atomic<uint64_t> g_bytes_left{UINT64_MAX};
std::once_flag g_environment_read;

void read_environment() {
  std::call_once(g_environment_read, [] {
    const char* text = std::getenv("PENUMBRA_TEST_WRITE_LIMIT");
    if (!text || !*text) return;
    char* end = nullptr;
    const unsigned long long n = std::strtoull(text, &end, 10);
    if (end && *end == 0) g_bytes_left.store(n);
  });
}

// How many of `n` bytes may be written now; 0 means the "disk" is full.
size_t allowed(size_t n) {
  uint64_t left = g_bytes_left.load();
  for (;;) {
    if (left == UINT64_MAX) return n;
    const uint64_t take = std::min<uint64_t>(left, n);
    if (g_bytes_left.compare_exchange_weak(left, left - take)) return size_t(take);
  }
}

}  // namespace

void write_all(int fd, std::string_view bytes, const std::string& shown) {
  read_environment();
  const char* at = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    const size_t n = allowed(left);
    if (n == 0) throw Error(shown + ": cannot write: " + std::strerror(ENOSPC));
    const ssize_t w = ::write(fd, at, n);
    const int err = errno;
    // What was allowed but not written (a short write, an interrupted one) is given back.
    if (g_bytes_left.load() != UINT64_MAX) g_bytes_left += n - size_t(std::max<ssize_t>(w, 0));
    if (w < 0 && err == EINTR) continue;
    if (w < 0) throw Error(shown + ": cannot write: " + std::strerror(err));
    at += w;
    left -= size_t(w);
  }
}

void write_new_file(const std::string& file, std::string_view bytes, const std::string& shown) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw Error(shown + ": cannot create '" + file + "': " + std::strerror(errno));
  try {
    write_all(fd, bytes, shown);
  } catch (...) {
    ::close(fd);
    ::unlink(file.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(file.c_str());
    throw Error(shown + ": cannot write: " + std::strerror(err));
  }
}

void require_room(uint64_t size, const std::string& shown) {
  read_environment();
  const uint64_t left = g_bytes_left.load();
  if (left != UINT64_MAX && left < size)
    throw Error(shown + ": cannot write: " + std::strerror(ENOSPC));
}

void reserve_room(int fd, uint64_t size, const std::string& shown) {
  require_room(size, shown);
  if (::fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, off_t(size)) != 0 && errno != EOPNOTSUPP &&
      errno != ENOSYS)
    throw Error(shown + ": cannot write: " + std::strerror(errno));
}

void set_write_limit_for_testing(std::optional<uint64_t> bytes) {
  read_environment();
  g_bytes_left.store(bytes ? *bytes : UINT64_MAX);
}

}  // namespace penumbra
