#pragma once
// Helpers shared by the sim tests.

#include <filesystem>
#include <string>

#include "interplay/sim/scenario.hpp"

namespace interplay::test {

inline std::filesystem::path scenario_dir() { return std::filesystem::path(INTERPLAY_SOURCE_DIR) / "scenarios"; }
inline sim::Scenario load(const std::string& name) { return sim::load_scenario(scenario_dir() / (name + ".yaml")); }

// A tiny deterministic generator (splitmix64) so test points do not depend on the toolchain's
// standard distributions.
struct TestRng {
  std::uint64_t state;
  explicit TestRng(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

}  // namespace interplay::test
