#pragma once
// Memory order of the particles along a Z-order (Morton) curve.
//
// Beyond the caches (N ~ 10^5 and more) every event reads the records of a particle's ~12
// neighbours, and an event's neighbourhood is a random place of the box: in the particles'
// insertion order (or after diffusion has shuffled them) each record is its own trip to memory
// through its own page. Along a Z-order curve over cells of about one diameter, particles near in
// space are near in memory, so a neighbourhood spans a few pages and often adjacent lines.
#include <cstdint>
#include <vector>

#include "edmd/lees_edwards.hpp"
#include "edmd/particle.hpp"

namespace edmd {

// The Z-order key of a position (x in [0, Lx), y in [0, Ly), z in [-Lz/2, Lz/2); outside values
// are clamped): cell indices floor(x), floor(y), floor(z + Lz/2) of 21 bits each, interleaved
// from the top bit down in the order x, y, z.
std::uint64_t z_order_key(const Box& box, double x, double y, double z) noexcept;

// The permutation that sorts p along the curve: entry k is the index of the particle that goes
// to place k. Particles in the same cell keep their order (ties by index), so the result is fixed
// by the positions.
std::vector<std::uint32_t> z_order(const Box& box, const std::vector<Particle>& p);

}  // namespace edmd
