#pragma once
// The event loop: inelastic hard spheres in a (Lees–Edwards) periodic box.
//
// Events: pair collisions, neighbour-list rebuilds of one particle (it left its shell, or under
// shear its list expired; see neighbour_list.hpp), re-basings of the sheared frame of the shell
// grid, samples and stops. One pending event per particle (the earliest of its pair collisions
// with its neighbours and its rebuild) in a tournament tree. Each particle is advanced only when
// it takes part in an event. Between its rebuilds a particle may stray out of the primary box by
// up to the skin in y and z (and, under shear, further in x): pair geometry uses minimum images
// throughout, and a rebuild or synchronise() brings it back (crossing z = +-Lz/2 changes c_x by
// -+gammadot Lz; counted in boundary_crossings). The clock is re-based at every sample so that
// absolute times never erode the precision of short intervals.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "edmd/cell_list.hpp"
#include "edmd/collision.hpp"
#include "edmd/event_calendar.hpp"
#include "edmd/lees_edwards.hpp"
#include "edmd/list_kernel.hpp"
#include "edmd/neighbour_list.hpp"
#include "edmd/observer.hpp"
#include "edmd/particle.hpp"

namespace edmd {

struct DynamicsParams {
  double restitution = 1.0;  // e in (0, 1]
  double diameter = 1.0;     // current diameter (< 1 only during compression; never above 1: the
                             // neighbour lists' reach assumes sigma <= 1)
  double growth_rate = 0.0;  // d(diameter)/dt, Lubachevsky–Stillinger compression only
  double tc_time = 0.0;      // TC model (Luding & McNamara): a collision is elastic if either
                             // particle collided less than tc_time ago; 0 = off
};

struct EventCounts {
  std::uint64_t collisions = 0;
  std::uint64_t stale = 0;               // predictions found outdated when they came due
  std::uint64_t cell_crossings = 0;      // unused since the neighbour lists (no cell-crossing events): 0
  std::uint64_t boundary_crossings = 0;  // image changes through the sheared boundary z = +-Lz/2 (applied
                                         // at rebuilds and synchronise(), each changes c_x by -+gammadot Lz)
  std::int64_t boundary_net_up = 0;      // upward minus downward crossings: the lab momentum changes by
                                         // -gammadot Lz per upward crossing
  std::uint64_t window_shifts = 0;       // re-basings of the sheared frame of the shell-centre grid
  std::uint64_t samples = 0;
  std::uint64_t tc_elastic = 0;          // collisions the TC model made elastic
  std::uint64_t list_rebuilds = 0;       // neighbour-list rebuilds (shell exits + expiries)
  std::uint64_t list_expiries = 0;       // of which: lists that expired under shear
  std::uint64_t list_candidates = 0;     // centres examined by the rebuilds' grid queries (a cost, not an event)
  std::uint64_t events() const noexcept {
    return collisions + stale + cell_crossings + window_shifts + samples + list_rebuilds;
  }
  // The counts of a stretch of a run: later counts minus earlier ones.
  EventCounts operator-(const EventCounts& b) const noexcept {
    EventCounts d = *this;
    d.collisions -= b.collisions;
    d.stale -= b.stale;
    d.cell_crossings -= b.cell_crossings;
    d.boundary_crossings -= b.boundary_crossings;
    d.boundary_net_up -= b.boundary_net_up;
    d.window_shifts -= b.window_shifts;
    d.samples -= b.samples;
    d.tc_elastic -= b.tc_elastic;
    d.list_rebuilds -= b.list_rebuilds;
    d.list_expiries -= b.list_expiries;
    d.list_candidates -= b.list_candidates;
    return d;
  }
};

// Engine parameters that change speed, never results beyond round-off: the trajectory is exact
// for any choice (the reference tests run several). 0 = automatic (from the packing fraction;
// measured on the paper's workloads, see benchmarks/).
struct EngineTuning {
  double skin = 0;           // a particle may move this far from its shell centre before its list is rebuilt
                             // (auto: 0.3 at nu <= 0.40 falling to 0.2 at nu >= 0.58)
  double list_lifetime = 0;  // sheared: longest life of a list, in strain units gammadot t
                             // (auto: 0.7 at nu <= 0.45 falling to 0.25 at nu >= 0.55)
  double frame_period = 0;   // sheared: re-basing period of the shell grid's sheared frame, strain; lists
                             // expire at frame boundaries (auto: a quarter of the list lifetime)
  double cell_width = 0;     // edge of the shell grid's cells, sigma, all three edges (auto: the list
                             // range 1 + 2 skin; under shear 1.15, and from 262144 particles the
                             // range along y)
  int lookahead = -1;        // prefetch the likely next events' records during the current one: 0 off,
                             // 1 the next event, 2 the next two (the second one's first links); -1 auto (1
                             // from 16384 particles, below which the hot state is cached; 2 from 262144,
                             // beyond the L3 cache)
  double sort_every = 0;     // re-order the particles in memory along a Z-order curve (spatial_order.hpp) at
                             // the start and every this many collisions per particle; 0 auto (from 262144
                             // particles, beyond the L3 cache, every 50, or 25 under shear; never below,
                             // where the state is cached), < 0 never. Indices seen from outside stay the
                             // caller's; a re-ordering relabels the state in place, so the events are those
                             // of a run without it (up to the order of events at exactly the same time).
};

struct StopCondition {
  double time = kNever;                    // absolute time
  std::uint64_t collisions = UINT64_MAX;   // stop right after this many collisions in this call
};

enum class StopReason { time, collisions };

namespace ckpt {
class Writer;
class Reader;
}

class Simulation {
 public:
  // Particles are in the primary box (wrapped on entry) at t0, the absolute start time (their
  // local times are ignored, so another Simulation's particles() after synchronise() will do);
  // delta0 is the Lees–Edwards offset at t0. `tuning` as set_tuning would set it, without the
  // rebuild a later call makes.
  Simulation(const Box& box, std::vector<Particle> particles, const DynamicsParams& params,
             double t0 = 0.0, double delta0 = 0.0, const EngineTuning& tuning = {});
  // Not copied or moved: ids_ points into its own id_.
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;
  Simulation(Simulation&&) = delete;
  Simulation& operator=(Simulation&&) = delete;
  ~Simulation() = default;

