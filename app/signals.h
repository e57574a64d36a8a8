#pragma once
// Signals and how a command ends. SIGINT and SIGTERM ask every running operation to stop
// (penumbra/cancel.h); the command then ends with exit code 130 and writes no output. SIGPIPE is
// ignored, so that a closed pipe at an output is an error message, not a silent death.

#include <exception>

namespace penumbra::app {

/// Installs the handlers; called once, before any command runs.
void install_signal_handlers();

/// Reports a command's failure on stderr and returns its exit code: 130 ("cancelled; no output
/// written") when a cancel was requested, whatever the exception, else 1 with its message.
int command_failed(const char* command, const std::exception& e);

}  // namespace penumbra::app
