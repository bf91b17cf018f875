#pragma once
// The run driver: prepare -> relax -> produce -> write one H5MD file.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "edmd/lees_edwards.hpp"

namespace edmd {

// Every input of `edmd run`; validated once by validate() before anything runs.
struct RunParams {
  double nu = 0.0;                        // packing fraction (pi/6) N / V
  double restitution = 1.0;               // e in (0, 1]
  std::array<double, 3> box{20.0, 10.0, 40.0};  // Lx, Ly, Lz in sigma
  double shear_rate = 1.0;                // gammadot; 0 = no shear (equilibrium or cooling)
  std::uint64_t seed = 1;
  double relax = 0.0;                     // strain gammadot t (time if unsheared)
  double collisions_per_particle = 0.0;   // production holds C N / 2 collisions
  std::string out;                        // output .h5
  std::string from;                       // start from this run's final configuration (optional)
  std::optional<double> initial_temperature;  // default 100 (sheared) or 1 (unsheared)
  bool initial_temperature_from_theory = false;  // T0 = the kinetic theory's steady temperature (sheared, e < 1);
                                                 // excludes initial_temperature
  double compression_rate = 0.02;         // Lubachevsky–Stillinger growth of the diameter per unit time at T = 1
  double tc_time = 0.0;                   // TC model threshold (0 = off)
  std::uint64_t batches = 50;             // production blocks for batch means
  double sample_interval = 0.0;           // time between samples; 0 = automatic
  // Engine: re-order the particles in memory along a Z-order curve every this many collisions per
  // particle (EngineTuning::sort_every): 0 auto (from 262144 particles), < 0 never. The events
  // are those of a run without it; sums over the particles may differ in the last bits.
  double sort_every = 0.0;
  double target_error = 0.0;              // stop when the relative errors of the core scalars and of the observers'
                                          // accuracy estimates are all below this (0 = off);
                                          // collisions_per_particle is then the maximum length
  double block_collisions_per_particle = 50.0;  // block length with a target error (>= 20 blocks before stopping)
  double min_collisions_per_particle = 0.0;     // with a target error: never stop before this production length
                                                // (batch-means errors miss drifts slower than the run so far)
  std::vector<std::string> observe;       // paper observers to attach to the production (registry names)
  std::map<std::string, double> observer_options;  // "<observer>.<parameter>" -> value
  // Checkpoints (see execute_run): file (empty = <out>.checkpoint), interval in wall seconds and
  // in strain (time if unsheared), each 0 = not by that measure. checkpoint = false: none at all,
  // not even on a signal, and no resuming.
  bool checkpoint = true;
  std::string checkpoint_file;
  double checkpoint_wall = 600.0;
  double checkpoint_strain = 0.0;
  bool progress = true;                   // progress lines on stderr
  std::string command_line;               // recorded in the output

  bool sheared() const noexcept { return shear_rate != 0.0; }
};

void validate(const RunParams& p);  // throws InputError naming the option

// The initial temperature T0 of a prepared run: the given one, the default, or with
// initial_temperature_from_theory the Garzó–Dufty steady temperature of (nu, e) with the Torquato
// g0 (theory.hpp). Why a start near the steady state: the paper's hot start (T0 = 100) first
// cools almost freely, and the structure it leaves decays over hundreds of strain units
// (e = 0.70, nu = 0.45: T 2.5% high after 100 strain, steady only after ~1000; README).
double initial_temperature(const RunParams& p);

// A run stopped by SIGINT/SIGTERM: nothing was written under the output name; a checkpoint
// was written if checkpoints are on.
struct Interrupted : std::runtime_error {
  Interrupted(const std::string& what, int signo) : std::runtime_error(what), signal(signo) {}
  int signal;
};
// Async-signal-safe: asks a running execute_run() to stop at its next chunk boundary.
void request_interrupt(int signo) noexcept;

struct RunOutcome {
  std::size_t n = 0;
  std::uint64_t production_collisions = 0;
  double production_wall_seconds = 0.0;
  double collisions_per_second = 0.0;
};

// Runs and writes p.out atomically (nothing appears under that name unless the run completed).
//
// Checkpoint and restart: after every chunk of the relaxation and the production (fixed
// collision counts and times) the run writes the checkpoint file when an interval is due or a
// signal arrived: the complete engine state (Simulation::save), every observer's accumulators,
// the RNG and the driver's own position. A run with the same parameters, seed and engine version
// finds the file and resumes from it; nothing is rebuilt on resume, so its output equals that of
// an uninterrupted run bit for bit (apart from wall times). The checkpoint is removed once the
// output is complete. A checkpoint of other parameters is ignored with a warning (and replaced
// by this run's); a corrupt one is an error (IoError), never silently redone.
RunOutcome execute_run(const RunParams& p);

// The parameters that fix a run's trajectory and results, as text (checkpoint identity).
std::string run_fingerprint(const RunParams& p);
std::string checkpoint_path(const RunParams& p);

}  // namespace edmd
