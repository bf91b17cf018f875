#pragma once
// Cell list with Lees–Edwards-aware neighbourhoods.
//
// Cells have edges >= sigma (strictly larger by a tiny margin, so that a pair at contact can never
// sit two cells apart even with round-off), at least 4 per edge, so that every neighbour cell is
// distinct and the minimum image is unambiguous for any pair of neighbouring cells.
// Across the sheared boundary the image layer is displaced by delta in x; a boundary cell then
// touches 4 image columns instead of 3, namely (with k = floor(delta / w_x))
//   top layer looking up:     ix - 2 - k ... ix + 1 - k
//   bottom layer looking down: ix - 1 + k ... ix + 2 + k
// and this window moves by one column every time delta crosses a multiple of w_x (set_window).
// The engine itself no longer uses it for the dynamics (it uses neighbour lists, see
// neighbour_list.hpp); Simulation::cells() builds one of the current positions for observers.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "edmd/error.hpp"
#include "edmd/lees_edwards.hpp"

namespace edmd {

class CellList {
 public:
  static constexpr int kCapacity = 15;  // more spheres than this cannot fit in a cell of edge < 1.25

  CellList() = default;
  explicit CellList(const Box& box);

  const std::array<int, 3>& dims() const noexcept { return n_; }
  const std::array<double, 3>& width() const noexcept { return w_; }
  int ncells() const noexcept { return n_[0] * n_[1] * n_[2]; }
  bool sheared() const noexcept { return sheared_; }

  std::uint32_t index(int ix, int iy, int iz) const noexcept {
    return static_cast<std::uint32_t>(ix + n_[0] * (iy + n_[1] * iz));
  }
  // Table lookup: integer division in the hot loop costs more than the pair predictions.
  std::array<int, 3> coords(std::uint32_t c) const noexcept { return coords_[c]; }
  // Cell of a position inside the primary box (z in [-Lz/2, Lz/2)).
  std::uint32_t cell_of(double x, double y, double z) const noexcept;
  // Lower edge of cell coordinate i along dimension d (z measured from -Lz/2).
  double lower(int d, int i) const noexcept { return origin_[d] + w_[d] * i; }

  // Lees–Edwards window index k (0 <= k < nx).
  int window() const noexcept { return k_; }
  void set_window(int k) noexcept { k_ = ((k % n_[0]) + n_[0]) % n_[0]; }

  // Contents.
  void clear();
  void insert(std::uint32_t c, std::uint32_t p);
  void remove(std::uint32_t c, std::uint32_t p);
  int count(std::uint32_t c) const noexcept { return static_cast<int>(block_[c].n); }
  const std::uint32_t* members(std::uint32_t c) const noexcept { return block_[c].m; }

  // Visit every cell of the neighbourhood of c (c included). Duplicates are impossible because
  // each edge holds >= 4 cells.
  template <class F>
  void for_each_neighbour(std::uint32_t c, F&& f) const;
  // Visit the cells that entered the neighbourhood when a particle moved from the neighbour cell
  // in direction -dir along dim into c (a superset is allowed: visiting a cell twice is harmless).
  template <class F>
  void for_each_new_neighbour(std::uint32_t c, int dim, int dir, F&& f) const;

 private:
  // Column range of layer offset dz (-1, 0, +1) seen from layer iz, column ix: first column and
  // count (3, or 4 across the sheared boundary), and the layer index.
  struct Layer {
    int iz, first, ncols;
  };
  Layer layer(int ix, int iz, int dz) const noexcept {
    int jz = iz + dz;
    if (jz >= n_[2]) {
      jz -= n_[2];
      if (sheared_) return {jz, ix - 2 - k_, 4};
    } else if (jz < 0) {
      jz += n_[2];
      if (sheared_) return {jz, ix - 1 + k_, 4};
    }
    return {jz, ix - 1, 3};
  }
  // Periodic wrap by table: the sheared window's columns ix - 2 - k ... ix + 2 + k (0 <= k < nx)
  // stay within one box length and two columns beyond either end.
  int wrapx(int i) const noexcept { return wrapx_[static_cast<std::size_t>(std::ptrdiff_t{i} + 2 * std::ptrdiff_t{n_[0]})]; }
  int wrapy(int i) const noexcept { return i < 0 ? i + n_[1] : (i >= n_[1] ? i - n_[1] : i); }

  std::array<int, 3> n_{};
  std::array<double, 3> w_{};
  std::array<double, 3> origin_{};
  bool sheared_ = false;
  int k_ = 0;
  std::vector<std::array<int, 3>> coords_;
  std::vector<int> wrapx_;
  // Count and members of a cell share one cache line.
  struct alignas(64) Block {
    std::uint32_t n;
    std::uint32_t m[kCapacity];
  };
  std::vector<Block> block_;
};

template <class F>
void CellList::for_each_neighbour(std::uint32_t c, F&& f) const {
  const auto [ix, iy, iz] = coords(c);
  for (int dz = -1; dz <= 1; ++dz) {
    const Layer l = layer(ix, iz, dz);
    for (int dy = -1; dy <= 1; ++dy) {
      const int jy = wrapy(iy + dy);
      for (int k = 0; k < l.ncols; ++k) f(index(wrapx(l.first + k), jy, l.iz));
    }
  }
}

template <class F>
void CellList::for_each_new_neighbour(std::uint32_t c, int dim, int dir, F&& f) const {
  const auto [ix, iy, iz] = coords(c);
  if (dim == 2) {
    const Layer l = layer(ix, iz, dir);
    for (int dy = -1; dy <= 1; ++dy) {
      const int jy = wrapy(iy + dy);
      for (int k = 0; k < l.ncols; ++k) f(index(wrapx(l.first + k), jy, l.iz));
    }
    return;
  }
  for (int dz = -1; dz <= 1; ++dz) {
    const Layer l = layer(ix, iz, dz);
    if (dim == 0) {
      // The window moves with the particle's column: the leading column is new.
      const int col = dir > 0 ? l.first + l.ncols - 1 : l.first;
      for (int dy = -1; dy <= 1; ++dy) f(index(wrapx(col), wrapy(iy + dy), l.iz));
    } else {
      const int jy = wrapy(iy + dir);
      for (int k = 0; k < l.ncols; ++k) f(index(wrapx(l.first + k), jy, l.iz));
    }
  }
}

}  // namespace edmd
