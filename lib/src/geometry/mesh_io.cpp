// Mesh file IO through OpenMesh. This is the only file that includes OpenMesh.
//
// OpenMesh quirks handled here (DESIGN.md §5): normals are read only when requested both on the
// mesh and in the read options; STL's vertex normals are faceted, so they are recomputed; the
// readers report problems only on omerr() and drop faces silently, so omerr() is captured and the
// faces read are compared with the faces the file declares.

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the mesh kernel include
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>

#include "../core/system_memory.h"
#include "declared_counts.h"
#include "mesh_readers.h"
#include "penumbra/atomic_file.h"
#include "penumbra/error.h"
#include "penumbra/mesh_io.h"
#include "penumbra/text.h"

namespace penumbra {
namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

std::string known_formats() {
  return join(readable_mesh_extensions());
}

std::string require_mesh_format(const std::string& path) {
  std::string ext = file_extension(path);
  const auto& known = mesh_file_extensions();
  if (std::find(known.begin(), known.end(), ext) == known.end())
    throw InputError(path, "",
                     "unknown mesh format '." + ext + "' (known: " + known_formats() + ")");
  return ext;
}

// OpenMesh's error stream is global. It is redirected once, for the life of the process, into a
// buffer that each read or write clears and then inspects (connecting per call would leak:
// OpenMesh's multiplexer does not free disconnected targets). Mesh IO is serialised because of it;
// it is not on any hot path.
std::mutex omerr_mutex;

class OmerrCapture {
 public:
  OmerrCapture() {
    buffer().str("");
    buffer().clear();
  }
  std::string text() {
    omerr().flush();
    std::string s = buffer().str();
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  }

