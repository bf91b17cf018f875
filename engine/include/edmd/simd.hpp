#pragma once
// Lane operations for the branch-free kernels (pair_kernel.hpp, list_kernel.hpp): one kernel
// body for every vector width the build has. SSE2 is the x86-64 baseline; AVX2 is compiled into
// the x86-64-v3 and v4 builds, AVX-512 into v4 only (engine/CMakeLists.txt). Every operation is a single
// IEEE operation per lane (no FMA: -ffp-contract=off) or an exact select, so a kernel gives the
// same bits at every width.
#include <cstdint>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edmd::simd {
// Masks are lane vectors (SSE2, AVX2) or mask registers (AVX-512); select(m, a, b) = m ? a : b
// lane by lane, exactly (bitwise).
#if defined(__SSE2__)
struct Sse2 {
  using V = __m128d;
  using M = __m128d;
  static constexpr std::uint32_t kLanes = 2;
  static V set1(double x) noexcept { return _mm_set1_pd(x); }
  static V load(const double* p) noexcept { return _mm_load_pd(p); }
  static void store(double* p, V v) noexcept { _mm_store_pd(p, v); }
  static V add(V a, V b) noexcept { return _mm_add_pd(a, b); }
  static V sub(V a, V b) noexcept { return _mm_sub_pd(a, b); }
  static V mul(V a, V b) noexcept { return _mm_mul_pd(a, b); }
  static V div(V a, V b) noexcept { return _mm_div_pd(a, b); }
  static V sqrt(V a) noexcept { return _mm_sqrt_pd(a); }
  static V max(V a, V b) noexcept { return _mm_max_pd(a, b); }
  static V min(V a, V b) noexcept { return _mm_min_pd(a, b); }
  static V neg(V a) noexcept { return _mm_xor_pd(a, _mm_set1_pd(-0.0)); }
  static M le(V a, V b) noexcept { return _mm_cmple_pd(a, b); }
  static M lt(V a, V b) noexcept { return _mm_cmplt_pd(a, b); }
  static M ge(V a, V b) noexcept { return _mm_cmpge_pd(a, b); }
  static M eq(V a, V b) noexcept { return _mm_cmpeq_pd(a, b); }
  static M both(M a, M b) noexcept { return _mm_and_pd(a, b); }
  static M either(M a, M b) noexcept { return _mm_or_pd(a, b); }
  static V select(M m, V a, V b) noexcept { return _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b)); }
  static std::uint32_t bits(M m) noexcept { return static_cast<std::uint32_t>(_mm_movemask_pd(m)); }
  static double smallest(V v) noexcept { return _mm_cvtsd_f64(_mm_min_sd(v, _mm_unpackhi_pd(v, v))); }
};
#endif
#if defined(__AVX2__)
struct Avx2 {
  using V = __m256d;
  using M = __m256d;
  static constexpr std::uint32_t kLanes = 4;
  static V set1(double x) noexcept { return _mm256_set1_pd(x); }
  static V load(const double* p) noexcept { return _mm256_load_pd(p); }
  static void store(double* p, V v) noexcept { _mm256_store_pd(p, v); }
  static V add(V a, V b) noexcept { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) noexcept { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) noexcept { return _mm256_mul_pd(a, b); }
  static V div(V a, V b) noexcept { return _mm256_div_pd(a, b); }
  static V sqrt(V a) noexcept { return _mm256_sqrt_pd(a); }
  static V max(V a, V b) noexcept { return _mm256_max_pd(a, b); }
  static V min(V a, V b) noexcept { return _mm256_min_pd(a, b); }
  static V neg(V a) noexcept { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
  static M le(V a, V b) noexcept { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
  static M lt(V a, V b) noexcept { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static M ge(V a, V b) noexcept { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
  static M eq(V a, V b) noexcept { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
  static M both(M a, M b) noexcept { return _mm256_and_pd(a, b); }
  static M either(M a, M b) noexcept { return _mm256_or_pd(a, b); }
  static V select(M m, V a, V b) noexcept { return _mm256_blendv_pd(b, a, m); }
  static std::uint32_t bits(M m) noexcept { return static_cast<std::uint32_t>(_mm256_movemask_pd(m)); }
  static double smallest(V v) noexcept {
    return Sse2::smallest(_mm_min_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1)));
  }
};
#endif
#if defined(__AVX512F__)
struct Avx512 {
  using V = __m512d;
  using M = __mmask8;
  static constexpr std::uint32_t kLanes = 8;
  static V set1(double x) noexcept { return _mm512_set1_pd(x); }
  static V load(const double* p) noexcept { return _mm512_load_pd(p); }
  static void store(double* p, V v) noexcept { _mm512_store_pd(p, v); }
  static V add(V a, V b) noexcept { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) noexcept { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) noexcept { return _mm512_mul_pd(a, b); }
  static V div(V a, V b) noexcept { return _mm512_div_pd(a, b); }
  static V sqrt(V a) noexcept { return _mm512_sqrt_pd(a); }
  static V max(V a, V b) noexcept { return _mm512_max_pd(a, b); }
  static V min(V a, V b) noexcept { return _mm512_min_pd(a, b); }
  static V neg(V a) noexcept {
    return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(INT64_MIN)));
  }
  static M le(V a, V b) noexcept { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
  static M lt(V a, V b) noexcept { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M ge(V a, V b) noexcept { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
  static M eq(V a, V b) noexcept { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }
  static M both(M a, M b) noexcept { return static_cast<M>(a & b); }
  static M either(M a, M b) noexcept { return static_cast<M>(a | b); }
  static V select(M m, V a, V b) noexcept { return _mm512_mask_blend_pd(m, b, a); }
  static std::uint32_t bits(M m) noexcept { return m; }
  static double smallest(V v) noexcept {
    return Avx2::smallest(_mm256_min_pd(_mm512_castpd512_pd256(v), _mm512_extractf64x4_pd(v, 1)));
  }
};
#endif

// The width the kernels use: four lanes in the x86-64-v3 and v4 builds (eight measured slower at ~12
// partners per list: benchmarks/LOG.md), two in the baseline. The rebuild's range test runs
// eight lanes first in the v4 build (~80 candidates per rebuild).
#if defined(__AVX2__)
using Best = Avx2;
#elif defined(__SSE2__)
using Best = Sse2;
#endif
}  // namespace edmd::simd
