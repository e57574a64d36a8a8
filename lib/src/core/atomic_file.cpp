#include "penumbra/atomic_file.h"

#include "penumbra/output_set.h"

namespace penumbra {

void write_file_atomically(const std::string& path, std::string bytes) {
  OutputSet outputs;
  outputs.add(path);
  outputs.write(path, std::move(bytes));
  outputs.commit();
}

}  // namespace penumbra
