#pragma once
// The virtual 16-lane float vector of the kernels (kernels_generic.hpp) on AVX-512: one zmm
// register. Included only by kernels_avx512.cpp (built with AVX-512 enabled); everything here has
// internal linkage, so no other file can ever link an AVX-512 copy of it.
//
// Every operation is lane-wise IEEE single precision (one rounding each; fma fused) except hsum
// and hmax, whose reduction tree is the one simd_scalar.hpp and simd_avx2.hpp spell out.

#include <immintrin.h>

#include <cstdint>

namespace {

constexpr const char* kIsaName = "avx512";

struct V {
  __m512 v;
};
struct Mk {
  __mmask16 m;
};

inline __mmask16 first(long n) {
  return n >= 16 ? static_cast<__mmask16>(0xFFFF) : n <= 0 ? static_cast<__mmask16>(0) : static_cast<__mmask16>((1u << n) - 1u);
}

inline V zero() { return {_mm512_setzero_ps()}; }
inline V set1(float x) { return {_mm512_set1_ps(x)}; }
inline V load(const float* p) { return {_mm512_loadu_ps(p)}; }
/// The first n lanes from p (n in [0, 16]), zeros in the others; nothing past p + n is read.
inline V loadn(const float* p, long n) { return {_mm512_maskz_loadu_ps(first(n), p)}; }
inline void store(float* p, V x) { _mm512_storeu_ps(p, x.v); }
inline void storen(float* p, V x, long n) { _mm512_mask_storeu_ps(p, first(n), x.v); }

inline V add(V a, V b) { return {_mm512_add_ps(a.v, b.v)}; }
inline V sub(V a, V b) { return {_mm512_sub_ps(a.v, b.v)}; }
inline V mul(V a, V b) { return {_mm512_mul_ps(a.v, b.v)}; }
inline V div(V a, V b) { return {_mm512_div_ps(a.v, b.v)}; }
/// a * b + c, one rounding.
inline V fma(V a, V b, V c) { return {_mm512_fmadd_ps(a.v, b.v, c.v)}; }
/// c - a * b, one rounding.
inline V fnma(V a, V b, V c) { return {_mm512_fnmadd_ps(a.v, b.v, c.v)}; }
/// a < b ? a : b and a > b ? a : b lane by lane (the SSE rule: b when either is NaN or both are zero).
inline V min(V a, V b) { return {_mm512_min_ps(a.v, b.v)}; }
inline V max(V a, V b) { return {_mm512_max_ps(a.v, b.v)}; }
inline V sqrt(V a) { return {_mm512_sqrt_ps(a.v)}; }

inline Mk gt(V a, V b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ)}; }
inline Mk lt(V a, V b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ)}; }
inline Mk eq(V a, V b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_EQ_OQ)}; }
inline Mk neq(V a, V b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_NEQ_OQ)}; }
inline Mk lanes(long n) { return {first(n)}; }
inline Mk mand(Mk a, Mk b) { return {static_cast<__mmask16>(a.m & b.m)}; }
/// m ? a : b.
inline V select(Mk m, V a, V b) { return {_mm512_mask_blend_ps(m.m, b.v, a.v)}; }

/// 2^n for lanes holding integers in [-126, 127] (built from the exponent bits: exact).
inline V pow2i(V n) {
  return {_mm512_castsi512_ps(_mm512_slli_epi32(_mm512_add_epi32(_mm512_cvtps_epi32(n.v), _mm512_set1_epi32(127)), 23))};
}
/// For finite x > 0 (normal): x = m 2^e with m in [0.5, 1); returns m, sets e (as floats).
inline V frexp(V x, V& e) {
  const __m512i bits = _mm512_castps_si512(x.v);
  e = {_mm512_cvtepi32_ps(_mm512_sub_epi32(_mm512_srli_epi32(bits, 23), _mm512_set1_epi32(126)))};
  return {_mm512_castsi512_ps(_mm512_or_si512(_mm512_and_si512(bits, _mm512_set1_epi32(0x007FFFFF)), _mm512_set1_epi32(0x3F000000)))};
}

/// Lanes i -> v[i] + v[i + 8], then + 4, + 2, + 1: the one summation tree of every kernel set.
inline float hsum(V x) {
  const __m256 a = _mm256_add_ps(_mm512_castps512_ps256(x.v), _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(x.v), 1)));
  const __m128 b = _mm_add_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
  const __m128 c = _mm_add_ps(b, _mm_movehl_ps(b, b));
  return _mm_cvtss_f32(_mm_add_ss(c, _mm_movehdup_ps(c)));
}
inline float hmax(V x) {
  const __m256 a = _mm256_max_ps(_mm512_castps512_ps256(x.v), _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(x.v), 1)));
  const __m128 b = _mm_max_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
  const __m128 c = _mm_max_ps(b, _mm_movehl_ps(b, b));
  return _mm_cvtss_f32(_mm_max_ss(c, _mm_movehdup_ps(c)));
}

/// Dropout's keep mask of the 16 elements index .. index + 15: murmur3's finaliser of
/// (index * golden ratio) ^ seed, kept where it is >= threshold (kernels::dropout_hash).
inline Mk keep_mask(std::uint32_t index, std::uint32_t seed, std::uint32_t threshold) {
  const __m512i lanes16 = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  __m512i x = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(index)), lanes16);
  x = _mm512_xor_si512(_mm512_mullo_epi32(x, _mm512_set1_epi32(static_cast<int>(0x9E3779B1u))), _mm512_set1_epi32(static_cast<int>(seed)));
  x = _mm512_xor_si512(x, _mm512_srli_epi32(x, 16));
  x = _mm512_mullo_epi32(x, _mm512_set1_epi32(static_cast<int>(0x85EBCA6Bu)));
  x = _mm512_xor_si512(x, _mm512_srli_epi32(x, 13));
  x = _mm512_mullo_epi32(x, _mm512_set1_epi32(static_cast<int>(0xC2B2AE35u)));
  x = _mm512_xor_si512(x, _mm512_srli_epi32(x, 16));
  return {_mm512_cmpge_epu32_mask(x, _mm512_set1_epi32(static_cast<int>(threshold)))};
}

/// One float FMA (the scalar parts of the kernels).
inline float fmaf1(float a, float b, float c) { return __builtin_fmaf(a, b, c); }

}  // namespace
