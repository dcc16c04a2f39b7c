// libFuzzer target: replay-buffer files (buffer.bin, read when training resumes). The input is the
// file; up to four records are read against the merge scenario and, when any was accepted, a
// batch is assembled from them (observations, plans, targets). Every input must be accepted or
// refused with a std::runtime_error naming the file; anything else is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "interplay/learn/replay_buffer.hpp"
#include "interplay/sim/rng.hpp"
#include "interplay/sim/scenario.hpp"

namespace {
const std::vector<std::shared_ptr<const interplay::sim::Scenario>>& scenarios() {
  static const auto list = [] {
    const char* root = std::getenv("INTERPLAY_SOURCE_DIR");
    const std::filesystem::path dir = std::filesystem::path(root ? root : ".") / "scenarios";
    return std::vector<std::shared_ptr<const interplay::sim::Scenario>>{
        std::make_shared<const interplay::sim::Scenario>(interplay::sim::load_scenario(dir / "merge.yaml"))};
  }();
  return list;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / ("fuzz-buffer-" + std::to_string(::getpid()) + ".bin");
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  interplay::learn::ReplayBuffer buffer;
  try {
    try {
      interplay::learn::read_episode_records(file, 4, scenarios(), buffer);
    } catch (const std::runtime_error& e) {
      if (std::string(e.what()).rfind(file.string(), 0) != 0) {
        std::fprintf(stderr, "error not naming the file: %s\n", e.what());
        std::abort();
      }
    }
    if (buffer.samples() > 0) {
      interplay::sim::Rng rng(1);
      (void)buffer.sample(2, rng);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unexpected exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}
