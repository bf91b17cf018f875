#include "edmd/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace edmd {

std::uint64_t z_order_key(const Box& box, double x, double y, double z) noexcept {
  auto cell = [](double r) {
    // NaN compares false both ways and would reach the cast: treat it as 0.
    const double c = r >= 0.0 ? std::min(std::floor(r), 2097151.0) : 0.0;
    return static_cast<std::uint64_t>(c);
  };
  const std::uint64_t q[3] = {cell(x), cell(y), cell(z + 0.5 * box.L[2])};
  std::uint64_t key = 0;
  for (int b = 20; b >= 0; --b)
    for (const std::uint64_t qd : q) key = (key << 1) | ((qd >> b) & 1u);
  return key;
}

std::vector<std::uint32_t> z_order(const Box& box, const std::vector<Particle>& p) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    key[k] = {z_order_key(box, p[k].x, p[k].y, p[k].z), static_cast<std::uint32_t>(k)};
  std::sort(key.begin(), key.end());  // pairs: ties by the index
  std::vector<std::uint32_t> order(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) order[k] = key[k].second;
  return order;
}

}  // namespace edmd