  // Observers are not owned; they must outlive the run() calls that use them.
  void add_collision_observer(Observer* o) {
    collision_obs_.push_back(o);
    if (o->wants_prefetch()) prefetch_obs_.push_back(o);
  }
  void add_sample_observer(Observer* o) { sample_obs_.push_back(o); }
  void clear_observers() {
    collision_obs_.clear();
    prefetch_obs_.clear();
    sample_obs_.clear();
  }
  // Samples every dt from now on (kNever: no samples); the schedule persists across run() calls.
  void set_sample_interval(double dt) {
    sample_interval_ = dt;
    t_sample_ = dt == kNever ? kNever : now_ + dt;
    schedule_system();
  }
  double sample_interval() const noexcept { return sample_interval_; }

  StopReason run(const StopCondition& stop);

  // Advance every particle to the current time (observers' snapshots, output).
  void synchronise();
  // Checkpoints: the complete engine state (particles, predictions, neighbour lists, grid,
  // calendar, clocks, frames, counters) as exact bytes under keys starting with `prefix`, so that
  // a Simulation loaded from it continues bit for bit as this one does: nothing is rebuilt, so a
  // run that may be resumed follows the same trajectory as one that is never interrupted.
  // Between run() calls only; observers are not part of it.
  void save(ckpt::Writer& w, const std::string& prefix) const;
  // A Simulation in the saved state (box from the caller; throws IoError if it does not fit).
  static std::unique_ptr<Simulation> load(const Box& box, const ckpt::Reader& r, const std::string& prefix);
  // Call after changing particles or parameters from outside: rebuilds lists and predictions.
  void reinitialise();
  // The records in the caller's order, for changing them (then call reinitialise()); undoes a
  // spatial re-ordering first (a rebuild).
  std::vector<Particle>& mutable_particles();
  void set_params(const DynamicsParams& params);

