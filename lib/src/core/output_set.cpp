#include "penumbra/output_set.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>
#include <vector>

#include "penumbra/cancel.h"
#include "penumbra/error.h"
#include "penumbra/file_write.h"

namespace penumbra {
namespace fs = std::filesystem;

namespace {

// How an output reaches its target.
enum class Delivery {
  rename,    // a temporary beside the target, renamed over it
  in_place,  // kept in memory, written into the target (FIFOs, devices, hard links)
  to_stdout  // kept in memory, written to file descriptor 1
};

// Which file a path names: an existing file by device and inode (name empty), a new one by its
// directory's device and inode and its name.
struct PathIdentity {
  dev_t device = 0;
  ino_t inode = 0;
  std::string name;
  bool operator<(const PathIdentity& o) const {
    return std::tie(device, inode, name) < std::tie(o.device, o.inode, o.name);
  }
};

struct Output {
  std::string path;    // as given, for messages
  std::string target;  // the file that receives the bytes (symbolic links resolved)
  std::string owner;   // whose output it is (a batch's input), or empty
  Delivery delivery = Delivery::rename;
  std::optional<struct stat> existing;  // the target as it was, when it exists
  std::optional<PathIdentity> identity;
  std::string temporary;  // rename: set by write()
  std::string bytes;      // in_place, to_stdout: set by write()
  bool written = false;
};

std::string error_text(int err) {
  return std::strerror(err);
}

long name_max(const std::string& dir) {
  const long n = ::pathconf(dir.empty() ? "." : dir.c_str(), _PC_NAME_MAX);
  return n > 0 ? n : NAME_MAX;
}

// The file a chain of symbolic links ends at, for a link whose end does not exist yet (stat
// follows links itself when the end exists). Throws for a loop.
std::string follow_dangling_links(const std::string& path) {
  fs::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p.string();
    const fs::path next = fs::read_symlink(p, ec);
    if (ec) throw InputError(path, "", "cannot read the symbolic link: " + ec.message());
    p = next.is_absolute() ? next : p.parent_path() / next;
  }
  throw InputError(path, "", "symbolic link loop (too many levels of links)");
}

// The identity of `path` (see PathIdentity), or none when neither it nor its directory exists.
std::optional<PathIdentity> identity_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) return PathIdentity{st.st_dev, st.st_ino, {}};
  if (errno != ENOENT) return std::nullopt;
  const fs::path target(follow_dangling_links(path));
  const std::string dir = target.parent_path().empty() ? "." : target.parent_path().string();
  if (::stat(dir.c_str(), &st) != 0) return std::nullopt;
  return PathIdentity{st.st_dev, st.st_ino, target.filename().string()};
}

// This host, as 8 hex digits (a temporary's name must say whose it is on shared storage).
const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    ::gethostname(name, sizeof name - 1);
    uint32_t h = 2166136261u;  // FNV-1a
    for (const char* c = name; *c; ++c) h = (h ^ uint8_t(*c)) * 16777619u;
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08x", h);
    return std::string(hex);
  }();
  return tag;
}

constexpr const char kTemporaryMark[] = ".penumbra-tmp-";

// A temporary for `target` beside it: ".STEM.penumbra-tmp-HOST-PID-N.EXT". It keeps the target's
// extension (writers that choose the format by it), starts with a dot (out of listings) and fits
// the file system's name limit. `counter` is the widest one when only the length matters.
std::string temporary_for(const fs::path& target, uint64_t counter) {
  const fs::path dir = target.parent_path();
  const std::string extension = target.extension().string();
  const std::string tag = kTemporaryMark + host_tag() + "-" + std::to_string(::getpid()) + "-" +
                          std::to_string(counter) + extension;
  std::string stem = target.stem().string();
  const long room = name_max(dir.string()) - 1 - long(tag.size());
  if (long(stem.size()) > room) stem.resize(size_t(std::max(0L, room)));
  return (dir / ("." + stem + tag)).string();
}

std::string next_temporary(const std::string& target) {
  static std::atomic<uint64_t> counter{0};
  return temporary_for(fs::path(target), counter++);
}

