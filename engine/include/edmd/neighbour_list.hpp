#pragma once
// Neighbour lists with per-particle shells (Smallenburg 2022, after Donev et al. 2005), made
// Lees–Edwards aware by letting the shells move with the mean flow.
//
// Every particle i owns a shell centre c_i, its position when its list was last built, which
// from then on moves with the affine flow u = gammadot z x (lab x of the centre at time s:
// xr + gammadot z s). The Lees–Edwards image of a point moving with the affine flow moves with
// the affine flow at the image height, so centre separations, across the sheared boundary too,
// change only by gammadot dz (s - s0) along x. The list of i holds every j whose centre comes
// within R = 1 + 2 skin of c_i before either list is rebuilt next; i is rebuilt when it moves
// `skin` away from its centre (shell exit) or, under shear, when its list expires. While both
// stay inside their shells, a pair not in each other's lists is at least R - 2 skin = sigma apart:
// it cannot collide. The lists are symmetric: a rebuild of i updates the lists of i's old and
// new neighbours.
//
// Shell centres are binned in a grid in the sheared frame (the frame moving with the affine
// flow, fixed at the frame time T_F): a centre's sheared coordinate X = x_c(T_F) is constant
// while the centre lives, the Lees–Edwards image in this frame is a fixed shift by delta(T_F),
// and only re-basing the frame (a system event every few tenths of a strain unit) re-bins
// everything. A query visits the cells that can hold a centre within reach at some time of the
// list's validity window.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "edmd/lees_edwards.hpp"
#include "edmd/particle.hpp"

#if defined(__AVX512F__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edmd {

namespace ckpt {
class Writer;
class Reader;
}  // namespace ckpt


// Shell exit: the time at which a particle at offset e from its shell centre, moving at w
// relative to the centre, first reaches distance `skin` from it (the positive root of
// |e + w s|^2 = skin^2, s = t - now). `now` if it is on or outside the shell already (round-off
// after a rebuild or a Lees-Edwards wrap: rebuild at once), kNever if it does not move relative
// to the centre. Under shear the centre moves with the affine flow, so w = v - gammadot z_c x.
inline __attribute__((always_inline)) double shell_exit_time(double now, double ex, double ey, double ez, double wx,
                                                             double wy, double wz, double skin) noexcept {
  const double ww = wx * wx + wy * wy + wz * wz, bw = ex * wx + ey * wy + ez * wz;
  const double cc = ex * ex + ey * ey + ez * ez - skin * skin;
  double t = kNever;
  if (cc >= 0.0) {
    t = now;
  } else if (ww > 0.0) {
    // The positive root of ww s^2 + 2 bw s + cc = 0 (cc < 0), in the form without cancellation
    // for either sign of bw; the choice is a coin toss, so it is made by selects, not a branch.
    const double sq = std::sqrt(bw * bw - ww * cc);
    const bool out = bw > 0.0;
    const double num = out ? -cc : sq - bw, den = out ? bw + sq : ww;
    t = now + num / den;
  }
  return t;
}

// Round to the nearest integer (ties to even) for |v| < 2^51 with two additions: exact, branch
// free, vectorisable and independent of SSE4.1 (the portable x86-64 baseline has no roundsd).
inline double round_nearest(double v) noexcept {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52
  return (v + kMagic) - kMagic;
}

// 64-byte aligned array of trivially copyable values.
template <class T>
class AlignedArray {
 public:
  AlignedArray() = default;
  explicit AlignedArray(std::size_t n) { assign(n, T{}); }
  void assign(std::size_t n, const T& v) {
    ptr_.reset(n ? static_cast<T*>(::operator new[](n * sizeof(T), std::align_val_t(64))) : nullptr);
    n_ = n;
    for (std::size_t k = 0; k < n; ++k) ptr_[k] = v;
  }
  T* data() noexcept { return ptr_.get(); }
  const T* data() const noexcept { return ptr_.get(); }
  T& operator[](std::size_t k) noexcept { return ptr_[k]; }
  const T& operator[](std::size_t k) const noexcept { return ptr_[k]; }
  std::size_t size() const noexcept { return n_; }
  void swap(AlignedArray& o) noexcept {
    ptr_.swap(o.ptr_);
    std::swap(n_, o.n_);
  }

