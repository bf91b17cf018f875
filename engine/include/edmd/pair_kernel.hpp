#pragma once
// The hot kernel of the engine: collision times of one particle with a batch of neighbours.
//
// pair_time_unit (collision.hpp) with the minimum image of the shearing-periodic box, without
// branches: about half the neighbours recede, a coin toss for a branch predictor. Two lanes per
// instruction with SSE2 (the x86-64 baseline, no -march needed), four with AVX2 (the x86-64-v4
// build, engine/CMakeLists.txt); elsewhere the same arithmetic one lane at a time. All perform
// the same IEEE operations in the same order on each lane (no FMA: -ffp-contract=off), so they
// give the same bits. (An AVX version behind a run-time dispatch per call measured 15-25% slower
// per collision on the Intel machine and was dropped; the v4 build is chosen once, at start-up.)
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "edmd/neighbour_list.hpp"
#include "edmd/particle.hpp"

#if defined(__AVX2__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edmd {

// Everything the pair kernel needs about particle i and the box.
struct KernelFrame {
  double x, y, z, vx, vy, vz;
  double lx, ly, lz, ilx, ily, ilz;
  double delta, v;  // Lees–Edwards offset (unwrapped) and image velocity; 0 unsheared
};

// Collision times of i with m partners (positions at the current time, SoA), relative to now:
// pair_time_unit with the minimum image of the shearing-periodic box, without branches (about
// half the partners recede: a coin toss for a branch predictor). Two lanes per SSE2 instruction
// (the x86-64 baseline), four per AVX2 instruction; the scalar version is the same arithmetic in
// the same order, so all give the same bits. Lanes past m are computed on padding (copies of the
// last partner, written here: the arrays need room for m rounded up to a multiple of 4) and
// ignored by the caller.
// ZImage = false: no partner lies through the z boundary (the caller's proof: every
// |z - Z[k]| < Lz/2), so its image is not looked for; with a zero image both forms perform the
// same operations on the same values (up to the sign of a zero, which no result depends on).
template <bool ZImage = true>
// cppcheck-suppress constParameter ; the SSE2 path writes the padding lane of X..VZ
inline void pair_times_unit(std::uint32_t m, double* X, double* Y, double* Z, double* VX, double* VY, double* VZ,
                            double* T, const KernelFrame& f) noexcept {
#if defined(__AVX2__)
  // The x86-64-v4 build: four lanes, the SSE2 arithmetic lane for lane.
  for (std::uint32_t k = m; k < ((m + 3u) & ~3u); ++k) {  // pad to a multiple of 4: copies of the last partner
    X[k] = X[m - 1];
    Y[k] = Y[m - 1];
    Z[k] = Z[m - 1];
    VX[k] = VX[m - 1];
    VY[k] = VY[m - 1];
    VZ[k] = VZ[m - 1];
  }
  const __m256d magic = _mm256_set1_pd(6755399441055744.0), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d never = _mm256_set1_pd(kNever), sign = _mm256_set1_pd(-0.0);
  const __m256d xi = _mm256_set1_pd(f.x), yi = _mm256_set1_pd(f.y), zi = _mm256_set1_pd(f.z);
  const __m256d vxi = _mm256_set1_pd(f.vx), vyi = _mm256_set1_pd(f.vy), vzi = _mm256_set1_pd(f.vz);
  const __m256d lx = _mm256_set1_pd(f.lx), ly = _mm256_set1_pd(f.ly), lz = _mm256_set1_pd(f.lz);
  const __m256d ilx = _mm256_set1_pd(f.ilx), ily = _mm256_set1_pd(f.ily), ilz = _mm256_set1_pd(f.ilz);
  const __m256d dl = _mm256_set1_pd(f.delta), vl = _mm256_set1_pd(f.v);
  auto rnd = [&](__m256d v) { return _mm256_sub_pd(_mm256_add_pd(v, magic), magic); };
  for (std::uint32_t k = 0; k < m; k += 4) {
    __m256d dx = _mm256_sub_pd(xi, _mm256_load_pd(X + k));
    __m256d dy = _mm256_sub_pd(yi, _mm256_load_pd(Y + k));
    __m256d dz = _mm256_sub_pd(zi, _mm256_load_pd(Z + k));
    __m256d dvx = _mm256_sub_pd(vxi, _mm256_load_pd(VX + k));
    const __m256d dvy = _mm256_sub_pd(vyi, _mm256_load_pd(VY + k));
    const __m256d dvz = _mm256_sub_pd(vzi, _mm256_load_pd(VZ + k));
    if constexpr (ZImage) {
      const __m256d sz = rnd(_mm256_mul_pd(dz, ilz));
      dz = _mm256_sub_pd(dz, _mm256_mul_pd(sz, lz));
      dx = _mm256_sub_pd(dx, _mm256_mul_pd(sz, dl));
      dvx = _mm256_sub_pd(dvx, _mm256_mul_pd(sz, vl));
    }
    dx = _mm256_sub_pd(dx, _mm256_mul_pd(lx, rnd(_mm256_mul_pd(dx, ilx))));
    dy = _mm256_sub_pd(dy, _mm256_mul_pd(ly, rnd(_mm256_mul_pd(dy, ily))));
    const __m256d bb =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dvx), _mm256_mul_pd(dy, dvy)), _mm256_mul_pd(dz, dvz));
    const __m256d cc = _mm256_sub_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)), one);
    const __m256d aa =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dvx, dvx), _mm256_mul_pd(dvy, dvy)), _mm256_mul_pd(dvz, dvz));
    const __m256d disc = _mm256_sub_pd(_mm256_mul_pd(bb, bb), _mm256_mul_pd(aa, cc));
    const __m256d tt =
        _mm256_div_pd(cc, _mm256_add_pd(_mm256_xor_pd(bb, sign), _mm256_sqrt_pd(_mm256_max_pd(disc, zero))));
    const __m256d touch = _mm256_cmp_pd(cc, zero, _CMP_LE_OQ);
    const __m256d r = _mm256_andnot_pd(touch, tt);  // 0 when touching
    const __m256d valid = _mm256_and_pd(_mm256_cmp_pd(bb, zero, _CMP_LT_OQ),
                                        _mm256_or_pd(touch, _mm256_cmp_pd(disc, zero, _CMP_GE_OQ)));
    _mm256_store_pd(T + k, _mm256_or_pd(_mm256_and_pd(valid, r), _mm256_andnot_pd(valid, never)));
  }