// Removes, once per directory and process, the temporaries that runs on this host left in `dir`
// when they were killed (their process no longer exists).
void remove_stale_temporaries(const std::string& dir) {
  static std::mutex mutex;
  static std::set<std::string> swept;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!swept.insert(dir).second) return;
  }
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  const std::string mine = kTemporaryMark + host_tag() + "-";
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    const size_t at = name.find(mine);
    if (name[0] != '.' || at == std::string::npos) continue;
    const char* pid_text = name.c_str() + at + mine.size();
    char* end = nullptr;
    const long pid = std::strtol(pid_text, &end, 10);
    if (end == pid_text || *end != '-' || pid <= 0 || pid == long(::getpid())) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // still running (or not ours)
    struct stat st {};
    if (::fstatat(::dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode))
      ::unlinkat(::dirfd(d), e->d_name, 0);
  }
  ::closedir(d);
}

// Opens a FIFO or device to write. A FIFO without a reader is waited for (as a shell's `>`
// would), but the wait is cancellable.
int open_for_writing(const std::string& path, int flags) {
  for (;;) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK | flags);
    if (fd >= 0) {
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
      return fd;
    }
    if (errno != ENXIO && errno != EINTR)
      throw Error(path + ": cannot open for writing: " + error_text(errno));
    if (cancel_requested()) throw CancelledError();
    ::usleep(50000);
  }
}

// An in-place target opened for writing: a regular file (with other hard links) with the room
// for its new contents reserved before anything is written; a FIFO or device as a stream.
struct OpenTarget {
  int fd = -1;
  bool regular = false;
  ~OpenTarget() {
    if (fd >= 0) ::close(fd);
  }
};

void open_in_place(const Output& o, OpenTarget& t) {
  t.regular = o.existing && S_ISREG(o.existing->st_mode);
  t.fd = open_for_writing(o.path, t.regular ? 0 : O_TRUNC);
  if (t.regular) reserve_room(t.fd, o.bytes.size(), o.path);
}

// Overwrites from the start and cuts the file to the new length.
void write_in_place(const Output& o, OpenTarget& t) {
  if (t.regular && ::lseek(t.fd, 0, SEEK_SET) != 0)
    throw Error(o.path + ": cannot seek: " + error_text(errno));
  write_all(t.fd, o.bytes, o.path);
  if (t.regular && ::ftruncate(t.fd, off_t(o.bytes.size())) != 0)
    throw Error(o.path + ": cannot write: " + error_text(errno));
  const int fd = t.fd;
  t.fd = -1;
  if (::close(fd) != 0) throw Error(o.path + ": cannot write: " + error_text(errno));
}

}  // namespace

struct OutputSet::Impl {
  std::set<PathIdentity> inputs;
  std::vector<Output> outputs;
  std::map<std::string, size_t> by_path;
  std::map<PathIdentity, size_t> by_identity;
  std::map<std::string, std::string> directory_defects;  // a directory's check: "" when fine

  Output* find(const std::string& path) {
    const auto it = by_path.find(path);
    return it == by_path.end() ? nullptr : &outputs[it->second];
  }

  // The directory a new file goes in exists and may be written; its name fits, and so does
  // its temporary's path.
  void check_new_file(Output& out) {
    const fs::path target(out.target);
    const std::string dir = target.parent_path().string();
    const std::string shown = dir.empty() ? "." : dir;
    auto [cached, is_new] = directory_defects.try_emplace(shown);
    if (is_new) {
      struct stat d {};
      if (::stat(shown.c_str(), &d) != 0)
        cached->second = "directory '" + shown + "' does not exist";
      else if (!S_ISDIR(d.st_mode))
        cached->second = "'" + shown + "' is not a directory";
      else if (::access(shown.c_str(), W_OK | X_OK) != 0)
        cached->second = "directory '" + shown + "' is not writable: " + error_text(errno);
      else
        remove_stale_temporaries(shown);
    }
    if (!cached->second.empty()) throw InputError(out.path, "", cached->second);
    const std::string name = target.filename().string();
    if (const long limit = name_max(shown); long(name.size()) > limit)
      throw InputError(out.path, "",
                       "file name is longer than the " + std::to_string(limit) +
                           " bytes the file system allows");
    const size_t longest = temporary_for(target, UINT64_MAX).size();
    if (longest >= PATH_MAX)
      throw InputError(out.path, "",
                       "the path is too long: its temporary file's path would have " +
                           std::to_string(longest) + " bytes, more than the " +
                           std::to_string(PATH_MAX - 1) + " a path may have");
  }

