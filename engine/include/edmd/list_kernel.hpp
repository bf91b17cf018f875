#pragma once
// The exact range test of a neighbour-list rebuild: which of the grid's candidate centres come
// within the list range of the rebuilt particle's centre (see neighbour_list.hpp).
//
// A rebuild examines ~80 candidates and keeps ~13; whether a candidate is kept is a coin toss for
// a branch predictor, and under shear the closest approach along x over the candidate's list life
// is one more coin toss (does dx change sign?). So the test is branch free and two candidates
// per SSE2 instruction (the x86-64 baseline); the scalar version performs the same IEEE
// operations in the same order on each lane and gives the same bits (tests/neighbour_list_test).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "edmd/neighbour_list.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
// The SSE2 test of filter_candidates on pairs of candidates from cand[k]; advances k, returns the
// new n. ZImage = false: no candidate within range lies across the z boundary (the caller's
// proof), so the z image is not looked for: a candidate with a nonzero image there is beyond the
// range in both forms, and the others see the same operations (up to the sign of a zero that is
// squared).
template <bool Sheared, bool ZImage>
inline std::uint32_t filter_pairs(const ListFrame& f, const ListCentre* cs, const std::uint8_t* tags,
                                  const std::uint32_t* cand, std::size_t nc, std::uint32_t* out, std::size_t& k,
                                  std::uint32_t n) noexcept {
  const __m128d magic = _mm_set1_pd(6755399441055744.0), zero = _mm_setzero_pd();
  const __m128d sign = _mm_set1_pd(-0.0);
  const __m128d ax_ = _mm_set1_pd(f.xr), ay_ = _mm_set1_pd(f.y), az_ = _mm_set1_pd(f.z);
  const __m128d lx = _mm_set1_pd(f.lx), ly = _mm_set1_pd(f.ly), lz = _mm_set1_pd(f.lz);
  const __m128d ilx = _mm_set1_pd(f.ilx), ily = _mm_set1_pd(f.ily), ilz = _mm_set1_pd(f.ilz);
  const __m128d r2 = _mm_set1_pd(f.range2);
  const __m128d rate = _mm_set1_pd(f.rate), d0 = _mm_set1_pd(f.d0), now = _mm_set1_pd(f.now);
  auto rnd = [&](__m128d v) { return _mm_sub_pd(_mm_add_pd(v, magic), magic); };
  for (; k + 2 <= nc; k += 2) {
    const std::uint32_t j0 = cand[k], j1 = cand[k + 1];
    const ListCentre& b0 = cs[j0];
    const ListCentre& b1 = cs[j1];
    // y, z of both: the two float pairs interleaved, widened exactly.
    double w0, w1;  // one 8-byte load each (memcpy: no aliasing question)
    std::memcpy(&w0, &b0.y, sizeof w0);
    std::memcpy(&w1, &b1.y, sizeof w1);
    const __m128 yz0 = _mm_castpd_ps(_mm_load_sd(&w0));
    const __m128 yz1 = _mm_castpd_ps(_mm_load_sd(&w1));
    const __m128 yyzz = _mm_unpacklo_ps(yz0, yz1);  // y0 y1 z0 z1
    __m128d dx = _mm_sub_pd(ax_, _mm_set_pd(b1.xr, b0.xr));
    __m128d dy = _mm_sub_pd(ay_, _mm_cvtps_pd(yyzz));
    __m128d dz = _mm_sub_pd(az_, _mm_cvtps_pd(_mm_movehl_ps(yyzz, yyzz)));
    __m128d d2;
    if constexpr (Sheared) {
      __m128d sz = zero;
      if constexpr (ZImage) {
        sz = rnd(_mm_mul_pd(dz, ilz));
        dz = _mm_sub_pd(dz, _mm_mul_pd(sz, lz));
      }
      dy = _mm_sub_pd(dy, _mm_mul_pd(ly, rnd(_mm_mul_pd(dy, ily))));
      const __m128d u = _mm_mul_pd(rate, dz);
      if constexpr (ZImage) dx = _mm_sub_pd(dx, _mm_mul_pd(sz, d0));
      dx = _mm_add_pd(dx, _mm_mul_pd(u, now));
      dx = _mm_sub_pd(dx, _mm_mul_pd(lx, rnd(_mm_mul_pd(dx, ilx))));
      const __m128d expiry = _mm_set_pd(f.expiry_of_tag[tags[j1]], f.expiry_of_tag[tags[j0]]);
      const __m128d dx1 = _mm_add_pd(dx, _mm_mul_pd(u, _mm_sub_pd(expiry, now)));
      const __m128d lo = _mm_min_pd(dx, dx1), hi = _mm_max_pd(dx, dx1);
      const __m128d mx = _mm_max_pd(_mm_max_pd(lo, _mm_xor_pd(hi, sign)), zero);
      d2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(mx, mx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
    } else {
      dx = _mm_sub_pd(dx, _mm_mul_pd(lx, rnd(_mm_mul_pd(dx, ilx))));
      dy = _mm_sub_pd(dy, _mm_mul_pd(ly, rnd(_mm_mul_pd(dy, ily))));
      if constexpr (ZImage) dz = _mm_sub_pd(dz, _mm_mul_pd(lz, rnd(_mm_mul_pd(dz, ilz))));
      d2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
    }
    const auto bits = static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmplt_pd(d2, r2)));
    out[n] = j0;
    n += bits & 1u;
    out[n] = j1;
    n += bits >> 1;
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
  if (room > 0.0 && room * room > 2.25 * f.range2)
    n = detail::filter_pairs<Sheared, false>(f, cs, tags, cand, nc, out, k, n);
  else
    n = detail::filter_pairs<Sheared, true>(f, cs, tags, cand, nc, out, k, n);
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
