#pragma once
// The hot kernel of the engine: collision times of one particle with a batch of neighbours.
//
// pair_time_unit (collision.hpp) with the minimum image of the shearing-periodic box, without
// branches: about half the neighbours recede, a coin toss for a branch predictor. Two lanes per
// instruction with SSE2 (the x86-64 baseline, no -march needed), four with AVX2 (the x86-64-v3 and
// x86-64-v4 builds, engine/CMakeLists.txt); elsewhere the same arithmetic one lane at a time. All perform
// the same IEEE operations in the same order on each lane (no FMA: -ffp-contract=off), so they
// give the same bits. (An AVX version behind a run-time dispatch per call measured 15-25% slower
// per collision on the Intel machine and was dropped; the v3/v4 build is chosen once, at start-up.)
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "edmd/collision.hpp"
#include "edmd/neighbour_list.hpp"
#include "edmd/particle.hpp"
#include "edmd/simd.hpp"


namespace edmd {

// Everything the pair kernel needs about particle i and the box.
struct KernelFrame {
  double x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
  double lx = 0, ly = 0, lz = 0, ilx = 0, ily = 0, ilz = 0;
  double delta = 0, v = 0;  // Lees–Edwards offset (unwrapped) and image velocity; 0 unsheared
  double sigma = 1.0, g = 0.0;  // Grow kernels only: current diameter and its growth rate
};


// Pads X..VZ from m up to a multiple of `lanes` with copies of the last partner.
inline void pad_partners(std::uint32_t m, std::uint32_t lanes, double* X, double* Y, double* Z, double* VX, double* VY,
                         double* VZ) noexcept {
  for (std::uint32_t k = m; k < ((m + lanes - 1) / lanes) * lanes; ++k) {
    X[k] = X[m - 1];
    Y[k] = Y[m - 1];
    Z[k] = Z[m - 1];
    VX[k] = VX[m - 1];
    VY[k] = VY[m - 1];
    VZ[k] = VZ[m - 1];
  }
}

// Collision times of i with m partners (positions at the current time, SoA), relative to now:
// pair_time_unit with the minimum image of the shearing-periodic box, without branches (about
// half the partners recede: a coin toss for a branch predictor). S: the lane operations (2, 4
// or 8 lanes); the scalar version below is the same arithmetic in the same order, so all give
// the same bits. Lanes past m are computed on padding (copies of the last partner, written here:
// the arrays need room for m rounded up to a multiple of S::kLanes) and ignored by the caller.
// ZImage = false: no partner lies through the z boundary (the caller's proof: every
// |z - Z[k]| < Lz/2), so its image is not looked for; with a zero image both forms perform the
// same operations on the same values (up to the sign of a zero, which no result depends on).
// Grow = true: pair_time (collision.hpp) of spheres of diameter f.sigma growing at f.g (the
// Lubachevsky–Stillinger compression) instead of pair_time_unit: every branch of pair_time is
// computed and the same one selected, with the same operations, so again the same bits.
template <class S, bool ZImage = true, bool Grow = false>
// cppcheck-suppress constParameter ; the padding lanes of X..VZ are written
inline void pair_times_lanes(std::uint32_t m, double* X, double* Y, double* Z, double* VX, double* VY, double* VZ,
                             double* T, const KernelFrame& f) noexcept {
  using V = typename S::V;
  pad_partners(m, S::kLanes, X, Y, Z, VX, VY, VZ);
  const V magic = S::set1(6755399441055744.0), zero = S::set1(0.0), one = S::set1(1.0), never = S::set1(kNever);
  const V xi = S::set1(f.x), yi = S::set1(f.y), zi = S::set1(f.z);
  const V vxi = S::set1(f.vx), vyi = S::set1(f.vy), vzi = S::set1(f.vz);
  const V lx = S::set1(f.lx), ly = S::set1(f.ly), lz = S::set1(f.lz);
  const V ilx = S::set1(f.ilx), ily = S::set1(f.ily), ilz = S::set1(f.ilz);
  const V dl = S::set1(f.delta), vl = S::set1(f.v);
  const V sg = S::set1(f.sigma * f.g), s2 = S::set1(f.sigma * f.sigma), g2 = S::set1(f.g * f.g);  // Grow only
  auto rnd = [&](V v) { return S::sub(S::add(v, magic), magic); };
  for (std::uint32_t k = 0; k < m; k += S::kLanes) {
    V dx = S::sub(xi, S::load(X + k));
    V dy = S::sub(yi, S::load(Y + k));
    V dz = S::sub(zi, S::load(Z + k));
    V dvx = S::sub(vxi, S::load(VX + k));
    const V dvy = S::sub(vyi, S::load(VY + k));
    const V dvz = S::sub(vzi, S::load(VZ + k));
    if constexpr (ZImage) {
      const V sz = rnd(S::mul(dz, ilz));
      dz = S::sub(dz, S::mul(sz, lz));
      dx = S::sub(dx, S::mul(sz, dl));
      dvx = S::sub(dvx, S::mul(sz, vl));
    }
    dx = S::sub(dx, S::mul(lx, rnd(S::mul(dx, ilx))));
    dy = S::sub(dy, S::mul(ly, rnd(S::mul(dy, ily))));
    if constexpr (Grow) {
      const V b = S::add(S::add(S::mul(dx, dvx), S::mul(dy, dvy)), S::mul(dz, dvz));
      const V bb = S::sub(b, sg);
      const V aa = S::sub(S::add(S::add(S::mul(dvx, dvx), S::mul(dvy, dvy)), S::mul(dvz, dvz)), g2);
      const V cc = S::sub(S::add(S::add(S::mul(dx, dx), S::mul(dy, dy)), S::mul(dz, dz)), s2);
      const V disc = S::sub(S::mul(bb, bb), S::mul(aa, cc));
      const V sq = S::sqrt(S::max(disc, zero));
      const V nb = S::neg(bb);
      const auto real = S::ge(disc, zero);
      // In contact: 0 if approaching, else the later root (or the vertex if none).
      const V later = S::select(real, S::div(S::sub(nb, sq), aa), S::div(nb, aa));
      const V contact = S::select(S::lt(bb, zero), zero, later);
      const V apart = S::select(real, S::div(cc, S::add(nb, sq)), never);
      const V t = S::select(S::le(cc, zero), contact, apart);
      S::store(T + k, S::select(S::both(S::ge(bb, zero), S::ge(aa, zero)), never, t));
    } else {
      const V bb = S::add(S::add(S::mul(dx, dvx), S::mul(dy, dvy)), S::mul(dz, dvz));
      const V cc = S::sub(S::add(S::add(S::mul(dx, dx), S::mul(dy, dy)), S::mul(dz, dz)), one);
      const V aa = S::add(S::add(S::mul(dvx, dvx), S::mul(dvy, dvy)), S::mul(dvz, dvz));
      const V disc = S::sub(S::mul(bb, bb), S::mul(aa, cc));
      const V tt = S::div(cc, S::add(S::neg(bb), S::sqrt(S::max(disc, zero))));
      const auto touch = S::le(cc, zero);
      const V r = S::select(touch, zero, tt);  // 0 when touching
      const auto valid = S::both(S::lt(bb, zero), S::either(touch, S::ge(disc, zero)));
      S::store(T + k, S::select(valid, r, never));
    }
  }
}

template <bool ZImage = true, bool Grow = false>
inline void pair_times_scalar(std::uint32_t m, const double* X, const double* Y, const double* Z, const double* VX,
                              const double* VY, const double* VZ, double* T, const KernelFrame& f) noexcept {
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
    if constexpr (Grow) {
      T[k] = pair_time(dx, dy, dz, dvx, dvy, dvz, f.sigma, f.g);
    } else {
      const double bb = dx * dvx + dy * dvy + dz * dvz;
      const double cc = dx * dx + dy * dy + dz * dz - 1.0;
      const double aa = dvx * dvx + dvy * dvy + dvz * dvz;
      const double disc = bb * bb - aa * cc;
      const double tt = cc / (-bb + std::sqrt(std::max(disc, 0.0)));
      const double r = cc <= 0.0 ? 0.0 : tt;
      const double never = kNever;
      T[k] = bb < 0.0 && (cc <= 0.0 || disc >= 0.0) ? r : never;
    }
  }
}

