#include "core/version.hpp"

namespace interplay::app {

std::string version_text() { return std::string("interplay ") + INTERPLAY_VERSION + " (commit " + build_commit() + ")"; }

std::string code_text() { return std::string("interplay ") + INTERPLAY_VERSION + ", commit " + build_commit(); }

}  // namespace interplay::app
