// libFuzzer target: SUMO networks for import-sumo. Every input must either import (and the scenario
// it writes load, or be refused) or be refused with a ConfigError naming file and line; anything
// else — a crash, a sanitizer report, another exception escaping — is a finding. The ego is
// asked for on the lanes the seeds have (a/0, and the intersection's).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/scenario.hpp"
#include "interplay/sim/sumo_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const auto& [from, to] : {std::pair{"a/0", "a/0"}, std::pair{"from_south/0", "to_west/0"}}) {
    interplay::sim::SumoImportOptions o;
    o.net_file = "fuzz.net.xml";
    o.name = "fuzz";
    o.ego_from = from;
    o.ego_to = to;
    try {
      const interplay::sim::SumoImport x = interplay::sim::import_sumo(text, nullptr, o);
      (void)interplay::sim::parse_scenario(x.yaml, "imported.yaml");
    } catch (const interplay::sim::ConfigError&) {
    } catch (const std::exception& e) {
      std::fprintf(stderr, "not a ConfigError: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