 private:
  struct Free {
    void operator()(T* p) const noexcept { ::operator delete[](p, std::align_val_t(64)); }
  };
  std::unique_ptr<T[], Free> ptr_;
  std::size_t n_ = 0;
};

// Symmetric neighbour lists, one contiguous block per particle in a pool: word 0 holds the count
// (low 16 bits) and the capacity (high 16 bits), the neighbours follow. Blocks come in sizes of
// 2, 4, 6, ... words; a list that outgrows its block moves to the next size (freed blocks are
// reused by size), a rebuilt list picks the size that fits it with a spare entry. Memory follows
// the actual list lengths instead of the longest one.
class NeighbourTable {
 public:
  void reset(std::size_t n);
  // Empty lists laid out afresh, particle i with room for about expect[i] neighbours.
  void layout(const std::vector<std::uint32_t>& expect);
  std::uint32_t count(std::uint32_t i) const noexcept { return pool_[head_[i]] & 0xFFFFu; }
  // Count in word 0, neighbours from word 1: valid until the next push.
  const std::uint32_t* block(std::uint32_t i) const noexcept { return &pool_[head_[i]]; }
  // Start loading the block of i (large N: the block is a cache miss behind another).
  void prefetch_head(std::uint32_t i) const noexcept { __builtin_prefetch(&head_[i]); }
  // Both lines of a typical block: a list of ~13 (ν = 0.40) in a block of up to 16 words at any
  // 8-byte offset nearly always straddles two (the pool's padding keeps b + 15 inside it).
  void prefetch_block(std::uint32_t i) const noexcept {
    const std::uint32_t* b = &pool_[head_[i]];
    __builtin_prefetch(b);
    __builtin_prefetch(b + 15);
  }
  void push(std::uint32_t i, std::uint32_t j) {
    std::uint32_t h = pool_[head_[i]];
    if ((h & 0xFFFFu) == (h >> 16)) h = move(i, (h >> 16) + kStep);
    std::uint32_t* b = &pool_[head_[i]];
    b[1 + (h & 0xFFFFu)] = j;
    b[0] = h + 1;
  }
  // Remove j from the list of i (swap with the last entry). No-op if j is absent. Where j sits
  // is a coin toss: the search has a fixed trip count for lists of up to 16 (the pool is padded
  // so that reading 16 entries past any block start is safe).
  void remove(std::uint32_t i, std::uint32_t j) noexcept {
    std::uint32_t* b = &pool_[head_[i]];
    const std::uint32_t n = b[0] & 0xFFFFu;
    std::uint32_t k;
    if (n <= 16) {
      std::uint32_t bits = 0;
#if defined(__SSE2__)
      // Four entries per compare (the scalar form took four instructions per entry).
      const __m128i key = _mm_set1_epi32(static_cast<int>(j));
      for (std::uint32_t q = 0; q < 16; q += 4) {
        __m128i e;
        std::memcpy(&e, b + 1 + q, sizeof e);  // an unaligned load
        bits |= static_cast<std::uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(e, key)))) << q;
      }
#else
      for (std::uint32_t q = 0; q < 16; ++q) bits |= static_cast<std::uint32_t>(b[1 + q] == j) << q;