 private:
  static std::ostringstream& buffer() {
    static std::ostringstream* captured = [] {
      // OpenMesh chats on its log and output streams ("#bytes written"); a library must not.
      omlog().disable();
      omout().disable();
      // Its errors become part of our exception messages instead of going to stderr.
      omerr().disconnect(std::cerr);
      auto* b = new std::ostringstream;  // lives as long as OpenMesh's stream refers to it
      omerr().connect(*b);
      return b;
    }();
    return *captured;
  }
};

std::string first_line(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  return line.size() > 200 ? line.substr(0, 200) + "..." : line;
}

// What OpenMesh read, in plain arrays that cross a pipe.
struct RawMesh {
  bool ok = false, bad_alloc = false, has_normals = false, died = false;
  std::string messages, error;
  std::vector<float> positions, normals;
  std::vector<uint32_t> face_sizes, indices;
};

// The caller holds omerr_mutex.
RawMesh read_with_openmesh(const std::string& path, OpenMesh::IO::Options options) {
  RawMesh raw;
  PolyMesh poly;
  poly.request_vertex_normals();  // asked on the mesh, and in the options (DESIGN.md §5)
  poly.request_face_normals();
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
  raw.has_normals = options.check(OpenMesh::IO::Options::VertexNormal);
  for (auto v : poly.vertices()) {
    const auto& p = poly.point(v);
    raw.positions.insert(raw.positions.end(), {p[0], p[1], p[2]});
    if (raw.has_normals) {
      const auto& n = poly.normal(v);
      raw.normals.insert(raw.normals.end(), {n[0], n[1], n[2]});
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

// OpenMesh's readers can crash (a failed assert in the OM reader), hang (ascii parsers that stop
// advancing) or exhaust memory on malformed files, and none of that can be caught in-process. So
// they run in a child process: its death or its time running out becomes an InputError.
RawMesh read_isolated(const std::string& path, OpenMesh::IO::Options options) {
  std::error_code ec;
  const double megabytes = double(std::filesystem::file_size(path, ec)) / 1e6;
  double timeout = 60 + 2 * megabytes;
  if (const char* env = std::getenv("PENUMBRA_READ_TIMEOUT_SECONDS"); env && *env)
    timeout = std::max(0.1, std::atof(env));

  int fds[2];
  if (::pipe(fds) != 0) throw Error(path + ": cannot create a pipe to read the mesh");
  std::fflush(nullptr);
  // Held across fork, so the child's copy of the capture is not half-way through another
  // thread's read; the child, the one thread it has, owns it.
  std::unique_lock<std::mutex> lock(omerr_mutex);
  const pid_t child = ::fork();
  if (child > 0) lock.unlock();
  if (child < 0) {
    lock.unlock();
    ::close(fds[0]), ::close(fds[1]);
    throw Error(path + ": cannot start the mesh reader process");
  }
  if (child == 0) {
    // The parent's crash handlers (a sanitizer's, a fuzzer's) must not run here: a crash of
    // this process is the parent's answer, not the parent's crash.
    for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGILL, SIGFPE}) {
      struct sigaction action {};
      action.sa_handler = SIG_DFL;
      ::sigaction(sig, &action, nullptr);
    }
    ::close(fds[0]);
    // OpenMesh's failed asserts print to stderr; the parent's message says what happened.
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 2);
    const RawMesh raw = read_with_openmesh(path, options);
    PipeWriter out(fds[1]);
    const uint8_t flags[3] = {raw.ok, raw.bad_alloc, raw.has_normals};
    out.bytes(flags, 3);
    out.text(raw.messages);
    out.text(raw.error);
    out.array(raw.positions);
    out.array(raw.normals);
    out.array(raw.face_sizes);
    out.array(raw.indices);
    ::_exit(0);  // no destructors, no atexit handlers of the parent's
  }
  ::close(fds[1]);
  std::string data;
  char buffer[1 << 16];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  bool timed_out = false;
  for (;;) {
    const double left =
        std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, int(std::min(left, 1.0) * 1000) + 1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    data.append(buffer, size_t(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  RawMesh raw;
  if (timed_out) {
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
      !in.array(raw.indices)) {
    raw.died = true;
    raw.error = "returned an incomplete mesh";
    return raw;
  }
  raw.ok = flags[0], raw.bad_alloc = flags[1], raw.has_normals = flags[2];
  return raw;
}

void require_regular_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "",
                     std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
}

}  // namespace

const std::vector<std::string>& mesh_file_extensions() {
  static const std::vector<std::string> ext = {"obj", "ply", "off", "stl", "om"};
  return ext;
}

bool mesh_format_has_normals(const std::string& extension) {
  return extension != "stl";
}
bool mesh_format_has_polygons(const std::string& extension) {
  return extension != "stl";
}
bool mesh_format_has_encodings(const std::string& extension) {
  return extension == "ply" || extension == "stl";
}

PolygonMesh read_polygon_mesh(const std::string& path, MeshFileReport* report) {
  if (const MeshReader reader = geometry::registered_mesh_reader(file_extension(path))) {
    require_regular_file(path);
    PolygonMesh mesh = reader(path);
    geometry::check_polygon_mesh(mesh, path);
    if (report) *report = {file_extension(path), mesh.face_count(), !mesh.normals.empty()};
    return mesh;
  }
  const std::string format = require_mesh_format(path);
  require_regular_file(path);
  const geometry::DeclaredCounts declared = geometry::read_declared_counts(path, format);

  // What OpenMesh's half-edge mesh and our copies take for what the file declares (about 100
  // bytes a vertex, 250 a face), against what the machine has: fail before allocating.
  const double need = 100.0 * double(declared.vertices.value_or(3 * declared.faces.value_or(0))) +
                      250.0 * double(declared.faces.value_or(0));
  const double have = double(available_memory_bytes());
  if (have > 0 && need > 0.8 * have)
    throw InputError(path, "",
                     "reading it needs about " + gibibytes(need) + ", more than 80% of the " +
                         gibibytes(have) + " this machine has available");

  OpenMesh::IO::Options read_options = OpenMesh::IO::Options::VertexNormal;
  if (declared.binary) read_options += OpenMesh::IO::Options::Binary;
  const RawMesh raw = read_isolated(path, read_options);
  if (raw.died)
    throw InputError(
        path, "",
        "OpenMesh's " + format + " reader " + raw.error + " on this file: it is malformed");
  if (raw.bad_alloc) throw InputError(path, "", "not enough memory to read it (corrupt counts?)");
  if (!raw.error.empty()) throw InputError(path, "", "cannot read: " + raw.error);
  const std::string& messages = raw.messages;
  if (!raw.ok)
    throw InputError(
        path, "",
        "cannot read " + format + " file" + (messages.empty() ? "" : ": " + first_line(messages)));

  const uint64_t faces_read = raw.face_sizes.size();
  if (declared.faces && faces_read != *declared.faces) {
    std::string why = !declared.suspect_face.empty()
                          ? ": " + declared.suspect_face
                          : (messages.empty() ? "" : " (" + first_line(messages) + ")");
    throw InputError(path, "",
                     "the file declares " + std::to_string(*declared.faces) + " faces but only " +
                         std::to_string(faces_read) + " could be read" + why);
  }
  // Counts, finiteness and index ranges: the checks every reader gets.
  const size_t vertex_count = raw.positions.size() / 3;
  PolygonMesh mesh;
  mesh.positions.reserve(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v)
    mesh.positions.push_back(
        {raw.positions[3 * v], raw.positions[3 * v + 1], raw.positions[3 * v + 2]});
  mesh.face_offsets.reserve(faces_read + 1);
  mesh.face_indices.reserve(raw.indices.size());
  for (size_t f = 0, at = 0; f < faces_read; at += raw.face_sizes[f], ++f) {
    if (at + raw.face_sizes[f] > raw.indices.size())
      throw InputError(path, "", "inconsistent faces");
    mesh.add_face(raw.indices.data() + at, raw.face_sizes[f]);
  }
  geometry::check_polygon_mesh(mesh, path);

  bool normals_ok = raw.has_normals && raw.normals.size() == raw.positions.size() &&
                    mesh_format_has_normals(format);  // STL's vertex normals are faceted
  if (normals_ok) {
    mesh.normals.reserve(vertex_count);
    for (size_t v = 0; v < vertex_count; ++v) {
      Vec3 m{raw.normals[3 * v], raw.normals[3 * v + 1], raw.normals[3 * v + 2]};
      float l = length(m);
      if (!std::isfinite(l) || l < 1e-6f) {
        normals_ok = false;  // a zero or broken normal: the file's normals are not usable
        mesh.normals.clear();
        break;
      }
      mesh.normals.push_back(m / l);
    }
  }

  if (report) {
    report->format = format;
    report->file_faces = faces_read;
    report->normals_from_file = normals_ok;
  }
  return mesh;
}

TriangleMesh read_mesh(const std::string& path, const MeshReadOptions& options,
                       MeshFileReport* report) {
  TriangleMesh mesh = triangulate(read_polygon_mesh(path, report));
  if (!options.use_file_normals || mesh.normals.empty()) {
    mesh.normals = compute_vertex_normals(mesh);
    if (report) report->normals_from_file = false;
  }
  return mesh;
}

void write_mesh(const TriangleMesh& mesh, const std::string& path,
                const MeshWriteOptions& options) {
  write_mesh(to_polygon_mesh(mesh), path, options);
}

void write_mesh(const PolygonMesh& input, const std::string& path,
                const MeshWriteOptions& options) {
  const std::string format = require_mesh_format(path);
  // STL holds triangles only; OpenMesh's STL writer would skip the other faces.
  std::optional<PolygonMesh> triangulated;
  if (!mesh_format_has_polygons(format) && !input.is_triangles())
    triangulated = to_polygon_mesh(triangulate(input));
  const PolygonMesh& mesh = triangulated ? *triangulated : input;

  PolyMesh out;
  out.request_vertex_normals();
  out.request_face_normals();
  std::vector<PolyMesh::VertexHandle> handles;
  handles.reserve(mesh.positions.size());
  for (Vec3 p : mesh.positions) handles.push_back(out.add_vertex({p.x, p.y, p.z}));
  const bool have_normals = mesh.normals.size() == mesh.positions.size();
  if (have_normals)
    for (size_t i = 0; i < handles.size(); ++i)
      out.set_normal(handles[i], {mesh.normals[i].x, mesh.normals[i].y, mesh.normals[i].z});
  size_t rejected = 0;
  std::vector<PolyMesh::VertexHandle> face;
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    face.clear();
    for (size_t k = 0; k < mesh.face_size(f); ++k) {
      const uint32_t v = mesh.face(f)[k];
      if (v >= handles.size())
        throw Error(path + ": face " + std::to_string(f + 1) + " indexes a missing vertex");
      face.push_back(handles[v]);
    }
    if (out.add_face(face).is_valid()) continue;
    // A non-manifold face: give it its own copies of its vertices, as OpenMesh's readers do,
    // so that no face is lost.
    for (auto& h : face) {
      const auto original = h;
      h = out.add_vertex(out.point(original));
      if (have_normals) out.set_normal(h, out.normal(original));
    }
    if (!out.add_face(face).is_valid()) ++rejected;
  }
  if (rejected)
    throw Error(path + ": " + std::to_string(rejected) +
                " degenerate faces (a vertex used twice) cannot be written by OpenMesh");
  out.update_face_normals();

  OpenMesh::IO::Options write_options;
  // OpenMesh would also write a binary OFF, which hardly any other program reads.
  if ((options.binary && mesh_format_has_encodings(format)) || format == "om")
    write_options += OpenMesh::IO::Options::Binary;
  if (options.write_normals && have_normals && mesh_format_has_normals(format))
    write_options += OpenMesh::IO::Options::VertexNormal;
  if (format == "stl") write_options += OpenMesh::IO::Options::FaceNormal;

  write_file_atomically(path, [&](const std::string& tmp) {
    std::lock_guard<std::mutex> lock(omerr_mutex);
    OmerrCapture capture;
    if (!OpenMesh::IO::write_mesh(out, tmp, write_options))
      throw Error(path + ": cannot write " + format + " file: " + first_line(capture.text()));
  });
}

}  // namespace penumbra