  double time() const noexcept { return t_origin_ + now_; }
  double delta() const noexcept { return le_.at(now_); }
  double diameter() const noexcept { return params_.diameter + params_.growth_rate * now_; }
  const Box& box() const noexcept { return box_; }
  const DynamicsParams& params() const noexcept { return params_; }
  // Positions and velocities at time() after synchronise() (and in on_sample), in the box;
  // indices are the caller's (never reordered). Between events the records are stale (each
  // particle's own time t) and may lie slightly outside the box. Once the engine has re-ordered
  // its memory (EngineTuning::sort_every) this is a copy made on each call: what does not need
  // the particles' identities (sums, pair statistics) reads records() instead.
  const std::vector<Particle>& particles() const;
  // The same records in the engine's memory order: record k is particle caller_index(k).
  const std::vector<Particle>& records() const noexcept { return p_; }
  std::uint32_t caller_index(std::uint32_t k) const noexcept { return ids_ != nullptr ? ids_[k] : k; }
  // True while the memory order differs from the caller's; re-orderings so far.
  bool reordered() const noexcept { return !id_.empty(); }
  std::uint64_t reorderings() const noexcept { return sorts_; }
  // A cell list of the current positions (with the Lees–Edwards window at the current offset),
  // built on each call: call synchronise() first. The engine itself uses neighbour lists.
  const CellList& cells() const;
  const EventCounts& counts() const noexcept { return counts_; }
  std::size_t size() const noexcept { return p_.size(); }
  // Bytes held by the engine state (particles, predictions, calendar, neighbour lists, grid).
  std::size_t memory_bytes() const noexcept;
  struct MemoryBreakdown {
    std::size_t particles, predictions, centres, lists, grid, calendar, other;
  };
  MemoryBreakdown memory_breakdown() const noexcept;

  // Speed knobs (see EngineTuning); rebuilds everything. Values unsafe for the box are clamped.
  void set_tuning(const EngineTuning& t);
  const EngineTuning& tuning() const noexcept { return tuning_; }
  // Largest neighbour-list block in use (entries).
  std::uint32_t list_capacity() const noexcept { return nl_.max_capacity(); }
  const NeighbourTable& neighbour_lists() const noexcept { return nl_; }

 private:
  // The pending event of particle i: a collision with `partner` (valid while the partner's
  // collision counter equals partner_ncoll), or a rebuild of i's list when partner == i. Its
  // time is in the calendar.
  struct Prediction {
    std::uint32_t partner = 0;
    std::uint32_t partner_ncoll = 0;
  };
  using Centre = ListCentre;  // shell centre (list_kernel.hpp)

  void advance(Particle& a) const noexcept {
    const double dt = now_ - a.t;
    a.x += a.vx * dt;
    a.y += a.vy * dt;
    a.z += a.vz * dt;
    a.t = now_;
  }
  // Bring particle i (advanced) into the primary box, moving its centre along (same image).
  void wrap_particle(std::uint32_t i) noexcept;
  // New centre at i's position (i advanced and in the box), new expiry: the list's life starts
  // `age` frames back (0: now; an earlier expiry is always valid).
  void set_centre(std::uint32_t i, std::uint32_t age = 0) noexcept;
  // End of the life of i's list (kNever without shear): a frame boundary.
  double expiry(std::uint32_t i) const noexcept;
  // Particle::cell holds the shell grid cell (low 24 bits) and the list's frame tag (high 8).
  static constexpr std::uint32_t kCellMask = 0x00FFFFFFu;
  // Canonical sheared-frame coordinates of i's centre at the frame time, and its grid cell.
  std::uint32_t centre_cell(std::uint32_t i, double& x, double& y, double& z) const noexcept;
  // The particles whose centres come within the list range of i's centre (in place) before
  // their lists expire: returns their number, ids in scratch_[0, n); i itself among them if it
  // is in the grid.
  std::uint32_t collect_neighbours(std::uint32_t i);
  // Absolute time of i's shell exit or list expiry (i advanced).
  double shell_time(std::uint32_t i) const noexcept;
  // Earliest event of i (advanced): its shell exit, expiry, or collision with a neighbour.
  struct NextEvent {
    double t;
    std::uint32_t partner;  // i: shell exit or expiry
  };
  template <bool Grow>
  NextEvent next_event(std::uint32_t i) const noexcept;
  void schedule(std::uint32_t i, const NextEvent& e) noexcept;
  void predict(std::uint32_t i) noexcept;
  // predict(i) then predict(j), with both predictions computed before either is scheduled: two
  // independent latency chains the CPU can overlap (the calendar's walk, whose early exit is
  // a coin toss, no longer stands between them). The same updates in the same order.
  void predict_both(std::uint32_t i, std::uint32_t j) noexcept;
  void rebuild_list(std::uint32_t i);
  void process_pair(std::uint32_t i);
  // Returns true when the run must stop.
  bool process_system(const StopCondition& stop, StopReason& reason);
  void rebase_frame();
  void rebase_clock();
  void schedule_system() noexcept;
  // The lookahead's links of event slot e. First: its prediction, record, shell centre and list
  // head. Second (its prediction in cache or on its way): its partner's record, centre and list
  // head, its own list block and calendar leaf, and for a list rebuild the grid cells around its
  // old centre. Last (its list block in cache or on its way): its neighbours' records, which
  // process_pair also starts for both particles of a collision.
  void stage_prediction(std::uint32_t e) const noexcept;
  void stage_partner(std::uint32_t e) const noexcept;
  void prefetch_neighbours(std::uint32_t e) const noexcept;
  void check_progress();
  void configure_lists();
  // Re-order the whole state along the Z-order curve, in place (relabel()).
  void sort_particles();
  // Before a rebuild: the records in Z-order if the engine re-orders, else in the caller's order.
  void order_records();
  // p_ (and last_collision_, id_) permuted so that new record k is old record from[k]; the
  // lists, grid, predictions and calendar are left to a rebuild.
  void permute(const std::vector<std::uint32_t>& from);
  void permute_ids(const std::vector<std::uint32_t>& from);
  // The whole engine state permuted (records, predictions and their partners, centres, tags,
  // lists and their entries, grid members, calendar slots): a relabelling, no rebuild.
  void relabel(const std::vector<std::uint32_t>& from);
  void schedule_sort() noexcept;

