#pragma once
// The observer interface (DynamO's output plugins are the model). An observer is constructed only
// when a run asks for it; the event loop then calls exactly the hooks it registered for, so an
// observer that is off costs nothing.
#include "edmd/collision.hpp"

namespace edmd {

class Simulation;

class Observer {
 public:
  virtual ~Observer() = default;
  // After every binary collision (pre-collisional data, momentum transfer, energy loss).
  virtual void on_collision(const Collision& /*c*/) {}
  // At every sample time: all particles are synchronised to sim.time().
  virtual void on_sample(const Simulation& /*sim*/) {}
};

}  // namespace edmd
