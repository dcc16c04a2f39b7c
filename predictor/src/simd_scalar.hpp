#pragma once
// The virtual 16-lane float vector of the kernels (kernels_generic.hpp) in plain C++ for any
// x86-64 CPU: 16 floats, fma through fmaf (C's, correctly rounded: the CPU's FMA instruction
// where it has one, glibc's exact emulation where not). Included only by kernels_scalar.cpp.
// The same lane-wise operations and the same hsum / hmax tree as simd_avx512.hpp.

#include <cstdint>
#include <cstring>

namespace {

constexpr const char* kIsaName = "scalar";

struct V {
  float v[16];
};
struct Mk {
  bool m[16];
};

inline float fmaf1(float a, float b, float c) { return __builtin_fmaf(a, b, c); }

inline V zero() {
  V r;
  for (int i = 0; i < 16; ++i) r.v[i] = 0.0f;
  return r;
}
inline V set1(float x) {
  V r;
  for (int i = 0; i < 16; ++i) r.v[i] = x;
  return r;
}
inline V load(const float* p) {
  V r;
  std::memcpy(r.v, p, sizeof r.v);
  return r;
}
inline V loadn(const float* p, long n) {
  V r = zero();
  for (long i = 0; i < 16 && i < n; ++i) r.v[i] = p[i];
  return r;
}
inline void store(float* p, V x) { std::memcpy(p, x.v, sizeof x.v); }
inline void storen(float* p, V x, long n) {
  for (long i = 0; i < 16 && i < n; ++i) p[i] = x.v[i];
}

#define IPL_LANES(expr) \
  V r;                  \
  for (int i = 0; i < 16; ++i) r.v[i] = (expr);  \
  return r;
inline V add(V a, V b) { IPL_LANES(a.v[i] + b.v[i]) }
inline V sub(V a, V b) { IPL_LANES(a.v[i] - b.v[i]) }
inline V mul(V a, V b) { IPL_LANES(a.v[i] * b.v[i]) }
inline V div(V a, V b) { IPL_LANES(a.v[i] / b.v[i]) }
inline V fma(V a, V b, V c) { IPL_LANES(fmaf1(a.v[i], b.v[i], c.v[i])) }
inline V fnma(V a, V b, V c) { IPL_LANES(fmaf1(-a.v[i], b.v[i], c.v[i])) }
inline V min(V a, V b) { IPL_LANES(a.v[i] < b.v[i] ? a.v[i] : b.v[i]) }
inline V max(V a, V b) { IPL_LANES(a.v[i] > b.v[i] ? a.v[i] : b.v[i]) }
inline V sqrt(V a) { IPL_LANES(__builtin_sqrtf(a.v[i])) }
#undef IPL_LANES

#define IPL_MASK(expr) \
  Mk r;                \
  for (int i = 0; i < 16; ++i) r.m[i] = (expr);  \
  return r;
inline Mk gt(V a, V b) { IPL_MASK(a.v[i] > b.v[i]) }
inline Mk lt(V a, V b) { IPL_MASK(a.v[i] < b.v[i]) }
inline Mk eq(V a, V b) { IPL_MASK(a.v[i] == b.v[i]) }
inline Mk neq(V a, V b) { IPL_MASK(a.v[i] < b.v[i] || a.v[i] > b.v[i]) }  // ordered: false with a NaN
inline Mk lanes(long n) { IPL_MASK(i < n) }
inline Mk mand(Mk a, Mk b) { IPL_MASK(a.m[i] && b.m[i]) }
#undef IPL_MASK
inline V select(Mk m, V a, V b) {
  V r;
  for (int i = 0; i < 16; ++i) r.v[i] = m.m[i] ? a.v[i] : b.v[i];
  return r;
}

inline V pow2i(V n) {
  V r;
  for (int i = 0; i < 16; ++i) {
    const std::uint32_t bits = static_cast<std::uint32_t>(static_cast<std::int32_t>(n.v[i]) + 127) << 23;
    std::memcpy(&r.v[i], &bits, 4);
  }
  return r;
}
inline V frexp(V x, V& e) {
  V m;
  for (int i = 0; i < 16; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &x.v[i], 4);
    e.v[i] = static_cast<float>(static_cast<std::int32_t>(bits >> 23) - 126);
    bits = (bits & 0x007FFFFFu) | 0x3F000000u;
    std::memcpy(&m.v[i], &bits, 4);
  }
  return m;
}

inline float hsum(V x) {
  float a[8], b[4];
  for (int i = 0; i < 8; ++i) a[i] = x.v[i] + x.v[i + 8];
  for (int i = 0; i < 4; ++i) b[i] = a[i] + a[i + 4];
  const float c0 = b[0] + b[2], c1 = b[1] + b[3];
  return c0 + c1;
}
inline float hmax(V x) {
  // _mm_max_ps(a, b) = a > b ? a : b, in the operand order of simd_avx512.hpp.
  auto mx = [](float a, float b) { return a > b ? a : b; };
  float a[8], b[4];
  for (int i = 0; i < 8; ++i) a[i] = mx(x.v[i], x.v[i + 8]);
  for (int i = 0; i < 4; ++i) b[i] = mx(a[i], a[i + 4]);
  return mx(mx(b[0], b[2]), mx(b[1], b[3]));
}

inline Mk keep_mask(std::uint32_t index, std::uint32_t seed, std::uint32_t threshold) {
  Mk r;
  for (std::uint32_t i = 0; i < 16; ++i) {
    std::uint32_t x = ((index + i) * 0x9E3779B1u) ^ seed;
    x ^= x >> 16;
    x *= 0x85EBCA6Bu;
    x ^= x >> 13;
    x *= 0xC2B2AE35u;
    x ^= x >> 16;
    r.m[i] = x >= threshold;
  }
  return r;
}

}  // namespace