#elif defined(__SSE2__)
  if (m & 1u) {  // pad to an even count with a copy of the last partner
    X[m] = X[m - 1];
    Y[m] = Y[m - 1];
    Z[m] = Z[m - 1];
    VX[m] = VX[m - 1];
    VY[m] = VY[m - 1];
    VZ[m] = VZ[m - 1];
  }
  const __m128d magic = _mm_set1_pd(6755399441055744.0), zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
  const __m128d never = _mm_set1_pd(kNever), sign = _mm_set1_pd(-0.0);
  const __m128d xi = _mm_set1_pd(f.x), yi = _mm_set1_pd(f.y), zi = _mm_set1_pd(f.z);
  const __m128d vxi = _mm_set1_pd(f.vx), vyi = _mm_set1_pd(f.vy), vzi = _mm_set1_pd(f.vz);
  const __m128d lx = _mm_set1_pd(f.lx), ly = _mm_set1_pd(f.ly), lz = _mm_set1_pd(f.lz);
  const __m128d ilx = _mm_set1_pd(f.ilx), ily = _mm_set1_pd(f.ily), ilz = _mm_set1_pd(f.ilz);
  const __m128d dl = _mm_set1_pd(f.delta), vl = _mm_set1_pd(f.v);
  auto rnd = [&](__m128d v) { return _mm_sub_pd(_mm_add_pd(v, magic), magic); };
  for (std::uint32_t k = 0; k < m; k += 2) {
    __m128d dx = _mm_sub_pd(xi, _mm_load_pd(X + k));
    __m128d dy = _mm_sub_pd(yi, _mm_load_pd(Y + k));
    __m128d dz = _mm_sub_pd(zi, _mm_load_pd(Z + k));
    __m128d dvx = _mm_sub_pd(vxi, _mm_load_pd(VX + k));
    const __m128d dvy = _mm_sub_pd(vyi, _mm_load_pd(VY + k));
    const __m128d dvz = _mm_sub_pd(vzi, _mm_load_pd(VZ + k));
    if constexpr (ZImage) {
      const __m128d sz = rnd(_mm_mul_pd(dz, ilz));
      dz = _mm_sub_pd(dz, _mm_mul_pd(sz, lz));
      dx = _mm_sub_pd(dx, _mm_mul_pd(sz, dl));
      dvx = _mm_sub_pd(dvx, _mm_mul_pd(sz, vl));
    }
    dx = _mm_sub_pd(dx, _mm_mul_pd(lx, rnd(_mm_mul_pd(dx, ilx))));
    dy = _mm_sub_pd(dy, _mm_mul_pd(ly, rnd(_mm_mul_pd(dy, ily))));
    const __m128d bb = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dvx), _mm_mul_pd(dy, dvy)), _mm_mul_pd(dz, dvz));
    const __m128d cc =
        _mm_sub_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz)), one);
    const __m128d aa = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dvx, dvx), _mm_mul_pd(dvy, dvy)), _mm_mul_pd(dvz, dvz));
    const __m128d disc = _mm_sub_pd(_mm_mul_pd(bb, bb), _mm_mul_pd(aa, cc));
    const __m128d tt = _mm_div_pd(cc, _mm_add_pd(_mm_xor_pd(bb, sign), _mm_sqrt_pd(_mm_max_pd(disc, zero))));
    const __m128d touch = _mm_cmple_pd(cc, zero);
    const __m128d r = _mm_andnot_pd(touch, tt);  // 0 when touching
    const __m128d valid = _mm_and_pd(_mm_cmplt_pd(bb, zero), _mm_or_pd(touch, _mm_cmpge_pd(disc, zero)));
    _mm_store_pd(T + k, _mm_or_pd(_mm_and_pd(valid, r), _mm_andnot_pd(valid, never)));
  }
