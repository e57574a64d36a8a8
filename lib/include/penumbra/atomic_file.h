#pragma once
// Writing a file completely or not at all: write to a temporary file beside the target, then
// rename it over the target. A failed write never touches an existing file.

#include <functional>
#include <string>

namespace penumbra {

/// Calls write(tmp_path) with a temporary path in the target's directory; when it returns, the
/// temporary file is renamed to `path`. When it throws, the temporary file is removed and the
/// exception propagates. Throws Error when the rename fails.
void write_file_atomically(const std::string& path,
                           const std::function<void(const std::string& tmp_path)>& write);

/// Writes `contents` to `path` atomically.
void write_text_file_atomically(const std::string& path, const std::string& contents);

}  // namespace penumbra
