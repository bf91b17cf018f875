#pragma once
// The exact range test of a neighbour-list rebuild: which of the grid's candidate centres come
// within the list range of the rebuilt particle's centre (see neighbour_list.hpp).
//
// A rebuild examines ~80 candidates and keeps ~13; whether a candidate is kept is a coin toss for
// a branch predictor, and under shear the closest approach along x over the candidate's list life
// is one more coin toss (does dx change sign?). So the test is branch free, two candidates per
// SSE2 instruction (the x86-64 baseline) or four per AVX2 instruction (the v3 and v4 builds); the
// scalar version performs the same IEEE operations in the same order on each lane and gives the
// same bits (tests/neighbour_list_test).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "edmd/neighbour_list.hpp"
#include "edmd/simd.hpp"

namespace edmd {

// Shell centre of a list: lab x at relative time s is xr + gammadot z s. Any point near the
// particle serves, so y and z are floats (the same values are used everywhere).
struct ListCentre {
  double xr = 0;
  float y = 0, z = 0;  // adjacent: the SSE2 filter loads them as one 8-byte word
};
static_assert(sizeof(ListCentre) == 16 && offsetof(ListCentre, z) == offsetof(ListCentre, y) + sizeof(float));

// Everything the test needs about the rebuilt particle's centre, the box and the clocks.
struct ListFrame {
  double xr = 0, y = 0, z = 0;    // the rebuilt centre (y, z widened from its floats)
  double lx = 0, ly = 0, lz = 0, ilx = 0, ily = 0, ilz = 0;
  double range2 = 0;              // squared list range
  // Sheared only: gammadot, the unwrapped offset at the clock origin, now, and the frame clock
  // that fixes each candidate's list expiry from its 8-bit frame tag:
  // expiry = frame_time + (frame_lives - age) frame_period, age = (int8)(frame_index - tag).
  double rate = 0, d0 = 0, now = 0, frame_time = 0, frame_period = 0;
  int frame_lives = 0;
  std::uint32_t frame_index = 0;
  // Sheared, SSE2 filter: list_expiry of every frame tag (fill_expiry_table; the frame clock above
  // fixes it, so it is made once per frame, not per candidate).
  const double* expiry_of_tag = nullptr;
};

namespace detail {
inline int list_age(std::uint32_t frame_index, std::uint8_t tag) noexcept {
  // The 8-bit difference read as signed on purpose (frame tags wrap): -1 .. frame_lives.
  return static_cast<std::int8_t>(static_cast<std::uint8_t>(frame_index - tag));  // NOLINT(bugprone-signed-char-misuse)
}
}  // namespace detail

// End of the life of a list with frame tag `tag` (sheared: frame_lives > 0): a frame boundary.
inline double list_expiry(double frame_time, double frame_period, int frame_lives, std::uint32_t frame_index,
                          std::uint8_t tag) noexcept {
  return frame_time + static_cast<double>(frame_lives - detail::list_age(frame_index, tag)) * frame_period;
}

// list_expiry of each of the 256 frame tags under the frame clock of f (sheared).
using ExpiryTable = std::array<double, 256>;
inline void fill_expiry_table(double frame_time, double frame_period, int frame_lives, std::uint32_t frame_index,
                              ExpiryTable& t) noexcept {
  for (std::uint32_t tag = 0; tag < t.size(); ++tag)
    t[tag] = list_expiry(frame_time, frame_period, frame_lives, frame_index, static_cast<std::uint8_t>(tag));
}

namespace detail {

// One candidate, unsheared: the centres' minimum-image distance below the range.
inline bool in_range_still(const ListFrame& f, const ListCentre& b) noexcept {
  double dx = f.xr - b.xr, dy = f.y - static_cast<double>(b.y), dz = f.z - static_cast<double>(b.z);
  dx -= f.lx * round_nearest(dx * f.ilx);
  dy -= f.ly * round_nearest(dy * f.ily);
  dz -= f.lz * round_nearest(dz * f.ilz);
  return dx * dx + dy * dy + dz * dz < f.range2;
}

// One candidate, sheared: the centres come within range before the candidate's list expires
// (its life ends before the new one of the rebuilt particle). The lab separation along x moves
// by gammadot dz per unit time; the closest approach over [now, expiry] is 0 if dx changes
// sign, else the nearer end.
inline bool in_range_sheared(const ListFrame& f, const ListCentre& b, std::uint8_t tag) noexcept {
  double dx = f.xr - b.xr, dy = f.y - static_cast<double>(b.y), dz = f.z - static_cast<double>(b.z);
  const double sz = round_nearest(dz * f.ilz);
  dz -= sz * f.lz;
  dy -= f.ly * round_nearest(dy * f.ily);
  const double u = f.rate * dz;
  dx = dx - sz * f.d0 + u * f.now;
  dx -= f.lx * round_nearest(dx * f.ilx);
  const double expiry = list_expiry(f.frame_time, f.frame_period, f.frame_lives, f.frame_index, tag);
  const double dx1 = dx + u * (expiry - f.now);
  // The distance of [lo, hi] from 0; its sign when 0 is irrelevant (it is squared).
  const double lo = dx1 < dx ? dx1 : dx, hi = dx1 > dx ? dx1 : dx;
  const double m0 = -hi > lo ? -hi : lo;
  const double mx = m0 > 0.0 ? m0 : 0.0;
  return mx * mx + dy * dy + dz * dz < f.range2;
}

template <bool Sheared>
inline bool in_range(const ListFrame& f, const ListCentre* cs, const std::uint8_t* tags, std::uint32_t j) noexcept {
  if constexpr (Sheared)
    return in_range_sheared(f, cs[j], tags[j]);
  else
    return in_range_still(f, cs[j]);
}
}  // namespace detail

namespace detail {
#if defined(__SSE2__)
// The candidates' centres (and, sheared, list expiries) in lanes: the (y, z) float pairs are
// one 8-byte load each (memcpy: no aliasing question), interleaved and widened exactly.
template <class S>
struct CentreLanes;

template <>
struct CentreLanes<simd::Sse2> {
  static void load(const ListCentre* cs, const std::uint32_t* c, __m128d& xr, __m128d& y, __m128d& z) noexcept {
    const ListCentre& b0 = cs[c[0]];
    const ListCentre& b1 = cs[c[1]];
    double w0, w1;
    std::memcpy(&w0, &b0.y, sizeof w0);
    std::memcpy(&w1, &b1.y, sizeof w1);
    const __m128 yyzz = _mm_unpacklo_ps(_mm_castpd_ps(_mm_load_sd(&w0)), _mm_castpd_ps(_mm_load_sd(&w1)));
    xr = _mm_set_pd(b1.xr, b0.xr);
    y = _mm_cvtps_pd(yyzz);
    z = _mm_cvtps_pd(_mm_movehl_ps(yyzz, yyzz));
  }
  static __m128d expiry(const double* e, const std::uint8_t* tags, const std::uint32_t* c) noexcept {
    return _mm_set_pd(e[tags[c[1]]], e[tags[c[0]]]);
  }
};
#endif
#if defined(__AVX2__)
template <>
struct CentreLanes<simd::Avx2> {
  static void load(const ListCentre* cs, const std::uint32_t* c, __m256d& xr, __m256d& y, __m256d& z) noexcept {
    const ListCentre& b0 = cs[c[0]];
    const ListCentre& b1 = cs[c[1]];
    const ListCentre& b2 = cs[c[2]];
    const ListCentre& b3 = cs[c[3]];
    double w[4];
    std::memcpy(&w[0], &b0.y, sizeof(double));
    std::memcpy(&w[1], &b1.y, sizeof(double));
    std::memcpy(&w[2], &b2.y, sizeof(double));
    std::memcpy(&w[3], &b3.y, sizeof(double));
    const __m128 a = _mm_unpacklo_ps(_mm_castpd_ps(_mm_load_sd(&w[0])), _mm_castpd_ps(_mm_load_sd(&w[1])));
    const __m128 b = _mm_unpacklo_ps(_mm_castpd_ps(_mm_load_sd(&w[2])), _mm_castpd_ps(_mm_load_sd(&w[3])));
    xr = _mm256_set_pd(b3.xr, b2.xr, b1.xr, b0.xr);
    y = _mm256_cvtps_pd(_mm_movelh_ps(a, b));  // y0 y1 y2 y3
    z = _mm256_cvtps_pd(_mm_movehl_ps(b, a));  // z0 z1 z2 z3
  }
  static __m256d expiry(const double* e, const std::uint8_t* tags, const std::uint32_t* c) noexcept {
    return _mm256_set_pd(e[tags[c[3]]], e[tags[c[2]]], e[tags[c[1]]], e[tags[c[0]]]);
  }
};
#endif
#if defined(__AVX512F__)
template <>
struct CentreLanes<simd::Avx512> {
  static void load(const ListCentre* cs, const std::uint32_t* c, __m512d& xr, __m512d& y, __m512d& z) noexcept {
    __m256d x0, y0, z0, x1, y1, z1;
    CentreLanes<simd::Avx2>::load(cs, c, x0, y0, z0);
    CentreLanes<simd::Avx2>::load(cs, c + 4, x1, y1, z1);
    xr = _mm512_insertf64x4(_mm512_castpd256_pd512(x0), x1, 1);
    y = _mm512_insertf64x4(_mm512_castpd256_pd512(y0), y1, 1);
    z = _mm512_insertf64x4(_mm512_castpd256_pd512(z0), z1, 1);
  }
  static __m512d expiry(const double* e, const std::uint8_t* tags, const std::uint32_t* c) noexcept {
    return _mm512_set_pd(e[tags[c[7]]], e[tags[c[6]]], e[tags[c[5]]], e[tags[c[4]]], e[tags[c[3]]], e[tags[c[2]]],
                         e[tags[c[1]]], e[tags[c[0]]]);
  }
};
#endif

#if defined(__SSE2__)
// The lane test of filter_candidates on S::kLanes candidates at a time from cand[k]; advances k,
// returns the new n. ZImage = false: no candidate within range lies across the z boundary (the
// caller's proof), so the z image is not looked for: a candidate with a nonzero image there is
// beyond the range in both forms, and the others see the same operations (up to the sign of a
// zero that is squared).
template <class S, bool Sheared, bool ZImage>
inline std::uint32_t filter_lanes(const ListFrame& f, const ListCentre* cs, const std::uint8_t* tags,
                                  const std::uint32_t* cand, std::size_t nc, std::uint32_t* out, std::size_t& k,
                                  std::uint32_t n) noexcept {
  using V = typename S::V;
  constexpr std::uint32_t kL = S::kLanes;
  const V magic = S::set1(6755399441055744.0), zero = S::set1(0.0);
  const V ax_ = S::set1(f.xr), ay_ = S::set1(f.y), az_ = S::set1(f.z);
  const V lx = S::set1(f.lx), ly = S::set1(f.ly), lz = S::set1(f.lz);
  const V ilx = S::set1(f.ilx), ily = S::set1(f.ily), ilz = S::set1(f.ilz);
  const V r2 = S::set1(f.range2);
  const V rate = S::set1(f.rate), d0 = S::set1(f.d0), now = S::set1(f.now);
  auto rnd = [&](V v) { return S::sub(S::add(v, magic), magic); };
  for (; k + kL <= nc; k += kL) {
    V bx, by, bz;
    CentreLanes<S>::load(cs, cand + k, bx, by, bz);
    V dx = S::sub(ax_, bx), dy = S::sub(ay_, by), dz = S::sub(az_, bz);
    V d2;
    if constexpr (Sheared) {
      V sz = zero;
      if constexpr (ZImage) {
        sz = rnd(S::mul(dz, ilz));
        dz = S::sub(dz, S::mul(sz, lz));
      }
      dy = S::sub(dy, S::mul(ly, rnd(S::mul(dy, ily))));
      const V u = S::mul(rate, dz);
      if constexpr (ZImage) dx = S::sub(dx, S::mul(sz, d0));
      dx = S::add(dx, S::mul(u, now));
      dx = S::sub(dx, S::mul(lx, rnd(S::mul(dx, ilx))));
      const V expiry = CentreLanes<S>::expiry(f.expiry_of_tag, tags, cand + k);
      const V dx1 = S::add(dx, S::mul(u, S::sub(expiry, now)));
      const V lo = S::min(dx, dx1), hi = S::max(dx, dx1);
      const V mx = S::max(S::max(lo, S::neg(hi)), zero);
      d2 = S::add(S::add(S::mul(mx, mx), S::mul(dy, dy)), S::mul(dz, dz));
    } else {
      dx = S::sub(dx, S::mul(lx, rnd(S::mul(dx, ilx))));
      dy = S::sub(dy, S::mul(ly, rnd(S::mul(dy, ily))));
      if constexpr (ZImage) dz = S::sub(dz, S::mul(lz, rnd(S::mul(dz, ilz))));
      d2 = S::add(S::add(S::mul(dx, dx), S::mul(dy, dy)), S::mul(dz, dz));
    }
    const std::uint32_t bits = S::bits(S::lt(d2, r2));
#if defined(__AVX512VL__)
    if constexpr (kL == 8) {
      const __m256i ids = _mm256_loadu_epi32(cand + k);
      _mm256_storeu_epi32(out + n, _mm256_maskz_compress_epi32(static_cast<__mmask8>(bits), ids));
      n += static_cast<std::uint32_t>(__builtin_popcount(bits));
      continue;
    }
    if constexpr (kL == 4) {
      // The kept ids compressed in a register and stored as one 16-byte word at out + n (<= k:
      // it overwrites only ids of this group, already read), instead of four dependent stores.
      const __m128i ids = _mm_loadu_epi32(cand + k);
      _mm_storeu_epi32(out + n, _mm_maskz_compress_epi32(static_cast<__mmask8>(bits), ids));
      n += static_cast<std::uint32_t>(__builtin_popcount(bits));
      continue;
    }
#endif
    for (std::uint32_t q = 0; q < kL; ++q) {
      out[n] = cand[k + q];
      n += (bits >> q) & 1u;
    }
  }
  return n;
}
#endif
}  // namespace detail

// Keeps the candidates cand[0, nc) within range (Sheared: over their list lives; see above),
// in their order, at out[0, n) and returns n. out may be cand (the kept never overtake the
// read). `tags` (the candidates' frame tags) is read only when Sheared. The rebuilt particle
// itself passes if it is a candidate: a rebuild queries the grid before the particle re-enters
// it (one test fewer per candidate).
template <bool Sheared>
inline std::uint32_t filter_candidates(const ListFrame& f, const ListCentre* cs, const std::uint8_t* tags,
                                       const std::uint32_t* cand, std::size_t nc, std::uint32_t* out) noexcept {
  std::uint32_t n = 0;
  std::size_t k = 0;
#if defined(__SSE2__)
  // The rebuilt centre lies in [-Lz/2, Lz/2], the others at most a skin (< range / 2) beyond it
  // (a sample wraps a particle that strayed through the boundary, and its centre moves to the
  // same image): a query farther than 1.5 ranges from both boundaries has no neighbour through
  // them (through a boundary |dz| >= Lz/2 - |z| - skin > range), and the z image is not looked
  // for (most rebuilds in a box 40 sigma tall).
  const double room = 0.5 * f.lz - 1e-3 - std::abs(f.z);  // compared squared: no root per rebuild
  // The v4 build tests eight candidates per instruction, then a group of four: unlike a list of
  // ~12 partners, ~80 candidates fill the wide lanes (+1% elastic and sheared at nu = 0.40,
  // benchmarks/LOG.md, session 17).
  if (room > 0.0 && room * room > 2.25 * f.range2) {
#if defined(__AVX512F__)
    n = detail::filter_lanes<simd::Avx512, Sheared, false>(f, cs, tags, cand, nc, out, k, n);
#endif
    n = detail::filter_lanes<simd::Best, Sheared, false>(f, cs, tags, cand, nc, out, k, n);
  } else {
#if defined(__AVX512F__)
    n = detail::filter_lanes<simd::Avx512, Sheared, true>(f, cs, tags, cand, nc, out, k, n);
#endif
    n = detail::filter_lanes<simd::Best, Sheared, true>(f, cs, tags, cand, nc, out, k, n);
  }
#endif
  for (; k < nc; ++k) {
    const std::uint32_t j = cand[k];
    out[n] = j;
    n += static_cast<std::uint32_t>(detail::in_range<Sheared>(f, cs, tags, j));
  }
  return n;
}

// The same without SIMD, one candidate at a time (the reference of the tests).
template <bool Sheared>
inline std::uint32_t filter_candidates_scalar(const ListFrame& f, const ListCentre* cs, const std::uint8_t* tags,
                                              const std::uint32_t* cand, std::size_t nc, std::uint32_t* out) noexcept {
  std::uint32_t n = 0;
  for (std::size_t k = 0; k < nc; ++k) {
    const std::uint32_t j = cand[k];
    if (detail::in_range<Sheared>(f, cs, tags, j)) out[n++] = j;
  }
  return n;
}

}  // namespace edmd
