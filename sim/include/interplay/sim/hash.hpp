#pragma once
// FNV-1a, 64 bit: the project's one checksum (episode-log hashes, checkpoint and record checks).
// Not cryptographic; it detects corruption and tells equal byte streams apart.

#include <cstddef>
#include <cstdint>

namespace interplay::sim {

inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;

/// Continues hash `h` over n bytes.
inline std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = kFnvOffset) {
  const auto* c = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= c[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace interplay::sim
