// The mesh-reading helper process and its client (isolated_read.h).

#include "isolated_read.h"

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh kernel include
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <type_traits>

#include "flat_importer.h"
#include "mesh_transfer.h"
#include "openmesh_errors.h"
#include "penumbra/cancel.h"
#include "penumbra/error.h"
#include "penumbra/stopwatch.h"
#include "penumbra/text.h"

extern char** environ;

namespace penumbra::geometry {
namespace {

// The helper's file descriptor for the mesh it read (a memory file of its caller's).
constexpr int kMeshFd = 3;

// What the helper found: OpenMesh's verdict and messages, and the arrays.
struct HelperResult {
  explicit HelperResult(std::pmr::memory_resource* memory) : mesh(memory) {}
  bool ok = false, bad_alloc = false, has_normals = false;
  std::string messages, error;
  FlatMesh mesh;
};

// The OM reader reads into a mesh kernel, which FlatImporter has not: OM files are read into
// OpenMesh's own mesh and copied out (it is their native form, topology included).
bool read_through_polymesh(const std::string& path, OpenMesh::IO::Options& options,
                           FlatMesh& flat) {
  using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
  using Options = OpenMesh::IO::Options;
  PolyMesh poly;
  // Asked on the mesh, and in the options (docs/DESIGN.md §5).
  poly.request_vertex_normals();
  poly.request_face_normals();
  poly.request_vertex_texcoords2D();
  poly.request_vertex_colors();
  if (!OpenMesh::IO::read_mesh(poly, path, options)) return false;
  const bool normals = options.check(Options::VertexNormal);
  const bool texcoords = options.check(Options::VertexTexCoord);
  const bool colors = options.check(Options::VertexColor);
  const bool face_normals = options.check(Options::FaceNormal);
  for (auto v : poly.vertices()) {
    const auto& p = poly.point(v);
    flat.positions.insert(flat.positions.end(), {p[0], p[1], p[2]});
    if (normals) {
      const auto& n = poly.normal(v);
      flat.normals.insert(flat.normals.end(), {n[0], n[1], n[2]});
    }
    if (texcoords) {
      const auto& t = poly.texcoord2D(v);
      flat.texcoords.insert(flat.texcoords.end(), {t[0], t[1]});
    }
    if (colors) {
      const auto& c = poly.color(v);  // 8 bits a channel in OpenMesh's default traits
      flat.colors.insert(flat.colors.end(), {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f});
    }
  }
  for (auto f : poly.faces()) {
    uint32_t size = 0;
    for (auto v : poly.fv_range(f)) flat.indices.push_back(uint32_t(v.idx())), ++size;
    flat.add_face_size(size);
    if (face_normals) {
      const auto& n = poly.normal(f);
      flat.face_normals.insert(flat.face_normals.end(), {n[0], n[1], n[2]});
    }
  }
  return true;
}

// Runs in the helper process, which has one thread: the capture of omerr() is its own.
HelperResult read_with_openmesh(const std::string& path, bool binary, uint64_t vertices,
                                uint64_t faces, std::pmr::memory_resource* memory) {
  using Options = OpenMesh::IO::Options;
  Options options = Options::VertexNormal;
  options += Options::FaceNormal;
  options += Options::VertexTexCoord;
  options += Options::VertexColor;
  if (binary) options += Options::Binary;
  HelperResult result(memory);
  FlatImporter importer(result.mesh);
  importer.reserve(unsigned(std::min<uint64_t>(vertices, ~0u)), 0,
                   unsigned(std::min<uint64_t>(faces, ~0u)));
  {
    OmerrCapture capture;
    try {
      result.ok = file_extension(path) == "om"
                      ? read_through_polymesh(path, options, result.mesh)
                      : OpenMesh::IO::IOManager().read(path, importer, options);
    } catch (const std::bad_alloc&) {
      result.bad_alloc = true;
    } catch (const std::exception& e) {
      result.error = e.what();
    }
    result.messages = capture.text();
  }
  FlatMesh& mesh = result.mesh;
  result.has_normals = options.check(Options::VertexNormal) && !mesh.normals.empty();
  // What the file did not have (the reader reports it by clearing the option) is sent empty.
  if (!result.has_normals) mesh.normals.clear();
  if (!options.check(Options::VertexTexCoord)) mesh.texcoords.clear();
  if (!options.check(Options::VertexColor)) mesh.colors.clear();
  if (!options.check(Options::FaceNormal) || mesh.face_normals.size() != 3 * mesh.faces)
    mesh.face_normals.clear();
  return result;
}

// The memory file the helper builds the mesh in (mesh_transfer.h), mapped here once it ended.
class SharedBuffer {
 public:
  explicit SharedBuffer(const std::string& path)
      : fd_(::memfd_create("penumbra-mesh", MFD_CLOEXEC)) {
    if (fd_ < 0) throw Error(path + ": cannot create a memory file to read the mesh into");
  }
  ~SharedBuffer() {
    if (data_ != MAP_FAILED) ::munmap(data_, size_);
    ::close(fd_);
  }
  SharedBuffer(const SharedBuffer&) = delete;
  SharedBuffer& operator=(const SharedBuffer&) = delete;
  int fd() const { return fd_; }
  /// Maps what was written; false when it cannot be.
  bool map() {
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || st.st_size <= 0) return false;
    size_ = size_t(st.st_size);
    // No MAP_POPULATE: the file has holes where the helper reserved more than it wrote, and
    // populating those would allocate them.
    data_ = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED, fd_, 0);
    return data_ != MAP_FAILED;
  }
  const char* data() const { return static_cast<const char*>(data_); }
  size_t size() const { return size_; }

