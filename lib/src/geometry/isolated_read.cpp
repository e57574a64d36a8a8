// The mesh-reading helper process and its client (isolated_read.h).

#include "isolated_read.h"

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh kernel include
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "openmesh_errors.h"
#include "penumbra/cancel.h"
#include "penumbra/error.h"

extern char** environ;

namespace penumbra::geometry {
namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

// Runs in the helper process, which has one thread: the capture of omerr() is its own.
RawMesh read_with_openmesh(const std::string& path, bool binary) {
  using Options = OpenMesh::IO::Options;
  Options options = Options::VertexNormal;
  options += Options::VertexTexCoord;
  options += Options::VertexColor;
  if (binary) options += Options::Binary;
  RawMesh raw;
  PolyMesh poly;
  // Asked on the mesh, and in the options (docs/DESIGN.md §5).
  poly.request_vertex_normals();
  poly.request_face_normals();
  poly.request_vertex_texcoords2D();
  poly.request_vertex_colors();
  {
    OmerrCapture capture;
    try {
      raw.ok = OpenMesh::IO::read_mesh(poly, path, options);
    } catch (const std::bad_alloc&) {
      raw.bad_alloc = true;
    } catch (const std::exception& e) {
      raw.error = e.what();
    }
    raw.messages = capture.text();
  }
  if (!raw.ok) return raw;
  raw.has_normals = options.check(Options::VertexNormal);
  const bool texcoords = options.check(Options::VertexTexCoord);
  const bool colors = options.check(Options::VertexColor);
  for (auto v : poly.vertices()) {
    const auto& p = poly.point(v);
    raw.positions.insert(raw.positions.end(), {p[0], p[1], p[2]});
    if (raw.has_normals) {
      const auto& n = poly.normal(v);
      raw.normals.insert(raw.normals.end(), {n[0], n[1], n[2]});
    }
    if (texcoords) {
      const auto& t = poly.texcoord2D(v);
      raw.texcoords.insert(raw.texcoords.end(), {t[0], t[1]});
    }
    if (colors) {
      const auto& c = poly.color(v);  // 8 bits a channel in OpenMesh's default traits
      raw.colors.insert(raw.colors.end(), {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f});
    }
  }
  for (auto f : poly.faces()) {
    uint32_t size = 0;
    for (auto v : poly.fv_range(f)) raw.indices.push_back(uint32_t(v.idx())), ++size;
    raw.face_sizes.push_back(size);
  }
  return raw;
}

// The pipe format: flags, then strings and arrays as a 64-bit count and their bytes.
class PipeWriter {
 public:
  explicit PipeWriter(int fd) : fd_(fd) {}
  void bytes(const void* data, size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w <= 0) ::_exit(3);
      p += w, n -= size_t(w);
    }
  }
  template <typename T>
  void array(const std::vector<T>& v) {
    const uint64_t n = v.size();
    bytes(&n, 8);
    bytes(v.data(), n * sizeof(T));
  }
  void text(const std::string& s) { array(std::vector<char>(s.begin(), s.end())); }

 private:
  int fd_;
};

class PipeReader {
 public:
  explicit PipeReader(const std::string& data) : data_(data) {}
  bool bytes(void* out, size_t n) {
    if (n == 0) return true;
    if (data_.size() - at_ < n) return false;
    std::memcpy(out, data_.data() + at_, n);
    at_ += n;
    return true;
  }
  template <typename T>
  bool array(std::vector<T>& v) {
    uint64_t n = 0;
    if (!bytes(&n, 8) || n > (data_.size() - at_) / sizeof(T)) return false;
    v.resize(n);
    return bytes(v.data(), n * sizeof(T));
  }
  bool text(std::string& s) {
    std::vector<char> c;
    if (!array(c)) return false;
    s.assign(c.begin(), c.end());
    return true;
  }

 private:
  const std::string& data_;
  size_t at_ = 0;
};

// Where the helper program is: $PENUMBRA_MESH_READER, else beside the library or program
// (../libexec/penumbra/ of its directory, or the directory itself), else the build tree's.
std::string helper_path() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("PENUMBRA_MESH_READER"); env && *env) return env;
  std::vector<fs::path> candidates;
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&read_isolated), &info) && info.dli_fname) {
    const fs::path dir = fs::path(info.dli_fname).parent_path();
    candidates.push_back(dir / "../libexec/penumbra/penumbra-read-mesh");
    candidates.push_back(dir / "penumbra-read-mesh");
  }
  candidates.push_back(PENUMBRA_MESH_READER_INSTALLED);
  candidates.push_back(PENUMBRA_MESH_READER_BUILT);
  std::error_code ec;
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c, ec) && ::access(c.c_str(), X_OK) == 0) return c.string();
  throw Error(
      "cannot find the mesh reader program penumbra-read-mesh (looked beside the "
      "library, in " PENUMBRA_MESH_READER_INSTALLED
      " and the build tree; set "
      "PENUMBRA_MESH_READER to its path)");
}

