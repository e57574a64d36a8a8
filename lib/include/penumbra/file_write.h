#pragma once
// The one way Penumbra's outputs reach a file: every byte of every output (images, meshes,
// statistics, heatmaps; to a temporary, a FIFO, a device or standard output) passes through
// write_all, which retries short writes and interrupted calls and turns any failure into an
// Error naming the output. Writers encode to memory first (penumbra::color::encode_exr,
// encode_png, encode_mesh), so a library that does not check its own writes (OpenMesh's
// writers) cannot leave a truncated file that looks complete.
//
// For tests, writes can be made to fail at any byte, as a full disk would:
// set_write_limit_for_testing(N), or PENUMBRA_TEST_WRITE_LIMIT=N in the environment (read once):
// after N more bytes, every write fails with "No space left on device".

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace penumbra {

/// Writes all of `bytes` to the open descriptor `fd`; throws Error "SHOWN: cannot write: WHY".
void write_all(int fd, std::string_view bytes, const std::string& shown);

/// Creates `file` (which must not exist yet) with mode 0666 less the umask, holding `bytes`;
/// the close is checked too. On failure the file is removed and Error names `shown`.
void write_new_file(const std::string& file, std::string_view bytes, const std::string& shown);

/// Reserves room for `size` bytes from the start of the open regular file `fd` without changing
/// its size or contents (fallocate, where the file system has it), so that overwriting it in
/// place cannot run out of space half way; throws Error "SHOWN: cannot write: WHY" when the
/// room is not there.
void reserve_room(int fd, uint64_t size, const std::string& shown);

/// Throws Error "SHOWN: cannot write: No space left on device" when a test's write limit
/// (below) leaves less than `size` bytes; otherwise does nothing.
void require_room(uint64_t size, const std::string& shown);

/// Makes writes fail with ENOSPC once `bytes` more bytes have been written (nullopt: never).
void set_write_limit_for_testing(std::optional<uint64_t> bytes);

}  // namespace penumbra
