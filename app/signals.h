#pragma once
// Signals, standard streams and how a command ends. SIGINT, SIGTERM, SIGHUP and SIGQUIT ask
// every running operation to stop (penumbra/cancel.h); the command then ends with exit code 130
// and writes no output. SIGPIPE is ignored, so that a closed pipe at an output is an error
// message, not a silent death.

#include <exception>

namespace penumbra::app {

/// Installs the handlers of the signal table (SIGINT, SIGTERM, SIGHUP, SIGQUIT ask the run to
/// stop; SIGPIPE is ignored); called once, before any command runs.
void install_signal_handlers();

/// Occupies descriptors 0, 1 and 2 when they are closed at start (`<&-`, `>&-`, `2>&-`): with
/// /dev/null opened read-only, so that writes to a closed stdout still fail, while no pipe or
/// file opened later (the mesh reader's, a memory file) takes one of those numbers and is
/// mistaken for a standard stream. Called first, before anything opens a file.
void guard_standard_descriptors();

/// The command's exit code, once what it wrote to stdout is flushed: a failed write to stdout
/// (a full disk, a closed descriptor) is said on stderr and makes the code `failure_code`.
int finish_standard_output(const char* command, int code, int failure_code);

/// Reports a command's failure on stderr and returns its exit code: 130 ("cancelled; no output
/// written") when a cancel was requested, whatever the exception, else 1 with its message.
int command_failed(const char* command, const std::exception& e);

}  // namespace penumbra::app
