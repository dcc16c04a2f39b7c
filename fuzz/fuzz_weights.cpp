// libFuzzer target: predictor weight files. The first byte picks the reader: even, an `.ipred`
// checkpoint (the rest of the input); odd, a reference index and its data file (the rest split at
// the first NUL: JSON before, data after). Every input must be accepted or refused with a
// std::runtime_error naming the file; a crash, a sanitizer report or another exception is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "interplay/predictor/weights_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view in(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] % 2 == 0) {
      const auto w = interplay::predictor::parse_ipred(in, "fuzz.ipred");
      for (const auto& t : w.tensors) (void)interplay::predictor::tensor_values(in.substr(w.data_begin), t, "fuzz.ipred");
    } else {
      const auto nul = in.find('\0');
      const std::string json(in.substr(0, nul));
      const std::string_view bin = nul == std::string_view::npos ? std::string_view() : in.substr(nul + 1);
      (void)interplay::predictor::parse_reference_index(json, "fuzz.json", bin, "fuzz.bin");
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind("fuzz.", 0) != 0) {
      std::fprintf(stderr, "error not naming the file: %s\n", e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a runtime_error: %s\n", e.what());
    std::abort();
  }
  return 0;
}