#else
  for (std::uint32_t k = 0; k < m; ++k) {
    double dx = f.x - X[k], dy = f.y - Y[k], dz = f.z - Z[k];
    double dvx = f.vx - VX[k];
    const double dvy = f.vy - VY[k], dvz = f.vz - VZ[k];
    if constexpr (ZImage) {
      const double sz = round_nearest(dz * f.ilz);
      dz -= sz * f.lz;
      dx -= sz * f.delta;
      dvx -= sz * f.v;
    }
    dx -= f.lx * round_nearest(dx * f.ilx);
    dy -= f.ly * round_nearest(dy * f.ily);
    const double bb = dx * dvx + dy * dvy + dz * dvz;
    const double cc = dx * dx + dy * dy + dz * dz - 1.0;
    const double aa = dvx * dvx + dvy * dvy + dvz * dvz;
    const double disc = bb * bb - aa * cc;
    const double tt = cc / (-bb + std::sqrt(std::max(disc, 0.0)));
    const double r = cc <= 0.0 ? 0.0 : tt;
    T[k] = (bb < 0.0 && (cc <= 0.0 || disc >= 0.0)) ? r : kNever;
  }
#endif
}

// The smallest of T[0, m) and the first index holding it (m <= 32, padded as above).
inline double first_min(const double* T, std::uint32_t m, std::uint32_t& at) noexcept {
#if defined(__AVX2__)
  __m256d mn4 = _mm256_load_pd(T);
  for (std::uint32_t k = 4; k < m; k += 4) mn4 = _mm256_min_pd(mn4, _mm256_load_pd(T + k));
  __m128d mn = _mm_min_pd(_mm256_castpd256_pd128(mn4), _mm256_extractf128_pd(mn4, 1));
  mn = _mm_min_sd(mn, _mm_unpackhi_pd(mn, mn));
  const double t = _mm_cvtsd_f64(mn);
  const __m256d b = _mm256_set1_pd(t);
  std::uint32_t bits = 0;
  for (std::uint32_t k = 0; k < m; k += 4)
    bits |= static_cast<std::uint32_t>(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_load_pd(T + k), b, _CMP_EQ_OQ))) << k;
  at = static_cast<std::uint32_t>(__builtin_ctz(bits));
  return t;
#elif defined(__SSE2__)
  __m128d mn = _mm_load_pd(T);
  for (std::uint32_t k = 2; k < m; k += 2) mn = _mm_min_pd(mn, _mm_load_pd(T + k));
  mn = _mm_min_sd(mn, _mm_unpackhi_pd(mn, mn));
  const double t = _mm_cvtsd_f64(mn);
  // The first index holding it, without a data-dependent exit (which would mispredict): a bit
  // mask of the equal lanes, lowest set bit.
  const __m128d b = _mm_set1_pd(t);
  std::uint32_t bits = 0;
  for (std::uint32_t k = 0; k < m; k += 2)
    bits |= static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmpeq_pd(_mm_load_pd(T + k), b))) << k;
  at = static_cast<std::uint32_t>(__builtin_ctz(bits));
  return t;
#else
  double t = T[0];
  at = 0;
  for (std::uint32_t k = 1; k < m; ++k)
    if (T[k] < t) {
      t = T[k];
      at = k;
    }
  return t;
#endif
}

// Partners 0 .. m-1 (1 <= m, arrays of capacity >= m rounded up to a multiple of 4): the earliest time and
// the first index holding it (kNever if none meets). ZImage as for pair_times_unit.
template <bool ZImage = true>
inline double earliest_pair(std::uint32_t m, double* X, double* Y, double* Z, double* VX, double* VY, double* VZ,
                            double* T, const KernelFrame& f, std::uint32_t& at) noexcept {
  pair_times_unit<ZImage>(m, X, Y, Z, VX, VY, VZ, T, f);
  return first_min(T, m, at);
}

}  // namespace edmd
