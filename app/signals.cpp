#include "signals.h"

#include <csignal>
#include <cstdio>

#include "commands.h"
#include "penumbra/cancel.h"
#include "penumbra/error.h"

namespace penumbra::app {
namespace {
extern "C" void on_cancel_signal(int) {
  request_cancel();
}
}  // namespace

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_cancel_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking call returns EINTR and sees the cancel
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

int command_failed(const char* command, const std::exception& e) {
  if (cancel_requested() || dynamic_cast<const CancelledError*>(&e)) {
    std::fprintf(stderr, "\npenumbra %s: cancelled; no output written\n", command);
    return kCancelled;
  }
  std::fprintf(stderr, "penumbra %s: %s\n", command, e.what());
  return kFailure;
}

}  // namespace penumbra::app