#endif
      bits &= (1u << n) - 1u;
      if (bits == 0) return;
      k = 1 + static_cast<std::uint32_t>(__builtin_ctz(bits));
    } else {
      for (k = 1; k <= n && b[k] != j; ++k) {
      }
      if (k > n) return;
    }
    b[k] = b[n];
    b[0] -= 1;
  }
  // Empty the list of i, in a block with room for at least `expect` neighbours.
  void clear(std::uint32_t i, std::uint32_t expect = 0);
  std::uint32_t capacity(std::uint32_t i) const noexcept { return pool_[head_[i]] >> 16; }
  // Free blocks exceed 1/kSlack of the pool: call compact() at a point where no block pointer is
  // held.
  bool fragmented() const noexcept { return pool_.size() - kPad - live_ > pool_.size() / kSlack + 64; }
  // Close the gaps of the free blocks in place (contents and order kept; a block with more than
  // two spare entries shrinks to two). Allocates only if the pool lacks room to grow to the
  // next compaction.
  void compact();
  std::uint32_t max_capacity() const noexcept;
  std::size_t size() const noexcept { return head_.size(); }
  // New particle k is old particle from[k] (inv its inverse): lists change owners and entries are
  // renamed, in place and in their order (the blocks stay where they are).
  void relabel(const std::vector<std::uint32_t>& from, const std::vector<std::uint32_t>& inv);
  // Checkpoints: the exact layout (blocks, free lists), so that later allocations land where
  // they would have.
  void save(ckpt::Writer& w, const std::string& prefix) const;
  void load(const ckpt::Reader& r, const std::string& prefix, std::size_t n);
  std::size_t memory_bytes() const noexcept {
    std::size_t b = pool_.capacity() * sizeof(std::uint32_t) + head_.capacity() * sizeof(std::uint32_t);
    for (const auto& f : free_) b += f.capacity() * sizeof(std::uint32_t);
    return b;
  }

 private:
  // Move the list of i into a block of capacity cap (words cap + 1, a multiple of kStep);
  // returns the new header.
  std::uint32_t move(std::uint32_t i, std::uint32_t cap);
  std::uint32_t allocate(std::uint32_t cap);
  // pool_'s contents into fresh storage of this capacity (huge pages advised before the first touch).
  void repool(std::size_t capacity);
  // Blocks grow in steps of kStep words; a fresh list gets one spare entry.
  static constexpr std::uint32_t kStep = 2;
  static constexpr std::size_t kPad = 17;
  // Slack allowed in the pool (free blocks; room reserved when it grows) as a fraction 1/kSlack:
  // the lists are ~40% of the engine's memory, and 1/16 each let them take ~6 bytes per particle
  // more than they hold (the budget is 200 bytes per particle); at 1/32 a compaction (in place,
  // O(pool)) comes every ~600 collisions at N ~ 6000 and takes ~3% of the run (perf, 2026-12-21).
  static constexpr std::size_t kSlack = 32;
  // Capacities a block may have: at least one entry (compact() parks the owner in word 1), at
  // most 65533 (count and capacity share the 32-bit header, and all ones marks a free block).
  static constexpr std::uint32_t kMaxCapacity = 0xFFFDu;
  static bool valid_capacity(std::uint32_t cap) noexcept { return cap >= 1 && cap <= kMaxCapacity; }
  static std::uint32_t room(std::uint32_t expect) noexcept {
    return ((expect + 2 + kStep - 1) / kStep) * kStep - 1;
  }
  static std::uint32_t size_class(std::uint32_t cap) noexcept { return (cap + 1) / kStep - 1; }
  void release(std::uint32_t at) noexcept;
  std::vector<std::uint32_t> pool_;
  std::vector<std::uint32_t> head_;                // word offset of each particle's block
  std::size_t live_ = 0;                           // words in blocks in use
  std::vector<std::vector<std::uint32_t>> free_;   // free blocks by size class
};

// Cell grid over shell centres in the sheared frame. Each cell is a block (count, link, then 2, 6
// or 14 ids: 16, 32 or 64 bytes, sized to the expected occupancy) with overflow blocks chained
// from a pool: a query reads the ids of a cell from one place instead of chasing a linked list
// through memory.
class CentreGrid {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  CentreGrid() = default;
  // Cells of edges >= width (at least one per edge) over the box; n particles (sets the block
  // size from the mean occupancy).
  void reset(const Box& box, const std::array<double, 3>& width, std::size_t n);
  std::uint32_t per_block() const noexcept { return per_; }
  // Checkpoints: cell chains and free blocks exactly (the dimensions come from reset()).
  void save(ckpt::Writer& w, const std::string& prefix) const;
  void load(const ckpt::Reader& r, const std::string& prefix);

