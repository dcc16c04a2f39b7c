// libFuzzer target: bench results (bench.json, as bench-merge and experiment read them). Every
// input must be accepted or refused with one std::runtime_error naming the file; a crash, a
// sanitizer report, a raw library message or another exception is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "eval/bench.hpp"
#include "interplay/predictor/json_read.hpp"

// A library tag outside the echo of the input (parse errors quote what they last read).
bool raw_tag(const std::string& what) { return what.find("[json.exception") < what.find("last read:"); }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto j = interplay::predictor::parse_json_strict(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
    (void)interplay::app::bench_from_json(j, "fuzz.json");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.find("fuzz.json") == std::string::npos || raw_tag(what)) {
      std::fprintf(stderr, "error not naming the file, or raw: %s\n", e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a runtime_error: %s\n", e.what());
    std::abort();
  }
  return 0;
}
