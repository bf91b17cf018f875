#pragma once
// Preparation of a sheared state (paper section III.A):
//  1. a random configuration by Lubachevsky–Stillinger compression of elastic spheres without
//     shear in a periodic box (seeded random points growing into spheres of diameter 1);
//  2. the initial shear flow u = (gammadot z, 0, 0) plus a Maxwellian peculiar velocity at T0;
//  3. relaxation of the inelastic system under Lees–Edwards shear (done by the run driver).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "edmd/lees_edwards.hpp"
#include "edmd/particle.hpp"
#include "edmd/random.hpp"

namespace edmd {

// N = nearest integer to nu V 6 / pi.
std::size_t particle_count(const Box& box, double nu);

struct CompressionStats {
  std::uint64_t collisions = 0;
  double time = 0.0;
};

// Grows N random points at `growth_rate` (diameter per unit time, velocities kept at T = 1 by
// rescaling once per unit time) until the diameter is exactly 1. Throws PhysicsError if the
// packing jams before reaching it. `between_stages`, if given, is called after every unit of
// time (e.g. to abandon the compression on a signal by throwing).
std::vector<Particle> compress_lubachevsky_stillinger(const Box& box, std::size_t n, Rng& rng,
                                                      double growth_rate, CompressionStats* stats = nullptr,
                                                      const std::function<void()>& between_stages = {});

// Peculiar velocities Maxwellian at exactly temperature T0 with zero mean, plus the mean flow.
void impose_shear_flow(const Box& box, std::vector<Particle>& p, double T0, Rng& rng);

}  // namespace edmd
