#pragma once
// Stopping a long command (train, train-rl, experiment) with Ctrl-C or SIGTERM (Slurm's scancel and
// time limit): the command polls a flag, saves what it has, and exits 128 + the signal, so that a
// scheduler or `interplay experiment` cannot take a stopped run for a finished one.

#include <atomic>

namespace interplay::app {

/// Installs the SIGINT and SIGTERM handlers and returns the flag they set. It is the process's one
/// (a handler can only reach a global; it is the app's, not a library's).
const std::atomic<bool>* stop_on_signals();

/// Whether a signal asked to stop.
bool stop_requested();

/// 128 + the signal that asked to stop (130 for SIGINT, 143 for SIGTERM), 0 when none did.
int stop_exit_status();

}  // namespace interplay::app
