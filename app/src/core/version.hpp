#pragma once
// What built this binary: the version and the git commit of its sources (cmake/version.cmake), so
// that a model card or a log can name the code that made it.

#include <string>

namespace interplay::app {

/// The sources' commit (12 hex digits, "-dirty" with uncommitted changes; "unknown" without git).
const char* build_commit();

/// "interplay 0.1.0 (commit 1234567890ab)".
std::string version_text();

/// "interplay 0.1.0, commit 1234567890ab": how train and train-rl end each sitting's log line, so
/// that a run's log says which code trained it (training_runs.cpp reads it back).
std::string code_text();

}  // namespace interplay::app
