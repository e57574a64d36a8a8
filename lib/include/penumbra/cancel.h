#pragma once
// Process-wide cancellation. A program's signal handler calls request_cancel() (it is
// async-signal-safe: one lock-free atomic store); renders, the helper process that reads meshes
// and OutputSet::commit then stop within a fraction of a second with CancelledError, and no
// output is written.

#include <atomic>

namespace penumbra {

/// Asks every running and future operation to stop. Async-signal-safe.
void request_cancel() noexcept;

/// Whether request_cancel() was called (and clear_cancel() not since).
bool cancel_requested() noexcept;

/// Forgets an earlier request, for a program that goes on after a cancelled operation.
void clear_cancel() noexcept;

/// The flag itself, for an API that takes a `const std::atomic<bool>*` (RenderParams::cancel).
const std::atomic<bool>& cancel_flag() noexcept;

}  // namespace penumbra