  Box box_;
  double inv_l_[3] = {1, 1, 1};
  DynamicsParams params_;
  EngineTuning tuning_;
  EventCalendar calendar_;
  std::vector<Particle> p_;
  std::vector<Prediction> pred_;
  std::vector<Centre> centre_;
  // The lists' frame tags again (the high byte of Particle::cell, which checkpoints keep): a
  // sheared rebuild needs the expiry of each of its ~80 candidates, and one byte per particle in a
  // few kB stays in L1 where the candidate's particle record is one more cache line each.
  std::vector<std::uint8_t> tag_;
  ExpiryTable expiry_of_tag_{};  // list expiry by frame tag under the current frame clock (kNever unsheared)
  void refresh_expiry_table() noexcept;
  NeighbourTable nl_;
  CentreGrid grid_;
  mutable CellList cells_;              // cells() only
  std::vector<double> last_collision_;  // TC model only (relative times)
  std::vector<std::uint32_t> scratch_;  // candidates of a list query, then its hits
  std::uint32_t last_candidates_ = 0;
  int lookahead_ = 0;  // depth: 0, 1, 2
  // Depth 2: the lookahead's stage in the middle of an event (before its predictions), for the
  // next event mid_ (size() when none): its partner's list block if its first links were started
  // a round early (the usual case), else its partner's links (stage_partner). mid_done_: the stage
  // ran, so the end of the event may use what it started. Hints only.
  std::uint32_t mid_ = 0xFFFFFFFFu;
  bool mid_full_ = false, mid_done_ = false;
  void mid_stage() noexcept;
  std::vector<Observer*> collision_obs_, sample_obs_;
  std::vector<const Observer*> prefetch_obs_;  // the collision observers that want prefetch()
  // Spatial re-ordering: the caller's index of each record (empty: the caller's order), the
  // caller-ordered copy particles() hands out, and the collision count of the next re-ordering.
  std::vector<std::uint32_t> id_;
  const std::uint32_t* ids_ = nullptr;  // id_.data(), or nullptr while id_ is empty: one load per collision
  mutable std::vector<Particle> view_;
  double sort_every_ = 0.0;  // collisions per particle; 0 never
  std::uint64_t next_sort_ = UINT64_MAX;
  std::uint64_t sorts_ = 0;

  // Neighbour-list geometry (configure_lists()).
  double skin_ = 0.2, range_ = 1.4, range2_ = 1.96, lifetime_ = kNever, frame_period_ = kNever;
  double frame_time_ = 0.0;   // T_F, relative to the clock origin
  double frame_shift_ = 0.0;  // delta(T_F) mod Lx
  std::uint32_t frame_index_ = 0;  // frames since reinitialise (mod 256 in the tags)
  std::uint32_t frame_lives_ = 0;  // sheared: a list lives until this many frame boundaries after its own

  double t_origin_ = 0.0;  // absolute time of the clock origin
  double now_ = 0.0;       // time since the origin
  LeesEdwardsOffset le_;
  double t_frame_ = kNever, t_sample_ = kNever, t_stop_ = kNever;
  double sample_interval_ = kNever;
  std::uint64_t stop_collisions_ = 0;  // absolute collision count at which to stop
  EventCounts counts_;
  std::uint64_t progress_events_ = 0;
  double progress_time_ = 0.0;
};

// Peculiar velocity c - u(r), u = (gammadot z, 0, 0).
inline double peculiar_vx(const Box& box, const Particle& a) noexcept { return a.vx - box.shear_rate * a.z; }

}  // namespace edmd