 private:
  int fd_;
  void* data_ = MAP_FAILED;
  size_t size_ = 0;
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

// Starts the helper on `path` with its stdout on `out_fd` (closed when it ends), the mesh file
// `data_fd` as its fd 3 and its stderr on /dev/null (OpenMesh's failed asserts print there; the
// caller's message says what happened).
pid_t spawn_helper(const std::string& path, const ReadHints& hints, int out_fd, int unused_fd,
                   int data_fd) {
  const std::string program = helper_path();
  // The actions below put descriptors at 1, 2 and 3: one that already has such a number (a
  // program started with its standard streams closed hands them out) would be overwritten, or
  // keep its close-on-exec flag, before it is moved. Such ones are lifted above 3 first.
  std::vector<int> lifted;
  const auto lift = [&lifted](int fd) {
    if (fd > kMeshFd) return fd;
    const int high = ::fcntl(fd, F_DUPFD_CLOEXEC, kMeshFd + 1);
    if (high < 0) throw Error(std::string("cannot move a descriptor: ") + std::strerror(errno));
    lifted.push_back(high);
    return high;
  };
  struct CloseLifted {
    std::vector<int>& fds;
    ~CloseLifted() {
      for (int fd : fds) ::close(fd);
    }
  } close_lifted{lifted};
  out_fd = lift(out_fd), data_fd = lift(data_fd);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_fd, 1);
  posix_spawn_file_actions_adddup2(&actions, data_fd, kMeshFd);
  // (The pipe's other end is close-on-exec too; closing a low number here could hit fd 3.)
  if (unused_fd > kMeshFd) posix_spawn_file_actions_addclose(&actions, unused_fd);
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
  std::string mode = hints.binary ? "binary" : "ascii";
  std::string file = path;
  std::string vertices = std::to_string(hints.vertices), faces = std::to_string(hints.faces);
  char* argv[] = {const_cast<char*>(program.c_str()),
                  file.data(),
                  mode.data(),
                  vertices.data(),
                  faces.data(),
                  nullptr};
  pid_t child = -1;
  const int rc = ::posix_spawn(&child, program.c_str(), &actions, &attributes, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (rc != 0)
    throw Error(path + ": cannot start the mesh reader " + program + ": " + std::strerror(rc));
  return child;
}

// Waits until the helper closes the pipe (it writes nothing there: it ends), `timeout` seconds
// pass or a cancel is requested (checked every 100 ms).
bool wait_until_closed(int fd, double timeout) {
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
  }
}

}  // namespace

struct IsolatedRead::State {
  double timeout = 60;
  SharedBuffer shared;
  int pipe = -1;
  pid_t child = -1;
  RawMesh raw;
  explicit State(const std::string& path) : shared(path) {}
};

IsolatedRead::IsolatedRead(const std::string& path, const ReadHints& given)
    : state_(std::make_unique<State>(path)) {
  std::error_code ec;
  const uintmax_t bytes = std::filesystem::file_size(path, ec);
  const double megabytes = ec ? 0 : double(bytes) / 1e6;
  bytes_ = ec ? 0 : uint64_t(bytes);
  const ReadHints hints = believable(given);
  state_->timeout = 60 + 2 * megabytes;
  if (const char* env = std::getenv("PENUMBRA_READ_TIMEOUT_SECONDS"); env && *env)
    state_->timeout = std::max(0.1, std::atof(env));
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(path + ": cannot create a pipe to read the mesh");
  try {
    state_->child = spawn_helper(path, hints, fds[1], fds[0], state_->shared.fd());
  } catch (...) {
    ::close(fds[0]), ::close(fds[1]);
    throw;
  }
  ::close(fds[1]);
  state_->pipe = fds[0];
}

IsolatedRead::~IsolatedRead() {
  if (!state_ || state_->child < 0) return;
  ::kill(state_->child, SIGKILL);  // abandoned (the caller threw): no process is left behind
  int status = 0;
  while (::waitpid(state_->child, &status, 0) < 0 && errno == EINTR) {
  }
  ::close(state_->pipe);
}

