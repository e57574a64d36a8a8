#include "penumbra/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "penumbra/error.h"
#include "penumbra/output_set.h"

namespace penumbra {

void write_file_atomically(const std::string& path,
                           const std::function<void(const std::string& tmp_path)>& write) {
  OutputSet outputs;
  outputs.add(path);
  outputs.write(path, write);
  outputs.commit();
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
