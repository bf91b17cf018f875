#include "edmd/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace edmd {

namespace {
constexpr const char* kAxis = "xyz";
// Margin on the cell edge: a contact at exactly sigma must never span two cells.
constexpr double kMinWidth = 1.0 + 1e-9;
}  // namespace

CellList::CellList(const Box& box) : sheared_(box.shear_rate != 0.0) {
  for (int d = 0; d < 3; ++d) {
    const double l = box.L[d];
    int n = static_cast<int>(std::floor(l / kMinWidth));
    if (n < 4)
      throw InputError(fmt::format(
          "box too small for the cell list: L{} = {} must be at least 4 sigma (4 cells of width >= sigma)",
          kAxis[d], l));
    n_[d] = n;
    w_[d] = l / n;
  }
  origin_ = {0.0, 0.0, -0.5 * box.L[2]};
  coords_.resize(static_cast<std::size_t>(ncells()));
  for (int iz = 0; iz < n_[2]; ++iz)
    for (int iy = 0; iy < n_[1]; ++iy)
      for (int ix = 0; ix < n_[0]; ++ix) coords_[index(ix, iy, iz)] = {ix, iy, iz};
  wrapx_.resize(5 * static_cast<std::size_t>(n_[0]));
  for (std::size_t k = 0; k < wrapx_.size(); ++k) {
    const int i = static_cast<int>(k) - 2 * n_[0];
    wrapx_[k] = ((i % n_[0]) + n_[0]) % n_[0];
  }
  block_.assign(static_cast<std::size_t>(ncells()), Block{});
}

std::uint32_t CellList::cell_of(double x, double y, double z) const noexcept {
  std::array<int, 3> i{};
  const double r[3] = {x, y, z};
  for (int d = 0; d < 3; ++d) {
    i[d] = static_cast<int>(std::floor((r[d] - origin_[d]) / w_[d]));
    i[d] = std::clamp(i[d], 0, n_[d] - 1);
  }
  return index(i[0], i[1], i[2]);
}

void CellList::clear() {
  for (auto& b : block_) b.n = 0;
}

void CellList::insert(std::uint32_t c, std::uint32_t p) {
  Block& b = block_[c];
  if (b.n >= static_cast<std::uint32_t>(kCapacity))
    throw PhysicsError(fmt::format("cell {} holds more than {} particles: overlapping configuration", c, kCapacity));
  b.m[b.n++] = p;
}

void CellList::remove(std::uint32_t c, std::uint32_t p) {
  Block& b = block_[c];
  for (std::uint32_t k = 0; k < b.n; ++k) {
    if (b.m[k] == p) {
      b.m[k] = b.m[--b.n];
      return;
    }
  }
}

}  // namespace edmd
