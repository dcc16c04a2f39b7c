// libFuzzer target: checkpoint state files (state.json of `train` and `train-rl`, read by
// --resume). Both parsers see every input; each must accept it or refuse it with a ConfigError or
// a std::runtime_error naming the file. Anything else is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "interplay/learn/run_state.hpp"
#include "interplay/sim/config_error.hpp"

namespace {
// A library tag outside the echo of the input (parse errors quote what they last read).
bool raw_tag(const std::string& what) { return what.find("[json.exception") < what.find("last read:"); }
template <class F>
void check(F&& parse) {
  try {
    parse();
  } catch (const interplay::sim::ConfigError&) {
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.rfind("fuzz.json", 0) != 0 || raw_tag(what)) {
      std::fprintf(stderr, "error not naming the file, or raw: %s\n", e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a runtime_error: %s\n", e.what());
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  check([&] { (void)interplay::learn::parse_train_state(text, "fuzz.json"); });
  check([&] { (void)interplay::learn::parse_rl_train_state(text, "fuzz.json"); });
  return 0;
}
