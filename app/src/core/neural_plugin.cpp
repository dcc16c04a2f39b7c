#include "core/neural_plugin.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <system_error>

namespace interplay::app {

namespace fs = std::filesystem;

namespace {

const learn::NeuralApi* load() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("INTERPLAY_NEURAL_LIB"); env && *env) candidates.emplace_back(env);
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(self.parent_path().parent_path() / "lib" / "interplay" / "libinterplay_neural.so");
  std::string tried;
  for (const fs::path& p : candidates) {
    if (!fs::exists(p, ec)) {
      tried += (tried.empty() ? "" : ", ") + p.string() + " (absent)";
      continue;
    }
    // RTLD_LOCAL: the library keeps its own copies of the simulator and planner code it links.
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      tried += (tried.empty() ? "" : ", ") + p.string() + " (" + dlerror() + ")";
      continue;
    }
    using Entry = const learn::NeuralApi* (*)();
    if (auto entry = reinterpret_cast<Entry>(dlsym(handle, "interplay_neural_api"))) return entry();
    tried += (tried.empty() ? "" : ", ") + p.string() + " (no interplay_neural_api: another version?)";
  }
  throw std::runtime_error("the neural predictor and training need libinterplay_neural.so, not loaded from: " + tried);
}

}  // namespace

const learn::NeuralApi& neural() {
  // Loaded once per process (a dlopen handle is process-wide by nature); never unloaded, since
  // predictors it created may live until exit.
  static std::once_flag once;
  static const learn::NeuralApi* api = nullptr;
  static std::string error;
  std::call_once(once, [] {
    try {
      api = load();
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  if (!api) throw std::runtime_error(error);
  return *api;
}

}  // namespace interplay::app
