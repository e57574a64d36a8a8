#pragma once
// Writing one file completely or not at all: an OutputSet of one output (penumbra/output_set.h),
// which says how each kind of target is written (a regular file by rename, keeping its mode; a
// symlink through to its target; a FIFO or device directly). A failed write never touches an
// existing file.

#include <string>

namespace penumbra {

/// Checks `path` as an output (InputError when it cannot be written), writes `bytes` to a
/// temporary beside it and puts it in place. Error when writing or putting it in place fails,
/// CancelledError after a cancel request; the target is untouched then.
void write_file_atomically(const std::string& path, std::string bytes);

/// Writes `contents` to `path` atomically (the same, for text).
inline void write_text_file_atomically(const std::string& path, const std::string& contents) {
  write_file_atomically(path, contents);
}

}  // namespace penumbra
