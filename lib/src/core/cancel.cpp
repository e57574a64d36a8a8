#include "penumbra/cancel.h"

namespace penumbra {
namespace {
std::atomic<bool> g_cancel{false};
static_assert(std::atomic<bool>::is_always_lock_free, "a signal handler must be able to set it");
}  // namespace

void request_cancel() noexcept {
  g_cancel.store(true, std::memory_order_relaxed);
}
bool cancel_requested() noexcept {
  return g_cancel.load(std::memory_order_relaxed);
}
void clear_cancel() noexcept {
  g_cancel.store(false, std::memory_order_relaxed);
}
const std::atomic<bool>& cancel_flag() noexcept {
  return g_cancel;
}

}  // namespace penumbra
