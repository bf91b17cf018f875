#pragma once
// The observer interface (DynamO's output plugins are the model). An observer is constructed only
// when a run asks for it; the event loop then calls exactly the hooks it registered for, so an
// observer that is off costs nothing.
#include <cstdint>

#include "edmd/collision.hpp"

namespace edmd {

class Simulation;

class Observer {
 public:
  virtual ~Observer() = default;
  // After every binary collision (pre-collisional data, momentum transfer, energy loss).
  virtual void on_collision(const Collision& /*c*/) {}
  // Called when the pair (i, j) (the caller's indices) is known to collide, a few hundred ns
  // before on_collision (the engine re-predicts both particles in between): start the cache
  // misses on_collision will take.
  // Only for observers whose wants_prefetch() is true when they are added (the others are not
  // called, so an observer without per-pair memory pays nothing for the hook).
  virtual bool wants_prefetch() const noexcept { return false; }
  virtual void prefetch(std::uint32_t /*i*/, std::uint32_t /*j*/) const noexcept {}
  // At every sample time: all particles are synchronised to sim.time(). Sums and pair
  // statistics read sim.records() (the engine's memory order, no copy); what needs the
  // particles' identities reads sim.particles() (the caller's order; a copy at large N).
  virtual void on_sample(const Simulation& /*sim*/) {}
};

}  // namespace edmd