  const std::array<int, 3>& dims() const noexcept { return n_; }
  const std::array<double, 3>& width() const noexcept { return w_; }
  std::size_t ncells() const noexcept { return ncells_; }
  // Cell of a point in canonical sheared coordinates: X in [0, Lx), Y in [0, Ly),
  // Z in [-Lz/2, Lz/2) (clamped against round-off).
  std::uint32_t cell_of(double x, double y, double z) const noexcept;

  void clear() noexcept;
  // Member i becomes inv[i] in every cell, in place and in order.
  void relabel(const std::vector<std::uint32_t>& inv) noexcept;
  void insert(std::uint32_t c, std::uint32_t i);
  void remove(std::uint32_t c, std::uint32_t i) noexcept;
  std::uint32_t count(std::uint32_t c) const noexcept { return b_[static_cast<std::size_t>(c) * words_]; }
  // Appends the members of cell c at out (room for count + 2 per_block() needed); returns the
  // count. Per is per_block() as a constant (query() dispatches on it). With 2-id blocks the
  // first two are copied without looking at the count, which is a coin toss there (1.3-1.8 per
  // cell: 15% of the cells overflow into a second block); a cell without a chain links to block
  // 0, whose copy lands beyond the count. Larger blocks rarely overflow (6 ids at a mean of
  // ~3.1), so their second block is copied only when used: a predicted branch, +0.7% elastic
  // nu = 0.40 (2026-12-21, simultaneous pairs). Only chains of three or more blocks loop.
  template <std::uint32_t Per>
  std::uint32_t copy_members(std::uint32_t c, std::uint32_t* out) const noexcept {
    constexpr std::size_t kWords = Per + 2;
    const std::uint32_t* b = &b_[static_cast<std::size_t>(c) * kWords];
    const std::uint32_t n = b[0];
    const std::uint32_t* b2 = &b_[static_cast<std::size_t>(b[1]) * kWords];
    for (std::uint32_t q = 0; q < Per; ++q) out[q] = b[2 + q];
    if (Per <= 2 || n > Per)
      for (std::uint32_t q = 0; q < Per; ++q) out[Per + q] = b2[2 + q];
    if (n > 2 * Per) [[unlikely]] {
      std::uint32_t left = n - 2 * Per;
      out += std::size_t{2} * Per;
      for (;;) {
        b2 = &b_[static_cast<std::size_t>(b2[1]) * kWords];
        for (std::uint32_t q = 0; q < Per; ++q) out[q] = b2[2 + q];
        if (left <= Per) break;
        left -= Per;
        out += Per;
      }
    }
    return n;
  }
  // Calls f(j) for the members of cell c.
  template <class F>
  void for_each_member(std::uint32_t c, F&& f) const {
    const std::uint32_t* b = &b_[static_cast<std::size_t>(c) * words_];
    std::uint32_t left = b[0];
    for (;;) {
      const std::uint32_t k = left < per_ ? left : per_;
      for (std::uint32_t q = 0; q < k; ++q) f(b[2 + q]);
      if (left <= per_) return;
      left -= per_;
      b = &b_[static_cast<std::size_t>(b[1]) * words_];
    }
  }

