#include "penumbra/input_file.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "penumbra/error.h"

namespace penumbra {
namespace {

const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "not a regular file (a FIFO)";
  if (S_ISCHR(mode)) return "not a regular file (a character device)";
  if (S_ISBLK(mode)) return "not a regular file (a block device)";
  if (S_ISSOCK(mode)) return "not a regular file (a socket)";
  return "not a regular file";
}

std::string open_error(int err) {
  if (err == ENOENT) return "no such file";
  if (err == ELOOP) return "symbolic link loop (too many levels of links)";
  return std::strerror(err);
}

// A number from a /proc or /sys file ("max" or no file: nullopt).
bool read_number(const std::string& path, uint64_t& value) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return false;
  try {
    value = std::stoull(word);
    return true;
  } catch (...) {
    return false;
  }
}

// The process's cgroup v2 path ("0::/user.slice/..."), or v1's memory controller path.
bool cgroup_room(uint64_t& room) {
  std::ifstream in("/proc/self/cgroup");
  for (std::string line; std::getline(in, line);) {
    const size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    uint64_t limit = 0, used = 0;
    if (controllers.empty()) {  // v2
      const std::string dir = "/sys/fs/cgroup" + path;
      if (read_number(dir + "/memory.max", limit) && read_number(dir + "/memory.current", used)) {
        room = limit > used ? limit - used : 0;
        return true;
      }
    } else if (controllers.find("memory") != std::string::npos) {  // v1
      const std::string dir = "/sys/fs/cgroup/memory" + path;
      if (read_number(dir + "/memory.limit_in_bytes", limit) && limit < (uint64_t(1) << 60) &&
          read_number(dir + "/memory.usage_in_bytes", used)) {
        room = limit > used ? limit - used : 0;
        return true;
      }
    }
  }
  return false;
}

}  // namespace

uint64_t require_regular_input(const std::string& path) {
  // O_NONBLOCK: opening a FIFO without a writer returns at once; only regular files are read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "", open_error(errno));
  struct stat st {};
  const int rc = ::fstat(fd, &st);
  ::close(fd);
  if (rc != 0) throw InputError(path, "", open_error(errno));
  if (!S_ISREG(st.st_mode)) throw InputError(path, "", file_kind(st.st_mode));
  return uint64_t(st.st_size);
}

std::string read_input_file(const std::string& path, uint64_t max_bytes, const std::string& what) {
  const uint64_t size = require_regular_input(path);
  if (size > max_bytes)
    throw InputError(path, "",
                     "is " + std::to_string(size) + " bytes, more than the " +
                         std::to_string(max_bytes) + " " + what + " may have");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read");
  std::string text(size, '\0');
  in.read(text.data(), std::streamsize(size));
  if (uint64_t(in.gcount()) != size) throw InputError(path, "", "cannot read (it changed?)");
  return text;
}

MemoryBudget memory_budget() {
  MemoryBudget budget;
  auto consider = [&](uint64_t bytes, const char* limit) {
    if (budget.bytes == 0 || bytes < budget.bytes) budget = {bytes, limit};
  };
  {
    std::ifstream in("/proc/meminfo");
    std::string key, unit;
    uint64_t kib = 0;
    while (in >> key >> kib >> unit)
      if (key == "MemAvailable:") {
        consider(kib * 1024, "MemAvailable");
        break;
      }
  }
  // The rlimits bound the address space and the data segment; what the process already has
  // counts against them (/proc/self/statm: total and data pages).
  uint64_t pages_total = 0, pages_data = 0;
  {
    std::ifstream statm("/proc/self/statm");
    uint64_t resident, shared, text, lib;
    statm >> pages_total >> resident >> shared >> text >> lib >> pages_data;
  }
  const uint64_t page = uint64_t(::sysconf(_SC_PAGESIZE));
  struct Limit {
    int resource;
    uint64_t used;
    const char* name;
  };
  for (const Limit& l : {Limit{RLIMIT_AS, pages_total * page, "RLIMIT_AS"},
                         Limit{RLIMIT_DATA, pages_data * page, "RLIMIT_DATA"}}) {
    rlimit r{};
    if (::getrlimit(__rlimit_resource(l.resource), &r) == 0 && r.rlim_cur != RLIM_INFINITY)
      consider(r.rlim_cur > l.used ? r.rlim_cur - l.used : 1, l.name);
  }
  if (uint64_t room = 0; cgroup_room(room)) consider(room ? room : 1, "the cgroup's memory.max");
  return budget;
}

void require_memory(double need_bytes, double fraction, const std::string& file,
                    const std::string& what) {
  const MemoryBudget budget = memory_budget();
  if (budget.bytes == 0 || need_bytes <= fraction * double(budget.bytes)) return;
  throw InputError(file, "",
                   what + " needs about " + gibibytes(need_bytes) + ", more than " +
                       std::to_string(int(fraction * 100 + 0.5)) + "% of the " +
                       gibibytes(double(budget.bytes)) + " this process may use (" + budget.limit +
                       ")");
}

std::string gibibytes(double bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return s;
}

}  // namespace penumbra
