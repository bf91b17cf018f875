#include "edmd/prepare.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "edmd/error.hpp"
#include "edmd/simulation.hpp"

namespace edmd {

std::size_t particle_count(const Box& box, double nu) {
  return static_cast<std::size_t>(std::llround(nu * box.volume() * 6.0 / std::numbers::pi));
}

namespace {
// Zero the mean velocity and rescale the peculiar velocities to temperature T exactly.
void rescale(const Box& box, std::vector<Particle>& p, double T) {
  const auto n = static_cast<double>(p.size());
  double m[3] = {0, 0, 0};
  for (const auto& a : p) {
    m[0] += peculiar_vx(box, a);
    m[1] += a.vy;
    m[2] += a.vz;
  }
  for (auto& d : m) d /= n;
  double k = 0.0;
  for (auto& a : p) {
    const double u = box.shear_rate * a.z;
    double cx = a.vx - u - m[0];
    a.vy -= m[1];
    a.vz -= m[2];
    a.vx = cx + u;
    k += cx * cx + a.vy * a.vy + a.vz * a.vz;
  }
  const double s = std::sqrt(3.0 * n * T / k);
  for (auto& a : p) {
    const double u = box.shear_rate * a.z;
    a.vx = (a.vx - u) * s + u;
    a.vy *= s;
    a.vz *= s;
  }
}
}  // namespace

void impose_shear_flow(const Box& box, std::vector<Particle>& p, double T0, Rng& rng) {
  const double s = std::sqrt(T0);
  for (auto& a : p) {
    a.vx = s * rng.normal() + box.shear_rate * a.z;
    a.vy = s * rng.normal();
    a.vz = s * rng.normal();
  }
  rescale(box, p, T0);
}

std::vector<Particle> compress_lubachevsky_stillinger(const Box& box_in, std::size_t n, Rng& rng,
                                                      double growth_rate, CompressionStats* stats,
                                                      const std::function<void()>& between_stages) {
  if (!(growth_rate > 0.0)) throw InputError(fmt::format("compression rate {} must be > 0", growth_rate));
  Box box = box_in;
  box.shear_rate = 0.0;
  std::vector<Particle> p(n);
  for (auto& a : p) {
    a.x = rng.uniform() * box.L[0];
    a.y = rng.uniform() * box.L[1];
    a.z = (rng.uniform() - 0.5) * box.L[2];
  }
  impose_shear_flow(box, p, 1.0, rng);  // shear_rate 0: a Maxwellian at T = 1

  Simulation sim(box, std::move(p), DynamicsParams{.restitution = 1.0, .diameter = 0.0, .growth_rate = growth_rate});
  // Growth heats the spheres; one rescale per unit time keeps the compression rate fixed
  // relative to the thermal speed.
  for (;;) {
    const double left = (1.0 - sim.diameter()) / growth_rate;
    const double stage = std::min(1.0, left);
    try {
      sim.run(StopCondition{.time = sim.time() + stage});
    } catch (const PhysicsError&) {
      const double d = sim.diameter();
      throw PhysicsError(fmt::format(
          "compression jammed at packing fraction {:.4f} before reaching {:.4f} (lower --compression-rate)",
          static_cast<double>(n) * std::numbers::pi / 6.0 * d * d * d / box.volume(),
          static_cast<double>(n) * std::numbers::pi / 6.0 / box.volume()));
    }
    if (stats) {
      stats->collisions = sim.counts().collisions;
      stats->time = sim.time();
    }
    if (stage == left) break;
    if (between_stages) between_stages();
    rescale(box, sim.mutable_particles(), 1.0);
    sim.reinitialise();
  }
  // Exactly unit diameter from here on; pairs left touching within round-off are handled by the
  // overlap-tolerant prediction.
  std::vector<Particle> out = sim.particles();
  for (auto& a : out) {
    a.t = 0.0;
    a.ncoll = 0;
  }
  return out;
}

}  // namespace edmd