  // Query geometry: centre (x, y, z) in canonical sheared coordinates at the frame time; reach r;
  // `shift` = delta(T_F) mod Lx (the image above is displaced by +shift in X); `rate` = gammadot;
  // [u0, u1] = the validity window measured from the frame time. A centre j is wanted when
  // |dX + rate dZ u|^2 + dY^2 + dZ^2 < r^2 for some u in [u0, u1] (d = query - j's image).
  struct Query {
    double x, y, z, r, shift, rate, u0, u1;
  };
  // Appends to out[0 ..) every centre in a cell that may hold a wanted centre (a superset) and
  // returns their number; out grows as needed. Visits no cell twice unless small() (some edge
  // of the reach wraps the box): then the caller must drop duplicates.
  std::size_t query(const Query& q, std::vector<std::uint32_t>& out) const {
    switch (per_) {
      case 2: return query_impl<2, true>(q, out);
      case 6: return query_impl<6, true>(q, out);
      default: return query_impl<14, true>(q, out);
    }
  }
  // The same, cell by cell (the portable build's code): the reference of the tests, which
  // require the same ids in the same order.
  std::size_t query_cell_by_cell(const Query& q, std::vector<std::uint32_t>& out) const {
    switch (per_) {
      case 2: return query_impl<2, false>(q, out);
      case 6: return query_impl<6, false>(q, out);
      default: return query_impl<14, false>(q, out);
    }
  }
  bool small() const noexcept { return small_; }
  // Start loading cell c and its 26 neighbours (nine rows of three): the cells a list rebuilt
  // near c will remove its particle from and query (large N; a hint only).
  void prefetch_near(std::uint32_t c) const noexcept {
    const int nx = n_[0], ny = n_[1], nz = n_[2];
    const int ix = static_cast<int>(c % static_cast<std::uint32_t>(nx));
    const int iy = static_cast<int>((c / static_cast<std::uint32_t>(nx)) % static_cast<std::uint32_t>(ny));
    const int iz = static_cast<int>(c / static_cast<std::uint32_t>(nx * ny));
    const int x0 = wrap(ix - 1, nx), x1 = wrap(ix + 1, nx);
    for (int dz = -1; dz <= 1; ++dz) {
      const int plane = nx * ny * wrap(iz + dz, nz);
      for (int dy = -1; dy <= 1; ++dy) {
        const int row = plane + nx * wrap(iy + dy, ny);
        __builtin_prefetch(&b_[static_cast<std::size_t>(row + x0) * words_]);
        __builtin_prefetch(&b_[static_cast<std::size_t>(row + x1) * words_]);
      }
    }
  }
  // Configure small() for queries of reach r.
  void set_reach(double r) noexcept;

  std::size_t memory_bytes() const noexcept {
    return b_.capacity() * sizeof(std::uint32_t) + free_.capacity() * sizeof(std::uint32_t);
  }

 private:
  template <std::uint32_t Per, bool Runs>
  std::size_t query_impl(const Query& q, std::vector<std::uint32_t>& out) const;
  // The members of one cell, or of k consecutive cells, appended at o + n (out grown as needed);
  // return the new n.
  template <std::uint32_t Per>
  std::size_t copy_cell(std::uint32_t cell, std::vector<std::uint32_t>& out, std::uint32_t*& o, std::size_t& cap,
                        std::size_t n) const;
#if defined(__AVX512F__)
  template <std::uint32_t Per>
  std::size_t copy_run(std::uint32_t cell, int k, std::vector<std::uint32_t>& out, std::uint32_t*& o,
                       std::size_t& cap, std::size_t n) const;
#endif
  // Periodic index without a division for the usual |i| < 2 n (a division per cell visited
  // costs more than the cell).
  static int wrap(int i, int n) noexcept {
    if (i >= n) {
      i -= n;
      if (i >= n) i %= n;
    } else if (i < 0) {
      i += n;
      if (i < 0) i = (i % n + n) % n;
    }
    return i;
  }
  // Word of slot k (0-based) of cell c's chain.
  std::uint32_t* slot(std::uint32_t c, std::uint32_t k) noexcept {
    std::size_t blk = c;
    while (k >= per_) {
      blk = b_[blk * words_ + 1];
      k -= per_;
    }
    return &b_[blk * words_ + 2 + k];
  }
  std::array<int, 3> n_{1, 1, 1};
  std::array<double, 3> w_{1, 1, 1}, inv_w_{1, 1, 1}, l_{1, 1, 1};
  double z0_ = 0.0;
  bool small_ = true;
  std::uint32_t ncells_ = 0;
  std::uint32_t words_ = 8, per_ = 6;  // words per block, ids per block (words - 2)
  std::vector<std::uint32_t> b_;     // blocks: cells first, then overflow blocks
  std::vector<std::uint32_t> free_;  // free overflow blocks
};

