#pragma once
// Box geometry with Lees–Edwards shearing-periodic boundaries in z.
//
// Reduced units throughout the engine: particle diameter sigma = 1, mass m = 1, and for sheared
// runs the shear rate gammadot = 1 sets the time unit (an unsheared run uses the initial
// temperature instead). Mean flow u(r) = (gammadot z, 0, 0): x is the flow direction, z the
// gradient direction. Coordinates: x in [0, Lx), y in [0, Ly), z in [-Lz/2, Lz/2).
// The periodic image above the box (z + Lz) is displaced by +delta(t) in x and moves with
// +gammadot Lz in x; delta is kept in [0, Lx).
#include <array>
#include <cmath>
#include <cstdint>

namespace edmd {

// Wrap a coordinate into [0, L) robustly (the result is never == L).
inline double wrap_periodic(double x, double l) noexcept {
  x -= l * std::floor(x / l);
  if (x >= l) x -= l;
  if (x < 0.0) x = 0.0;
  return x;
}

struct Box {
  std::array<double, 3> L{};  // edge lengths Lx, Ly, Lz in sigma
  double shear_rate = 0.0;    // gammadot; 0 means plain periodic in z as well

  double volume() const noexcept { return L[0] * L[1] * L[2]; }
  // Velocity of the image above relative to the box: the jump of c_x across z = +-Lz/2.
  double image_velocity() const noexcept { return shear_rate * L[2]; }
};

// Lees–Edwards offset delta(t) = gammadot Lz t mod Lx without loss of precision over arbitrarily
// long runs: the product gammadot Lz t is only ever formed with the short time since the last
// re-basing of the clock, and re-basing removes whole periods Lx exactly (an integer count kept
// by the caller), so the error does not grow with the strain.
class LeesEdwardsOffset {
 public:
  LeesEdwardsOffset() = default;
  LeesEdwardsOffset(const Box& box, double delta0) : lx_(box.L[0]), rate_(box.image_velocity()), base_(delta0) {}
  // delta at time t_rel after the current origin, in [0, Lx).
  double at(double t_rel) const noexcept { return wrap_periodic(base_ + rate_ * t_rel, lx_); }
  // Unwrapped offset (not reduced modulo Lx) at t_rel after the origin.
  double unwrapped(double t_rel) const noexcept { return base_ + rate_ * t_rel; }
  // Move the origin forward by t_rel and drop `periods` whole periods Lx.
  void rebase(double t_rel, std::int64_t periods) noexcept {
    base_ = (base_ + rate_ * t_rel) - static_cast<double>(periods) * lx_;
  }
  double rate() const noexcept { return rate_; }
  // The offset at the origin, unreduced (exact state for checkpoints).
  double base() const noexcept { return base_; }

 private:
  double lx_ = 1.0;
  double rate_ = 0.0;
  double base_ = 0.0;
};

// Minimum-image separation r_i - r_j and relative velocity c_i - c_j across all boundaries.
// Returns the image crossing in z: +1 if j's image above was used, -1 if below, 0 if none.
// Valid whenever the true separation is shorter than half of every box edge.
inline int minimum_image(const Box& box, double delta, double& dx, double& dy, double& dz,
                         double& dvx) noexcept {
  int cross = 0;
  const double lz = box.L[2];
  if (dz > 0.5 * lz) {
    dz -= lz;
    dx -= delta;
    dvx -= box.image_velocity();
    cross = 1;
  } else if (dz < -0.5 * lz) {
    dz += lz;
    dx += delta;
    dvx += box.image_velocity();
    cross = -1;
  }
  const double lx = box.L[0], ly = box.L[1];
  dx -= lx * std::nearbyint(dx / lx);
  dy -= ly * std::nearbyint(dy / ly);
  return cross;
}

// Bring a position back into the primary box. Crossing z = +Lz/2 upwards maps the particle to
// the bottom: z -> z - Lz, x -> x - delta, c_x -> c_x - gammadot Lz (its peculiar velocity is
// unchanged). Returns the number of upward (+) or downward (-) crossings applied.
int wrap_into_box(const Box& box, double delta, double& x, double& y, double& z, double& vx) noexcept;

}  // namespace edmd
