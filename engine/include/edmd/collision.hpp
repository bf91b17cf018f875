#pragma once
// Pair prediction and the collision rule: shared by the engine and the brute-force reference.
#include <cmath>

#include "edmd/particle.hpp"

namespace edmd {

// Earliest t >= 0 at which |dr + dv t| = sigma + g t for spheres whose diameter grows at rate g
// (g = 0 except during Lubachevsky–Stillinger compression), with dr = r_i - r_j and
// dv = c_i - c_j (minimum image). kNever if the pair does not meet.
//
// Overlap tolerance (Bannerman et al.'s stable event detection): round-off leaves touching pairs
// slightly inside each other. Such a pair collides at once (t = 0) if it approaches and is left
// alone if it recedes, so there is never a negative time and never a loop on the same pair.
// The smaller root is written as C / (-B + sqrt(B^2 - A C)) to avoid cancellation.
inline double pair_time(double dx, double dy, double dz, double dvx, double dvy, double dvz,
                        double sigma, double g) noexcept {
  const double b = dx * dvx + dy * dvy + dz * dvz;
  const double bb = b - sigma * g;  // half the rate of change of |dr|^2 - sigma^2
  const double aa = dvx * dvx + dvy * dvy + dvz * dvz - g * g;
  if (bb >= 0.0 && aa >= 0.0) return kNever;  // receding for ever
  const double c = dx * dx + dy * dy + dz * dz - sigma * sigma;
  const double disc = bb * bb - aa * c;
  if (c <= 0.0) {  // in contact or overlapping by round-off
    if (bb < 0.0) return 0.0;
    // Receding now but the spheres grow faster than they separate: the later root.
    if (disc >= 0.0) return (-bb - std::sqrt(disc)) / aa;
    return -bb / aa;
  }
  if (disc < 0.0) return kNever;
  return c / (-bb + std::sqrt(disc));
}

// pair_time at g = 0 and sigma = 1 (the production case), with the cheapest test first: about
// half of all candidates recede and cost one dot product.
inline double pair_time_unit(double dx, double dy, double dz, double dvx, double dvy, double dvz) noexcept {
  const double b = dx * dvx + dy * dvy + dz * dvz;
  if (b >= 0.0) return kNever;
  const double c = dx * dx + dy * dy + dz * dz - 1.0;
  if (c <= 0.0) return 0.0;
  const double disc = b * b - (dvx * dvx + dvy * dvy + dvz * dvz) * c;
  if (disc < 0.0) return kNever;
  return c / (-b + std::sqrt(disc));
}

// Result of one binary collision, the input of every collision observer.
struct Collision {
  std::uint32_t i = 0, j = 0;  // the caller's indices (as in Simulation::particles())
  double t = 0;              // absolute time
  double n[3] = {0, 0, 0};   // unit vector (r_i - r_j)/|r_i - r_j|, minimum image
  double r = 0;              // |r_i - r_j| at contact (sigma up to round-off)
  double dv[3] = {0, 0, 0};  // pre-collisional c_i - c_j, image velocity included
  double cn = 0;             // n . (c_i - c_j) < 0 for an approaching pair
  double dp[3] = {0, 0, 0};  // momentum change of i (= -that of j), m = 1
  double dE = 0;             // kinetic energy lost, (1 - e^2) cn^2 / 4 at g = 0
  int image = 0;             // +1/-1 if j's image across the sheared boundary was used
  bool made_elastic = false; // TC model switched this collision to e = 1
};

// The collision rule of PHYSICS.md: c_i* = c_i - (1+e)/2 [n.(c_i - c_j) - g] n, and the opposite
// for j. With growth g the rule reflects the relative normal velocity about the surfaces'
// growth velocity (Lubachevsky–Stillinger), which reduces to the plain rule at g = 0.
inline void collide(Particle& a, Particle& b, double e, double g, Collision& c) noexcept {
  const double k = 0.5 * (1.0 + e) * (c.cn - g);
  c.dp[0] = -k * c.n[0];
  c.dp[1] = -k * c.n[1];
  c.dp[2] = -k * c.n[2];
  a.vx += c.dp[0];
  a.vy += c.dp[1];
  a.vz += c.dp[2];
  b.vx -= c.dp[0];
  b.vy -= c.dp[1];
  b.vz -= c.dp[2];
  c.dE = 0.25 * (1.0 - e * e) * c.cn * c.cn;
}

}  // namespace edmd