  // Classifies an existing target (links followed) and checks it can be written.
  void check_existing(Output& out, const struct stat& st) {
    if (S_ISDIR(st.st_mode)) throw InputError(out.path, "", "is a directory");
    if (S_ISBLK(st.st_mode)) throw InputError(out.path, "", "is a block device");
    if (S_ISSOCK(st.st_mode)) throw InputError(out.path, "", "is a socket");
    out.existing = st;
    if (::access(out.path.c_str(), W_OK) != 0)
      throw InputError(out.path, "", "exists and is not writable: " + error_text(errno));
    // Nothing is ever renamed into /dev or /proc (/dev/stdout and /proc/self/fd/1 may lead to
    // a regular file the shell opened: replacing it would lose the output).
    const bool system_path = out.path.rfind("/dev/", 0) == 0 || out.path.rfind("/proc/", 0) == 0;
    if (!S_ISREG(st.st_mode) || system_path || st.st_nlink > 1) {
      out.delivery = Delivery::in_place;
      return;
    }
    std::error_code ec;
    out.target = fs::canonical(out.path, ec).string();
    if (ec) throw InputError(out.path, "", ec.message());
    check_new_file(out);  // the rename needs a writable directory
  }

  void check_identity(const Output& out) const {
    if (out.delivery == Delivery::to_stdout) {
      for (const Output& o : outputs)
        if (o.delivery == Delivery::to_stdout)
          throw InputError(out.path, "", "standard output is given as two outputs");
      return;
    }
    if (!out.identity) return;
    if (inputs.count(*out.identity))
      throw InputError(out.path, "", "is an input of this run (it would be replaced)");
    const auto it = by_identity.find(*out.identity);
    if (it == by_identity.end()) return;
    const Output& other = outputs[it->second];
    if (!out.owner.empty() && !other.owner.empty() && out.owner != other.owner)
      throw InputError(out.path, "",
                       "is the output of both " + other.owner + " and " + out.owner +
                           " (the second would replace the first)");
    throw InputError(out.path, "", "is also given as output " + other.path);
  }
};

OutputSet::OutputSet() : impl_(std::make_unique<Impl>()) {}

OutputSet::~OutputSet() {
  for (const Output& o : impl_->outputs)
    if (!o.temporary.empty()) std::remove(o.temporary.c_str());
}

void OutputSet::add_input(const std::string& path) {
  struct stat st {};
  if (path.empty() || path == "-" || ::stat(path.c_str(), &st) != 0) return;
  const PathIdentity id{st.st_dev, st.st_ino, {}};
  if (const auto it = impl_->by_identity.find(id); it != impl_->by_identity.end())
    throw InputError(impl_->outputs[it->second].path, "",
                     "is an input of this run (it would be replaced)");
  impl_->inputs.insert(id);
}

void OutputSet::add(const std::string& path, StdoutPolicy policy, const std::string& owner) {
  if (path.empty()) throw InputError("an output path is empty");
  Output out;
  out.path = out.target = path;
  out.owner = owner;
  if (path == "-") {
    if (policy != allow_stdout)
      throw InputError(path, "", "standard output cannot take this output (give a file name)");
    out.delivery = Delivery::to_stdout;
  } else {
    const std::string name = fs::path(path).filename().string();
    if (name.empty() || name == "." || name == "..") throw InputError(path, "", "not a file name");
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
      impl_->check_existing(out, st);
    } else if (errno == ENOENT) {
      out.target = follow_dangling_links(path);  // a new file, or the end of a dangling link
      impl_->check_new_file(out);
    } else if (errno == ENAMETOOLONG) {
      throw InputError(path, "", "the name is longer than the file system allows");
    } else if (errno == ELOOP) {
      throw InputError(path, "", "symbolic link loop (too many levels of links)");
    } else {
      throw InputError(path, "", error_text(errno));
    }
    out.identity = identity_of(path);
  }
  impl_->check_identity(out);
  if (impl_->by_path.count(path)) throw InputError(path, "", "is given as output twice");
  impl_->by_path[path] = impl_->outputs.size();
  if (out.identity) impl_->by_identity[*out.identity] = impl_->outputs.size();
  impl_->outputs.push_back(std::move(out));
}

