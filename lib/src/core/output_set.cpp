#include "penumbra/output_set.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "penumbra/cancel.h"
#include "penumbra/error.h"

namespace penumbra {
namespace fs = std::filesystem;

namespace {

// How an output reaches its target.
enum class Delivery {
  rename,    // a temporary beside the target, renamed over it
  in_place,  // a temporary elsewhere, copied into the target (FIFOs, devices, hard links)
  to_stdout  // a temporary elsewhere, copied to file descriptor 1
};

struct Output {
  std::string path;    // as given, for messages
  std::string target;  // the file that receives the bytes (symbolic links resolved)
  Delivery delivery = Delivery::rename;
  std::optional<struct stat> existing;  // the target as it was, when it exists
  std::string temporary;                // set by write()
};

struct FileId {
  dev_t device;
  ino_t inode;
  bool operator==(const FileId& o) const { return device == o.device && inode == o.inode; }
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

// Where a temporary for `target` goes: beside it for a rename, else the temporary directory.
// The name keeps the target's extension (writers such as OpenMesh's choose the format from it),
// starts with a dot (out of listings) and fits in the file system's name limit.
std::string temporary_name(const Output& out) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(out.target);
  const fs::path dir =
      out.delivery == Delivery::rename ? target.parent_path() : fs::temp_directory_path();
  const std::string extension = target.extension().string();
  const std::string tag =
      ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + extension;
  std::string stem = target.stem().string();
  const long room = name_max(dir.string()) - 1 - long(tag.size());
  if (long(stem.size()) > room) stem.resize(size_t(std::max(0L, room)));
  return (dir / ("." + stem + tag)).string();
}

// Copies `from` into the open descriptor `fd`; throws naming `path`.
void copy_into(const std::string& from, int fd, const std::string& path) {
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) throw Error(from + ": cannot reopen the written output: " + error_text(errno));
  char buffer[1 << 16];
  for (;;) {
    ssize_t n = ::read(in, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(in);
      throw Error(from + ": cannot read the written output: " + error_text(err));
    }
    if (n == 0) break;
    for (ssize_t done = 0; done < n;) {
      const ssize_t w = ::write(fd, buffer + done, size_t(n - done));
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) {
        const int err = errno;
        ::close(in);
        throw Error(path + ": cannot write: " + error_text(err));
      }
      done += w;
    }
  }
  ::close(in);
}

// Opens a FIFO or device to write. A FIFO without a reader is waited for (as a shell's `>`
// would), but the wait is cancellable.
int open_for_writing(const std::string& path) {
  for (;;) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC | O_NONBLOCK);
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

}  // namespace

struct OutputSet::Impl {
  std::vector<FileId> inputs;
  std::vector<Output> outputs;

  Output* find(const std::string& path) {
    for (Output& o : outputs)
      if (o.path == path) return &o;
    return nullptr;
  }

  void check_new_file(Output& out) const {
    const fs::path target(out.target);
    const std::string dir = target.parent_path().string();
    const std::string shown = dir.empty() ? "." : dir;
    struct stat d {};
    if (::stat(shown.c_str(), &d) != 0)
      throw InputError(out.path, "", "directory '" + shown + "' does not exist");
    if (!S_ISDIR(d.st_mode)) throw InputError(out.path, "", "'" + shown + "' is not a directory");
    if (::access(shown.c_str(), W_OK | X_OK) != 0)
      throw InputError(out.path, "",
                       "directory '" + shown + "' is not writable: " + error_text(errno));
    const std::string name = target.filename().string();
    if (long(name.size()) > name_max(shown))
      throw InputError(out.path, "",
                       "file name is longer than the " + std::to_string(name_max(shown)) +
                           " bytes the file system allows");
  }

  // Classifies an existing target (links followed) and checks it can be written.
  void check_existing(Output& out, const struct stat& st) const {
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
    const std::optional<FileId> id =
        out.existing ? std::optional<FileId>(FileId{out.existing->st_dev, out.existing->st_ino})
                     : std::nullopt;
    if (id)
      for (const FileId& input : inputs)
        if (input == *id)
          throw InputError(out.path, "", "is an input of this run (it would be replaced)");
    for (const Output& o : outputs) {
      const bool same =
          (id && o.existing && FileId{o.existing->st_dev, o.existing->st_ino} == *id) ||
          (!id && !o.existing &&
           fs::path(o.target).lexically_normal() == fs::path(out.target).lexically_normal());
      if (same) throw InputError(out.path, "", "is also given as output " + o.path);
    }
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
  const FileId id{st.st_dev, st.st_ino};
  for (const Output& o : impl_->outputs)  // an output added before its input was known
    if (o.existing && FileId{o.existing->st_dev, o.existing->st_ino} == id)
      throw InputError(o.path, "", "is an input of this run (it would be replaced)");
  impl_->inputs.push_back(id);
}

void OutputSet::add(const std::string& path, StdoutPolicy policy) {
  if (path.empty()) throw InputError("an output path is empty");
  Output out;
  out.path = out.target = path;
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
  }
  impl_->check_identity(out);
  impl_->outputs.push_back(std::move(out));
}

void OutputSet::write(const std::string& path,
                      const std::function<void(const std::string& file)>& write) {
  Output* out = impl_->find(path);
  if (!out) throw Error(path + ": written but not added to the output set");
  if (!out->temporary.empty()) std::remove(out->temporary.c_str());
  out->temporary = temporary_name(*out);
  try {
    write(out->temporary);
    struct stat st {};
    if (::stat(out->temporary.c_str(), &st) != 0)
      throw Error(path + ": the writer produced no file");
  } catch (...) {
    std::remove(out->temporary.c_str());
    out->temporary.clear();
    throw;
  }
  if (out->delivery == Delivery::rename && out->existing) {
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
    if (o.temporary.empty()) throw Error(o.path + ": added to the output set but not written");
  // Direct targets first: they are the ones that can still fail (a full device, a closed pipe).
  for (Output& o : impl_->outputs) {
    if (o.delivery == Delivery::rename) continue;
    if (o.delivery == Delivery::to_stdout) {
      std::fflush(stdout);
      copy_into(o.temporary, 1, "standard output");
    } else {
      const int fd = open_for_writing(o.path);
      try {
        copy_into(o.temporary, fd, o.path);
      } catch (...) {
        ::close(fd);
        throw;
      }
      if (::close(fd) != 0) throw Error(o.path + ": cannot write: " + error_text(errno));
    }
    std::remove(o.temporary.c_str());
    o.temporary.clear();
  }
  for (Output& o : impl_->outputs) {
    if (o.delivery != Delivery::rename) continue;
    if (std::rename(o.temporary.c_str(), o.target.c_str()) != 0)
      throw Error(o.path + ": cannot rename the temporary file into place: " + error_text(errno));
    o.temporary.clear();
  }
}

bool OutputSet::writes_stdout() const {
  for (const Output& o : impl_->outputs)
    if (o.delivery == Delivery::to_stdout) return true;
  return false;
}

}  // namespace penumbra