template <std::uint32_t Per, bool Runs>
std::size_t CentreGrid::query_impl(const Query& q, std::vector<std::uint32_t>& out) const {
  std::size_t n = 0;
  // A box of cells, not a sphere: with cells about as wide as the reach the spherical cut
  // saves almost no cells, and its square roots and floors per row cost more than it saves.
  // Only the columns move with the layer (the image shift across the sheared boundary and
  // the drift of the affine flow during the list's life).
  const int lz0 = static_cast<int>(std::floor((q.z - q.r - z0_) * inv_w_[2]));
  const int lz1 = static_cast<int>(std::floor((q.z + q.r - z0_) * inv_w_[2]));
  const int ly0 = static_cast<int>(std::floor((q.y - q.r) * inv_w_[1]));
  int ly1 = static_cast<int>(std::floor((q.y + q.r) * inv_w_[1]));
  if (ly1 - ly0 >= n_[1]) ly1 = ly0 + n_[1] - 1;  // every row once
  const int row0 = wrap(ly0, n_[1]);
  const int nrows = ly1 - ly0 + 1;
  // Locals: the stores of ids (uint32) may alias the int and uint32 members for the compiler,
  // which would reload them for every cell.
  const int nx = n_[0], ny = n_[1];
  std::uint32_t* o = out.data();
  std::size_t cap = out.size();
  for (int lz = lz0; lz <= lz1; ++lz) {
    const int layer = wrap(lz, n_[2]);
    const int m = (lz - layer) / n_[2];  // image index: +1 = the image above
    // dZ = z - Z_j over the layer (image coordinates), within the reach.
    const double zlo = z0_ + lz * w_[2], zhi = zlo + w_[2];
    const double dza = std::max(q.z - zhi, -q.r), dzb = std::min(q.z - zlo, q.r);
    // X_j(image) lies within r of x + rate dZ u for some dZ in [dza, dzb], u in [u0, u1].
    const double e1 = q.rate * dza * q.u0, e2 = q.rate * dza * q.u1, e3 = q.rate * dzb * q.u0,
                 e4 = q.rate * dzb * q.u1;
    const double mlo = std::min(std::min(e1, e2), std::min(e3, e4));
    const double mhi = std::max(std::max(e1, e2), std::max(e3, e4));
    const double xoff = q.x - m * q.shift;  // back from the image to canonical X_j
    const int lx0 = static_cast<int>(std::floor((xoff - q.r + mlo) * inv_w_[0]));
    int lx1 = static_cast<int>(std::floor((xoff + q.r + mhi) * inv_w_[0]));
    if (lx1 - lx0 >= n_[0]) lx1 = lx0 + n_[0] - 1;
    const int col0 = wrap(lx0, n_[0]), ncols = lx1 - lx0 + 1;
    const auto plane = static_cast<std::uint32_t>(nx * ny * layer);
    int row = row0;
    for (int r = 0; r < nrows; ++r) {
      const std::uint32_t base = plane + static_cast<std::uint32_t>(nx * row);
#if defined(__AVX512F__)
      if constexpr (Runs) {
        // A row's cells are consecutive blocks up to the box edge: at most two runs.
        const int first = std::min(ncols, nx - col0);
        n = copy_run<Per>(base + static_cast<std::uint32_t>(col0), first, out, o, cap, n);
        if (first < ncols) n = copy_run<Per>(base, ncols - first, out, o, cap, n);
      } else
#endif
      {
        int col = col0;
        for (int c = 0; c < ncols; ++c) {
          n = copy_cell<Per>(base + static_cast<std::uint32_t>(col), out, o, cap, n);
          if (++col == nx) col = 0;
        }
      }
      if (++row == ny) row = 0;
    }
  }
  return n;
}

template <std::uint32_t Per>
std::size_t CentreGrid::copy_cell(std::uint32_t cell, std::vector<std::uint32_t>& out, std::uint32_t*& o,
                                  std::size_t& cap, std::size_t n) const {
  constexpr std::size_t kRoom = std::size_t{2} * Per;  // what copy_members may write past the count
  if (n + count(cell) + kRoom > cap) [[unlikely]] {
    out.resize(2 * (n + count(cell) + kRoom));
    o = out.data();
    cap = out.size();
  }
  return n + copy_members<Per>(cell, o + n);
}

