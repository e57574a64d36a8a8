#pragma once
// Writing one file completely or not at all: an OutputSet of one output (penumbra/output_set.h),
// which says how each kind of target is written (a regular file by rename, keeping its mode; a
// symlink through to its target; a FIFO or device directly). A failed write never touches an
// existing file.

#include <functional>
#include <string>

namespace penumbra {

/// Checks `path` as an output (InputError when it cannot be written), calls write(tmp_path)
/// with a temporary path that keeps the target's extension, then puts the result in place. When
/// write throws, the temporary file is removed and the exception propagates; Error when putting
/// it in place fails, CancelledError after a cancel request.
void write_file_atomically(const std::string& path,
                           const std::function<void(const std::string& tmp_path)>& write);

/// Writes `contents` to `path` atomically.
void write_text_file_atomically(const std::string& path, const std::string& contents);

}  // namespace penumbra