void OutputSet::write(const std::string& path, std::string bytes) {
  Output* out = impl_->find(path);
  if (!out) throw Error(path + ": written but not added to the output set");
  if (out->delivery != Delivery::rename) {
    out->bytes = std::move(bytes);
    out->written = true;
    return;
  }
  if (!out->temporary.empty()) std::remove(out->temporary.c_str());
  out->temporary = next_temporary(out->target);
  try {
    write_new_file(out->temporary, bytes, path);
  } catch (...) {
    out->temporary.clear();
    throw;
  }
  out->written = true;
  if (out->existing) {
    // The replacement keeps the file's permissions, and its owner where the process may set it
    // (root, or a group the user is in); failing to change the owner is not an error.
    ::chmod(out->temporary.c_str(), out->existing->st_mode & 07777);
    if (::chown(out->temporary.c_str(), out->existing->st_uid, out->existing->st_gid) != 0) {
      [[maybe_unused]] int ignored = ::chown(out->temporary.c_str(), -1, out->existing->st_gid);
    }
  }
}

void OutputSet::commit() {
  if (cancel_requested()) throw CancelledError();
  for (const Output& o : impl_->outputs)
    if (!o.written) throw Error(o.path + ": added to the output set but not written");
  // What was checked when the outputs were added may have changed during the run (a directory
  // made at an output's path): looked at again before anything is touched.
  for (const Output& o : impl_->outputs) {
    if (o.delivery != Delivery::rename) continue;
    struct stat st {};
    if (::stat(o.target.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
      throw Error(o.path + ": is no longer a regular file (" +
                  (S_ISDIR(st.st_mode) ? "a directory" : "another kind of file") +
                  " appeared during the run); no output written");
  }
  // Direct targets first: they are the ones that can still fail (a full device, a closed pipe).
  // Every in-place file is opened and its room reserved before any is written.
  uint64_t direct_bytes = 0;
  for (const Output& o : impl_->outputs)
    if (o.delivery == Delivery::in_place) direct_bytes += o.bytes.size();
  require_room(direct_bytes, "the outputs written in place");
  std::vector<OpenTarget> open(impl_->outputs.size());
  for (size_t i = 0; i < impl_->outputs.size(); ++i)
    if (impl_->outputs[i].delivery == Delivery::in_place) open_in_place(impl_->outputs[i], open[i]);
  for (size_t i = 0; i < impl_->outputs.size(); ++i) {
    Output& o = impl_->outputs[i];
    if (o.delivery == Delivery::to_stdout) {
      std::fflush(stdout);
      write_all(1, o.bytes, "standard output");
    } else if (o.delivery == Delivery::in_place) {
      write_in_place(o, open[i]);
    }
    o.bytes.clear();
  }
  // The renames, each replaced file kept under a second name until all are in place, so that a
  // rename that fails can put back the ones before it.
  struct Done {
    Output* output;
    std::string backup;  // the file it replaced, or empty (none, or no hard link possible)
    bool replaced;
  };
  std::vector<Done> done;
  for (Output& o : impl_->outputs) {
    if (o.delivery != Delivery::rename) continue;
    Done d{&o, {}, false};
    struct stat st {};
    d.replaced = ::lstat(o.target.c_str(), &st) == 0;
    if (d.replaced) {
      d.backup = next_temporary(o.target);
      if (::link(o.target.c_str(), d.backup.c_str()) != 0) d.backup.clear();
    }
    if (std::rename(o.temporary.c_str(), o.target.c_str()) != 0) {
      const int err = errno;
      if (!d.backup.empty()) ::unlink(d.backup.c_str());
      for (auto it = done.rbegin(); it != done.rend(); ++it) {
        if (!it->backup.empty())
          std::rename(it->backup.c_str(), it->output->target.c_str());
        else if (!it->replaced)
          ::unlink(it->output->target.c_str());
      }
      throw Error(o.path + ": cannot rename the temporary file into place: " + error_text(err) +
                  (done.empty() ? "" : "; the outputs put in place before it were put back"));
    }
    o.temporary.clear();
    done.push_back(std::move(d));
  }
  for (const Done& d : done)
    if (!d.backup.empty()) ::unlink(d.backup.c_str());
}

bool OutputSet::writes_stdout() const {
  for (const Output& o : impl_->outputs)
    if (o.delivery == Delivery::to_stdout) return true;
  return false;
}

std::string OutputSet::temporary_path(const std::string& path) const {
  const auto it = impl_->by_path.find(path);
  return it == impl_->by_path.end() ? std::string() : impl_->outputs[it->second].temporary;
}

}  // namespace penumbra
