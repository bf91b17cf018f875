#pragma once
// The paper's observers, selected by name with `edmd run --observe LIST`. Only the requested ones
// are constructed; the event loop calls only the hooks an observer asks for.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "edmd/lees_edwards.hpp"
#include "edmd/observer.hpp"

namespace edmd {
namespace io {
class H5Writer;
}
namespace ckpt {
class Writer;
class Reader;
}
class ScalarsObserver;
struct NamedEstimate;

// What an observer may know about the run it is attached to (production part).
struct ObserverContext {
  Box box;
  std::size_t n = 0;
  double restitution = 1.0;
  double t_start = 0.0;                  // absolute time at which production starts
  std::uint64_t block_collisions = 1;    // production blocks close after this many collisions
                                         // (the same boundaries as the core scalars: estimates
                                         // may be combined block by block with theirs)
  double sample_interval = 0.0;          // time between on_sample calls
  // A temperature fixed by the run's parameters, not by its trajectory (0: none): the kinetic
  // theory's steady temperature of a sheared inelastic run, else the initial temperature of a
  // fresh start. Histogram bins scaled with it are the same for every seed of a state point.
  double reference_temperature = 0.0;
  // User settings `<observer>.<parameter>` = value (from --observer-param), validated by
  // make_observer against observer_parameters().
  std::map<std::string, double> options;
};

struct ObserverParameter {
  std::string key;          // "<observer>.<parameter>", e.g. "rdf.fine_bin"
  std::string description;  // meaning, units and default
};
const std::vector<ObserverParameter>& observer_parameters();

class MeasurementObserver : public Observer {
 public:
  virtual bool wants_collisions() const = 0;
  virtual bool wants_samples() const = 0;
  // Production is over at t_end: close partial blocks.
  virtual void finish(double t_end) = 0;
  // Write the observer's data under /observables/<its name> (parameters as attributes) and its
  // scalars under /results/<scalar> (dataset value with attributes error, batches, unit,
  // description), in the same form as ScalarsObserver::write. `scalars` gives the core
  // estimators' blocks for combined estimates such as g0,m(nu; T, omega0).
  virtual void write(io::H5Writer& w, const ScalarsObserver& scalars) const = 0;
  // The estimates by which `edmd run --target-error` judges this observer's precision, from the
  // blocks closed so far: its scalar summary (T_coll, the second moment of P_interval, the
  // contact value of g(r), the resolution of the longitudinal correlations). Empty: the
  // observer has none, and the other observables set the length. Errors that cannot be
  // estimated yet are NaN (never "reached").
  virtual std::vector<NamedEstimate> accuracy_estimates(const ScalarsObserver& scalars) const;
  // Checkpoints: every accumulator as exact bytes under keys starting with `prefix`; load_state
  // on an observer made from the same context restores it bit for bit.
  virtual void save_state(ckpt::Writer& w, const std::string& prefix) const = 0;
  virtual void load_state(const ckpt::Reader& r, const std::string& prefix) = 0;
};

struct ObserverInfo {
  std::string name;
  std::string description;  // what it measures and what it costs
};
const std::vector<ObserverInfo>& observer_catalogue();

// Throws InputError for an unknown name.
std::unique_ptr<MeasurementObserver> make_observer(const std::string& name, const ObserverContext& ctx);

}  // namespace edmd