ReadHints IsolatedRead::believable(ReadHints hints) const {
  // No vertex takes less than 6 bytes of a file ("0 0 0\n"), no face less than 8 ("3 0 1 2\n"):
  // a count beyond what the file's size can hold is not believed.
  hints.vertices = std::min<uint64_t>(hints.vertices, bytes_ / 6);
  hints.faces = std::min<uint64_t>(hints.faces, bytes_ / 8);
  return hints;
}

void IsolatedRead::prepare(uint64_t vertices, uint64_t faces) {
  // While the helper reads, this process touches the memory its arrays will take: first touches
  // are what copying costs on a fresh page (a 2-3x slower copy, measured), so they run beside
  // the helper's parse instead of after it. Sized by the counts the file declares.
  const ReadHints hints = believable({false, vertices, faces});
  RawMesh& raw = state_->raw;
  raw.positions.resize(hints.vertices + 1);
  raw.normals.resize(hints.vertices + 1);  // the file's, or room for the computed ones
  raw.triangles.resize(hints.faces + 1);
}

RawMesh IsolatedRead::finish() {
  State& st = *state_;
  const bool finished = wait_until_closed(st.pipe, st.timeout);
  ::close(st.pipe);
  if (!finished) ::kill(st.child, SIGKILL);
  int status = 0;
  while (::waitpid(st.child, &status, 0) < 0 && errno == EINTR) {
  }
  st.child = -1;
  if (!finished && cancel_requested()) throw CancelledError();
  RawMesh raw = std::move(st.raw);
  if (!finished) {
    raw.died = true;
    raw.error = "did not finish within " + std::to_string(int(st.timeout)) + " s";
    return raw;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    raw.died = true;
    raw.error = WIFSIGNALED(status) ? "crashed (" + std::string(strsignal(WTERMSIG(status))) + ")"
                                    : "failed";
    return raw;
  }
  SharedBuffer& shared = st.shared;
  if (!shared.map()) {
    raw.died = true;
    raw.error = "returned no mesh";
    return raw;
  }
  TransferReader in(shared.data(), shared.size());
  uint8_t flags[4];
  if (!in.valid() || !in.bytes(flags, 4) || !in.text(raw.messages) || !in.text(raw.error) ||
      !in.array(raw.positions) || !in.array(raw.normals) || !in.array(raw.face_sizes) ||
      !(flags[3] ? in.array(raw.triangles) : in.array(raw.indices)) || !in.array(raw.texcoords) ||
      !in.array(raw.colors) || !in.array(raw.face_normals) || !in.bytes(&raw.parse_seconds, 8)) {
    raw.died = true;
    raw.error = "returned an incomplete mesh";
    return raw;
  }
  raw.ok = flags[0], raw.bad_alloc = flags[1], raw.has_normals = flags[2];
  if (!flags[3]) std::vector<std::array<uint32_t, 3>>().swap(raw.triangles);  // not triangles
  return raw;
}

RawMesh read_isolated(const std::string& path, const ReadHints& hints) {
  IsolatedRead read(path, hints);
  read.prepare(hints.vertices, hints.faces);
  return read.finish();
}

int mesh_reader_main(int argc, char** argv) {
  if (argc != 3 && argc != 5) return 2;
  Stopwatch parse;
  // The declared counts, when given, size the arrays once (the OBJ reader gives none), and the
  // memory file for every attribute a vertex and a face can have, with room to grow.
  const uint64_t vertices = argc == 5 ? std::strtoull(argv[3], nullptr, 10) : 0;
  const uint64_t faces = argc == 5 ? std::strtoull(argv[4], nullptr, 10) : 0;
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(argv[1], ec);
  const uint64_t capacity =
      std::max<uint64_t>(64 * vertices + 32 * faces, ec ? 0 : 8 * file_bytes) + (16u << 20);
  SharedArena arena(kMeshFd, size_t(std::min<uint64_t>(capacity, uint64_t(1) << 40)));
  // Reserving is free in the mapped memory file (its pages exist once written); on the heap it
  // is not, and a hint may be far above what the file holds: then the arrays grow instead.
  const bool reserve = arena.mapped();
  const HelperResult result =
      read_with_openmesh(argv[1], std::string(argv[2]) == "binary", reserve ? vertices : 0,
                         reserve ? faces : 0, &arena);
  const double parse_seconds = parse.seconds();
  const FlatMesh& mesh = result.mesh;
  const bool triangles = mesh.triangles_only;
  TransferHeader out(arena);
  const uint8_t flags[4] = {result.ok, result.bad_alloc, result.has_normals, triangles};
  out.bytes(flags, 4);
  out.text(result.messages);
  out.text(result.error);
  out.array(mesh.positions);
  out.array(mesh.normals);
  out.array(mesh.face_sizes);  // empty when every face is a triangle
  out.array(mesh.indices);
  out.array(mesh.texcoords);
  out.array(mesh.colors);
  out.array(mesh.face_normals);
  out.bytes(&parse_seconds, 8);
  // No destructors: OpenMesh's globals need no tidying in a process about to end.
  ::_exit(out.finish() ? 0 : 3);
}

}  // namespace penumbra::geometry
