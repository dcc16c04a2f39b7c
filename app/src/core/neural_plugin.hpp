#pragma once
// Loads libinterplay_neural.so (LibTorch and everything that uses it) the first time a command
// needs it, so the commands that do not start in milliseconds.

#include "interplay/learn/neural_api.hpp"

namespace interplay::app {

/// The neural library's table. Looks for <folder of the binary>/../lib/interplay/libinterplay_neural.so
/// (the build tree and an install have that layout) or $INTERPLAY_NEURAL_LIB; throws
/// std::runtime_error naming where it looked when it cannot be loaded.
const learn::NeuralApi& neural();

}  // namespace interplay::app
