// libFuzzer target: scenario files. Every input must either load or be refused with a ConfigError
// (file, line, key, expectation); anything else — a crash, a sanitizer report, another exception
// escaping with a raw library message — is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)interplay::sim::parse_scenario(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const interplay::sim::ConfigError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a ConfigError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
