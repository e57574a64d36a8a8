#include "penumbra/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "penumbra/error.h"

namespace penumbra {
namespace fs = std::filesystem;

namespace {
// The temporary name keeps the target's extension, because some writers (OpenMesh) choose the
// format from it; the leading dot keeps it out of directory listings.
std::string temporary_path_for(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  fs::path dir = target.parent_path();
  std::string name = "." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + target.extension().string();
  return (dir / name).string();
}
}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(const std::string& tmp_path)>& write) {
  fs::path target(path);
  if (target.filename().empty()) throw InputError(path, "", "not a file name");
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw InputError(path, "", "is a directory");
  fs::path dir = target.parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw InputError(path, "", "directory '" + dir.string() + "' does not exist");

  const std::string tmp = temporary_path_for(target);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    int err = errno;
    std::remove(tmp.c_str());
    throw Error(path + ": cannot rename temporary file into place: " + std::strerror(err));
  }
}

void write_text_file_atomically(const std::string& path, const std::string& contents) {
  write_file_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << contents;
    out.flush();
    if (!out) throw Error(path + ": cannot write: " + std::strerror(errno));
  });
}

}  // namespace penumbra
