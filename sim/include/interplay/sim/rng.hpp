#pragma once
// Seeded random streams. No global RNG: every draw comes from a stream derived from the run's seed
// and a stream id (episode, flow, vehicle, ...), so adding a consumer never shifts another's draws.
// The distributions are written here (not <random>'s) so results are identical across toolchains.

#include <cmath>
#include <cstdint>

namespace interplay::sim {

/// splitmix64 finaliser: a good 64-bit mix, used to derive child seeds.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// The seed of child stream `id` of `parent`.
constexpr std::uint64_t derive_seed(std::uint64_t parent, std::uint64_t id) {
  return mix64(parent ^ mix64(id + 0x632BE59BD9B4E019ull));
}

/// xoshiro256** (Blackman & Vigna), seeded through splitmix64. A value type: copy it to fork.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) {
    for (auto& w : s_) {
      seed += 0x9E3779B97F4A7C15ull;
      w = mix64(seed);
    }
  }
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  std::uint64_t below(std::uint64_t n) { return n == 0 ? 0 : next_u64() % n; }
  bool bernoulli(double p) { return uniform() < p; }
  /// Standard normal by Box-Muller (one value per call; deterministic).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  const std::uint64_t* state() const { return s_; }
  void set_state(const std::uint64_t (&s)[4]) {
    for (int i = 0; i < 4; ++i) s_[i] = s[i];
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace interplay::sim