#if defined(__AVX512F__)
template <std::uint32_t Per>
std::size_t CentreGrid::copy_run(std::uint32_t cell, int k, std::vector<std::uint32_t>& out, std::uint32_t*& o,
                                 std::size_t& cap, std::size_t n) const {
  // The members of k consecutive cells in their order, as copy_members gives them, a register
  // of 16 words (16 / (Per + 2) blocks) at a time: the blocks' ids compressed into one store
  // instead of a count, a capacity test and Per + 2 copies per cell with a load of the link in
  // between (a sheared query visits ~58 cells of 2-id blocks). Per = 2: each cell's linked
  // block is loaded whole and its ids permuted into the lanes of the count and link, so cells
  // of up to 4 members take no branch (a gather instead measured 3-6% slower); a chunk with a
  // longer cell (chains of 3+ blocks, or any overflow for larger blocks: a few per cent) is
  // copied cell by cell.
  constexpr int kWords = static_cast<int>(Per) + 2, kCells = 16 / kWords;
  constexpr std::uint32_t kFull = Per == 2 ? 4u : Per;  // most members a chunk holds per cell
  static_assert(16 % kWords == 0);
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i head = _mm512_and_si512(lane, _mm512_set1_epi32(~(kWords - 1)));  // each lane's block start
  const __m512i slot = Per == 2 ? _mm512_and_si512(lane, _mm512_set1_epi32(3))
                                : _mm512_sub_epi32(_mm512_and_si512(lane, _mm512_set1_epi32(kWords - 1)),
                                                   _mm512_set1_epi32(2));  // lanes of count and link: huge
  const std::uint32_t* b = b_.data();
  while (k > 0) {
    const int m = std::min(k, kCells);
    const auto lm = static_cast<__mmask16>((1u << (kWords * m)) - 1u);
    const __m512i v = _mm512_maskz_loadu_epi32(lm, b + static_cast<std::size_t>(cell) * kWords);
    const __m512i cnt = _mm512_permutexvar_epi32(head, v);
    const __mmask16 over = _mm512_mask_cmpgt_epu32_mask(lm, cnt, _mm512_set1_epi32(static_cast<int>(kFull)));
    const __mmask16 valid = _mm512_mask_cmplt_epu32_mask(lm, slot, cnt);
    const auto total = static_cast<std::size_t>(__builtin_popcount(valid));
    // Cell by cell also where copy_cell would grow `out` (the same sizes as the portable build:
    // the engine's memory report is the same bits for both) or the 16-word store lacks room.
    if (over != 0 || n + std::max<std::size_t>(16, total + std::size_t{2} * Per) > cap) [[unlikely]] {
      for (int c = 0; c < m; ++c) n = copy_cell<Per>(cell + static_cast<std::uint32_t>(c), out, o, cap, n);
    } else {
      __m512i ids;
      if constexpr (Per == 2) {
        // Lanes 0, 1 of a cell: its block's ids (words 2, 3); lanes 2, 3: the linked block's,
        // loaded whole (a cell without a chain links to block 0) and merged in one permute.
        const std::uint32_t* c0 = b + static_cast<std::size_t>(cell) * kWords;
        __m512i w = _mm512_castsi128_si512(_mm_loadu_epi32(b + std::size_t{c0[1]} * kWords));
        if (m > 1) w = _mm512_inserti32x4(w, _mm_loadu_epi32(b + std::size_t{c0[5]} * kWords), 1);
        if (m > 2) w = _mm512_inserti32x4(w, _mm_loadu_epi32(b + std::size_t{c0[9]} * kWords), 2);
        if (m > 3) w = _mm512_inserti32x4(w, _mm_loadu_epi32(b + std::size_t{c0[13]} * kWords), 3);
        const __m512i pick = _mm512_set_epi32(31, 30, 15, 14, 27, 26, 11, 10, 23, 22, 7, 6, 19, 18, 3, 2);
        ids = _mm512_permutex2var_epi32(v, pick, w);
      } else {
        ids = v;
      }
      _mm512_storeu_si512(o + n, _mm512_maskz_compress_epi32(valid, ids));
      n += total;
    }
    cell += static_cast<std::uint32_t>(m);
    k -= m;
  }
  return n;
}
#endif

}  // namespace edmd
