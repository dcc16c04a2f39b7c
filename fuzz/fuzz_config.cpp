// libFuzzer target: run/bench configuration files (the schema loader behind --config). Every
// input must load or be refused with a ConfigError; anything else is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "interplay/planner/closed_loop.hpp"
#include "interplay/sim/config.hpp"
#include "interplay/sim/config_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  interplay::planner::ClosedLoopParams params;
  try {
    interplay::sim::load_yaml_text(interplay::sim::describe(params), std::string(reinterpret_cast<const char*>(data), size),
                                   "fuzz.yaml");
  } catch (const interplay::sim::ConfigError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a ConfigError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
