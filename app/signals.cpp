#include "signals.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "commands.h"
#include "penumbra/cancel.h"
#include "penumbra/error.h"

namespace penumbra::app {
namespace {

extern "C" void on_cancel_signal(int) {
  request_cancel();
}

// The signal table: every signal that ends a run from outside asks it to stop (the same path as
// Ctrl-C: children killed, temporaries removed, exit 130).
constexpr int kCancelSignals[] = {
    SIGINT,   // Ctrl-C
    SIGTERM,  // kill, a batch system's end of job
    SIGHUP,   // the terminal closed, ssh dropped
    SIGQUIT,  // Ctrl-\ (no core dump: the run's files come first)
};

}  // namespace

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_cancel_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking call returns EINTR and sees the cancel
  for (int signal : kCancelSignals) sigaction(signal, &action, nullptr);
  // A closed pipe at an output is an error from write (EPIPE), said by name, not a silent
  // death that would leave temporaries behind.
  std::signal(SIGPIPE, SIG_IGN);
}

void guard_standard_descriptors() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // Read-only: a write to a closed stdout or stderr still fails (EBADF), as it would have,
    // while the number is taken so that no file or pipe opened later becomes fd 0, 1 or 2.
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0 && null != fd) {
      ::dup2(null, fd);
      ::close(null);
    }
  }
}

int finish_standard_output(const char* command, int code, int failure_code) {
  errno = 0;
  if (std::fflush(stdout) == 0 && !std::ferror(stdout)) return code;
  const int err = errno;
  std::fprintf(stderr, "penumbra %s: cannot write to standard output%s%s\n", command,
               err ? ": " : "", err ? std::strerror(err) : "");
  return code == kCancelled || code == kUsage ? code : failure_code;
}

int command_failed(const char* command, const std::exception& e) {
  if (cancel_requested() || dynamic_cast<const CancelledError*>(&e)) {
    std::fprintf(stderr, "\npenumbra %s: cancelled; no output written\n", command);
    return kCancelled;
  }
  std::fprintf(stderr, "penumbra %s: %s\n", command, e.what());
  // The benchmark scenes' meshes are downloaded, not in git: say how.
  const std::string what = e.what();
  if (what.find("bench/assets/") != std::string::npos &&
      what.find("no such file") != std::string::npos)
    std::fprintf(stderr,
                 "penumbra %s: the benchmark meshes are not in the repository: bench/fetch-assets "
                 "downloads them\n",
                 command);
  return kFailure;
}

}  // namespace penumbra::app