// The smallest of T[0, m) and the first index holding it (m <= 32, padded as above), without a
// data-dependent exit (which would mispredict): a bit mask of the equal lanes, lowest set bit.
template <class S>
inline double first_min_lanes(const double* T, std::uint32_t m, std::uint32_t& at) noexcept {
  auto mn = S::load(T);
  for (std::uint32_t k = S::kLanes; k < m; k += S::kLanes) mn = S::min(mn, S::load(T + k));
  const double t = S::smallest(mn);
  const auto b = S::set1(t);
  std::uint32_t bits = 0;
  for (std::uint32_t k = 0; k < m; k += S::kLanes) bits |= S::bits(S::eq(S::load(T + k), b)) << k;
  at = static_cast<std::uint32_t>(__builtin_ctz(bits));
  return t;
}

inline double first_min_scalar(const double* T, std::uint32_t m, std::uint32_t& at) noexcept {
  double t = T[0];
  at = 0;
  for (std::uint32_t k = 1; k < m; ++k)
    if (T[k] < t) {
      t = T[k];
      at = k;
    }
  return t;
}

// The build's kernel: the widest lanes it has, else scalar.
inline constexpr std::uint32_t kPairLanes =
#if defined(__SSE2__)
    simd::Best::kLanes;
#else
    1;
#endif

template <bool ZImage = true, bool Grow = false>
// cppcheck-suppress constParameter ; the padding lanes of X..VZ are written
inline void pair_times_unit(std::uint32_t m, double* X, double* Y, double* Z, double* VX, double* VY, double* VZ,
                            double* T, const KernelFrame& f) noexcept {
#if defined(__SSE2__)
  pair_times_lanes<simd::Best, ZImage, Grow>(m, X, Y, Z, VX, VY, VZ, T, f);
#else
  pair_times_scalar<ZImage, Grow>(m, X, Y, Z, VX, VY, VZ, T, f);
#endif
}

inline double first_min(const double* T, std::uint32_t m, std::uint32_t& at) noexcept {
#if defined(__SSE2__)
  return first_min_lanes<simd::Best>(T, m, at);
#else
  return first_min_scalar(T, m, at);
#endif
}

// Partners 0 .. m-1 (1 <= m, arrays of capacity >= m rounded up to a multiple of kPairLanes):
// the earliest time and the first index holding it (kNever if none meets). ZImage as for
// pair_times_lanes.
template <bool ZImage = true, bool Grow = false>
inline double earliest_pair(std::uint32_t m, double* X, double* Y, double* Z, double* VX, double* VY, double* VZ,
                            double* T, const KernelFrame& f, std::uint32_t& at) noexcept {
  pair_times_unit<ZImage, Grow>(m, X, Y, Z, VX, VY, VZ, T, f);
  return first_min(T, m, at);
}

}  // namespace edmd