// Starts the helper on `path` with its stdout on `out_fd` and its stderr on /dev/null
// (OpenMesh's failed asserts print there; the caller's message says what happened).
pid_t spawn_helper(const std::string& path, bool binary, int out_fd, int unused_fd) {
  const std::string program = helper_path();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_fd, 1);
  posix_spawn_file_actions_addclose(&actions, unused_fd);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  // The caller's handlers and masks (a sanitizer's, a fuzzer's) must not reach the helper.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setsigdefault(&attributes, &all);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::string mode = binary ? "binary" : "ascii";
  std::string file = path;
  char* argv[] = {const_cast<char*>(program.c_str()), file.data(), mode.data(), nullptr};
  pid_t child = -1;
  const int rc = ::posix_spawn(&child, program.c_str(), &actions, &attributes, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (rc != 0)
    throw Error(path + ": cannot start the mesh reader " + program + ": " + std::strerror(rc));
  return child;
}

// Reads the helper's output until it closes the pipe, `timeout` seconds pass or a cancel is
// requested (checked every 100 ms).
bool read_until_closed(int fd, double timeout, std::string& data) {
  char buffer[1 << 16];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  for (;;) {
    const double left =
        std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0 || cancel_requested()) return false;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, int(std::min(left, 0.1) * 1000) + 1);
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return true;
    data.append(buffer, size_t(n));
  }
}

}  // namespace

RawMesh read_isolated(const std::string& path, bool binary) {
  std::error_code ec;
  const double megabytes = double(std::filesystem::file_size(path, ec)) / 1e6;
  double timeout = 60 + 2 * megabytes;
  if (const char* env = std::getenv("PENUMBRA_READ_TIMEOUT_SECONDS"); env && *env)
    timeout = std::max(0.1, std::atof(env));

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(path + ": cannot create a pipe to read the mesh");
  pid_t child = -1;
  try {
    child = spawn_helper(path, binary, fds[1], fds[0]);
  } catch (...) {
    ::close(fds[0]), ::close(fds[1]);
    throw;
  }
  ::close(fds[1]);
  std::string data;
  const bool finished = read_until_closed(fds[0], timeout, data);
  ::close(fds[0]);
  if (!finished) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (!finished && cancel_requested()) throw CancelledError();
  RawMesh raw;
  if (!finished) {
    raw.died = true;
    raw.error = "did not finish within " + std::to_string(int(timeout)) + " s";
    return raw;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    raw.died = true;
    raw.error = WIFSIGNALED(status) ? "crashed (" + std::string(strsignal(WTERMSIG(status))) + ")"
                                    : "failed";
    return raw;
  }
  PipeReader in(data);
  uint8_t flags[3];
  if (!in.bytes(flags, 3) || !in.text(raw.messages) || !in.text(raw.error) ||
      !in.array(raw.positions) || !in.array(raw.normals) || !in.array(raw.face_sizes) ||
      !in.array(raw.indices) || !in.array(raw.texcoords) || !in.array(raw.colors)) {
    raw.died = true;
    raw.error = "returned an incomplete mesh";
    return raw;
  }
  raw.ok = flags[0], raw.bad_alloc = flags[1], raw.has_normals = flags[2];
  return raw;
}

int mesh_reader_main(int argc, char** argv) {
  if (argc != 3) return 2;
  const RawMesh raw = read_with_openmesh(argv[1], std::string(argv[2]) == "binary");
  PipeWriter out(1);
  const uint8_t flags[3] = {raw.ok, raw.bad_alloc, raw.has_normals};
  out.bytes(flags, 3);
  out.text(raw.messages);
  out.text(raw.error);
  out.array(raw.positions);
  out.array(raw.normals);
  out.array(raw.face_sizes);
  out.array(raw.indices);
  out.array(raw.texcoords);
  out.array(raw.colors);
  ::_exit(0);  // no destructors: OpenMesh's globals need no tidying in a process about to end
}

}  // namespace penumbra::geometry
